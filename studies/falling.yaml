description: The forward fall (fall_forward) across the plant ensemble of the robustness study on both backends - compliant arms and the rigid-arm baseline on the same plants, with and without the resting posture.
tasks: [fall_forward]
# The hands land at ~1.42 s and the robot is at rest before 2.5 s: 3 s cover the landing
# and the last 0.3 s give the resting torque margin (rest_arm_torque_margin).
overrides: {duration: 3.0}
grid:
  mode:
    cases:
      compliant: {}                                            # the task as shipped
      rigid: {controller.config.arm_compliance: {preset: rigid}}   # same motion, no offsets
      compliant_no_rest: {controller.config.rest: false}       # ablation: no resting posture
      # ablation: the resting blend re-extends the arms' frozen yield
      compliant_reextend: {controller.config.rest.keep_offsets: false}
      # ablation: Eq. (32) on the measured hand height (no anticipation of the touchdown)
      compliant_no_lead: {controller.config.arm_compliance.lead_time: 0.0}
      rigid_no_rest:
        {controller.config.arm_compliance: {preset: rigid}, controller.config.rest: false}
plants:
  sim.backend: [builtin, mujoco]
  # The ranges of studies/robustness.yaml (wbcomp's estimates of what a real BHR-6P may
  # differ by; nominal: 20 Hz, 1.0, friction 0.8, no latency).
  sim.servo.bandwidth: {uniform: [10.0, 40.0]}         # [Hz]
  sim.servo.damping_ratio: {uniform: [0.7, 1.5]}
  friction:                                            # Coulomb mu, on either plant
    keys: [sim.contact.friction, sim.mujoco.friction]
    uniform: [0.6, 1.0]
  sim.command_delay: {integers: [0, 2]}                # [control periods] latency
  # Contact stiffness x1/4 ... x4 on the built-in plant: the soles (1.1e+5 N/m per point)
  # and the pads the fall lands on (knees, hands, chest: 5e+4 N/m per point), drawn apart;
  # on MuJoCo the contact time constant (6.5 ms nominal, x2 ... x1/2) of every contact.
  sole_stiffness:                                      # [N/m] per point
    keys: [sim.contact.bodies.l_sole.stiffness, sim.contact.bodies.r_sole.stiffness]
    log_uniform: [2.75e+4, 4.4e+5]
    when: {sim.backend: builtin}
  pad_stiffness:                                       # [N/m] per point
    keys: [sim.contact.bodies.l_knee.stiffness, sim.contact.bodies.r_knee.stiffness,
           sim.contact.bodies.l_hand.stiffness, sim.contact.bodies.r_hand.stiffness,
           sim.contact.bodies.chest.stiffness]
    log_uniform: [1.25e+4, 2.0e+5]
    when: {sim.backend: builtin}
  mujoco_contact_time:                                 # [s]
    keys: [sim.mujoco.solref.0]
    log_uniform: [3.25e-3, 1.3e-2]
    when: {sim.backend: mujoco}
  mujoco_timestep:                                     # [s] 0.125 ... 1 ms, dividing dt
    keys: [sim.mujoco.timestep]
    choice: [1.25e-4, 2.5e-4, 5.0e-4, 1.0e-3]
    when: {sim.backend: mujoco}
draws: 8
seed: 0
# Tune on the first half of the plant draws; the other half is held out.
split:
  tuning: {draw: [0, 1, 2, 3]}
# A cell is ok when the chest never touches the ground.
ok_when: {peak_chest_force_N: 0.0}
metrics: [peak_chest_force_N, peak_hand_force_N, peak_hand_force_window_N, rest_arm_torque_margin, came_to_rest, hand_contact_time_s, torso_speed_at_hand_contact_mps, max_arm_offset_rad]
heatmaps:
  - {x: mode, y: sim.backend}
