description: A fixed small study for timing the study machinery - 8 cells of walk_flat at 2 s (the servo bandwidth varied so that every cell is distinct).
tasks: [walk_flat]
overrides: {duration: 2.0}
plants:
  sim.servo.bandwidth: [16.0, 18.0, 20.0, 22.0, 24.0, 26.0, 28.0, 30.0]   # [Hz]
metrics: [max_torso_tilt_deg]
