description: Walk 10 steps at 1.35 km/h blind over a seeded field of small blocks on the path (3-6 mm high, 3-8 cm footprints, any yaw), with the CoM stabilizer and ankle compliance (walking controller).
robot: bhr6p
duration: 11.5
seed: 0
terrain:
  # 16 blocks along the 10 footfalls of each foot (x from 0.5 to 3.0 m, |y| < 0.25 m):
  # a block under about every third footfall, the controller not told about them;
  # --set terrain.rough.seed=N draws another field (seed 0 is walked on both plants at
  # the default and a 4x finer step)
  rough:
    seed: 0
    count: 16
    region: [0.5, 3.0, -0.25, 0.25]   # [m] x_min, x_max, y_min, y_max of the block centres
    size_range: [0.03, 0.08]          # [m] footprint sides
    height_range: [0.003, 0.006]      # [m]
controller:
  name: walking
  config:
    mode: walk
    walking:
      n_steps: 10
      step_length: 0.30     # [m]  0.30 m / 0.8 s = 1.35 km/h
      step_time: 0.8        # [s]
      ds_ratio: 0.2
    stabilizer: on
    posture: on
    ankle_compliance: on
    conformation: on
