description: A smoke study for CI - 8 one-second cells of walking over the box (2 heights x 2 positions) on both plants.
tasks: [walk_uneven]
overrides: {duration: 1.0}     # [s] the robot does not reach the box: this checks the machinery
grid:
  terrain.boxes.0.height: [0.01, 0.025]                  # [m]
  terrain.boxes.0.center.0: {offset: [-0.1, 0.0]}        # [m] relative to the task's box
plants:
  sim.backend: [builtin, mujoco]
metrics: [max_torso_tilt_deg, fall_time_s]
heatmaps:
  - {x: terrain.boxes.0.center.0, y: terrain.boxes.0.height, by: sim.backend}
