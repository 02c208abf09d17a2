description: Fig. 7(b) - walk 10 steps at 1.35 km/h over an unknown 2.5 cm box; the right foot steps partly onto it (toes), the left foot fully, then the robot steps off (walking controller).
robot: bhr6p
duration: 11.5
seed: 0
terrain:
  boxes:
    # x from 0.95 to 1.36 m: the right sole landing at x = 0.9 ([0.765, 1.035]) has its front
    # 8.5 cm on the box, the left sole landing at x = 1.2 ([1.065, 1.335]) is fully on it,
    # the next right sole at x = 1.5 ([1.365, 1.635]) is off it again.
    - {center: [1.155, 0.0], size: [0.41, 0.5], height: 0.025}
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
    # not in the paper (the default): a loaded sole the compliance turns beyond 30 % of its
    # +-5 deg clamp is followed by the IK's sole target up to its real orientation (docs/walking.md)
    conformation: on
    # not in the paper (the default): a swinging sole's position is turned about the stance
    # sole with half its leveling rotation (a leaning robot otherwise lowers it into the
    # ground mid-swing); "leveling: {position_gain: 0}" gives the orientation-only leveling
