description: Walk blind up a 4° ramp onto a 5 cm plateau and down again, 14 steps at 1.35 km/h; the controller is not told about the ramp (walking controller).
robot: bhr6p
duration: 14.5
seed: 0
terrain:
  ramps:
    # 4 deg (0.0698 rad) up from x = 0.6 m: the slope ends at x = 1.315 m, 5 cm high; the
    # plateau runs to 2.215 m, the falling slope back to the ground at 2.93 m. The soles land
    # at 0.3 m intervals: 0.6 and 0.9 (foot and middle of the slope), 1.2 (across the crest),
    # 1.5-2.1 (plateau), 2.4 and 2.7 (down), 3.0 onwards (ground).
    - {start: [0.6, 0.0], slope: 0.0698, rise: 0.05, plateau: 0.9, width: 1.0}
controller:
  name: walking
  config:
    mode: walk
    walking:
      n_steps: 14
      step_length: 0.30     # [m]  0.30 m / 0.8 s = 1.35 km/h
      step_time: 0.8        # [s]
      ds_ratio: 0.2
    stabilizer: on
    posture: on
    ankle_compliance: on
    # not in the paper (the default): a loaded sole the compliance turns beyond 30 % of its
    # +-5 deg clamp is followed by the IK's sole target up to its real orientation
    conformation: on
