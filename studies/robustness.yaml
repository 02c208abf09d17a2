description: Walking blind over an unknown box of 0.5-4 cm, yawed 0-15 deg, at 6 positions relative to the footsteps, across an ensemble of plants on both backends.
# The box of walk_uneven (x from 0.95 to 1.36 m, the right sole's toes on it, the left sole
# fully) moved by -0.15 ... +0.10 m: half of the 0.30 m step length either way, so every
# footfall falls once on each part of the box (front edge, top, back edge).
tasks: [walk_uneven]
grid:
  terrain.boxes.0.height: [0.005, 0.01, 0.015, 0.02, 0.025, 0.03, 0.035, 0.04]   # [m]
  terrain.boxes.0.center.0: {offset: [-0.15, -0.1, -0.05, 0.0, 0.05, 0.1]}       # [m]
  # The box turned about the vertical by 0 ... 15 deg (one draw per plant draw): its edges
  # then cross the two soles at different distances along the walk.
  terrain.boxes.0.yaw: {uniform: [0.0, 0.2618]}                                  # [rad]
plants:
  sim.backend: [builtin, mujoco]
  # Ranges from the robustness requirement (wbcomp's estimates of what a real BHR-6P may
  # differ by): the nominal plant is 20 Hz, 1.0, friction 0.8, 1.1e+5 N/m per sole point,
  # no latency.
  sim.servo.bandwidth: {uniform: [10.0, 40.0]}         # [Hz]
  sim.servo.damping_ratio: {uniform: [0.7, 1.5]}
  friction:                                            # Coulomb mu, on either plant
    keys: [sim.contact.friction, sim.mujoco.friction]
    uniform: [0.6, 1.0]
  sim.command_delay: {integers: [0, 2]}                # [control periods] latency
  # Sole contact stiffness x1/4 ... x4: the built-in's penalty springs (1.1e+5 N/m per
  # point), MuJoCo's contact time constant (6.5 ms nominal; stiffness ~ 1/tau^2, so tau
  # x2 ... x1/2).
  sole_stiffness:                                      # [N/m] per point
    keys: [sim.contact.bodies.l_sole.stiffness, sim.contact.bodies.r_sole.stiffness]
    log_uniform: [2.75e+4, 4.4e+5]
    when: {sim.backend: builtin}
  mujoco_contact_time:                                 # [s]
    keys: [sim.mujoco.solref.0]
    log_uniform: [3.25e-3, 1.3e-2]
    when: {sim.backend: mujoco}
  mujoco_timestep:                                     # [s] 0.125 ... 1 ms, dividing dt
    keys: [sim.mujoco.timestep]
    choice: [1.25e-4, 2.5e-4, 5.0e-4, 1.0e-3]
    when: {sim.backend: mujoco}
draws: 12
seed: 0
# Tune on half the positions (the shipped one among them); the other half is held out.
split:
  tuning: {terrain.boxes.0.center.0: [-0.1, 0.0, 0.1]}
# A cell is ok when the robot neither falls nor tilts its torso beyond 10 deg.
ok_when: {fallen: 0, max_torso_tilt_deg: 10.0}
metrics: [max_torso_tilt_deg, fall_time_s, max_dcm_error_m, peak_contact_force_N.l_sole, peak_contact_force_N.r_sole]
heatmaps:
  - {x: terrain.boxes.0.center.0, y: terrain.boxes.0.height, by: sim.backend}
