description: Fig. 8b - the standing robot is pushed on the back and falls forwards; fall detection, protective motion and compliant arms (fall_protection controller).
robot: bhr6p
duration: 4.0
seed: 0
actions:
  # A shove on the back at waist height (torso frame), half-sine over 0.2 s. The smallest
  # peak that topples the standing robot is ~206 N (python -m wbcomp.falling.experiments).
  - type: push
    name: push
    frame: torso
    start: 0.5
    duration: 0.2
    force: [300.0, 0.0, 0.0]        # [N] peak, forwards
    profile: half_sine
controller:
  name: fall_protection
  config:
    inner: {name: hold, config: {posture: initial}}   # normal control: stand
    detection: on                   # off: never leave normal control (no protection)
    protective_motion: on           # off: freeze the last command after the detection
    # Compliant arms: the paper's Eq. (32) K 2e5 N/m, B 1e5 N s/m (implicit stepping) with a
    # 5.5 rad/s offset rate instead of Table I's 5 (just under the 6 rad/s arm joint limit;
    # with 5: the same chest and a 44 % instead of 50 % median hand cut, within the scatter
    # of single pushes) and a rest height h0 of 0.10 m instead of 0.06. With K and B this
    # large the offsets move at the rate limit as soon as the hand is below h0, so the
    # 0.38 rad stroke (arm_hold) lasts 0.38 / 5.5 = 69 ms: it must not end more than ~10 ms
    # before the touchdown, or the elbow stops and the hand re-accelerates to the body's
    # ~4 m/s (h0 0.14: start 88 ms before the touchdown, 2.3 m/s at the contact). From
    # 0.10 m the touchdown comes 52-80 ms after the start, the elbow (which reaches its
    # 6 rad/s limit in ~12 ms and does the vertical work) yielding until ~then: ~1 m/s.
    # The window is narrow: 0.09-0.10 m (0.11: 6/21 pushes cut >= 40 %; chest 0 throughout).
    # docs/falling.md, "Arm support". false (or {preset: rigid}): rigid arms, same motion.
    arm_compliance: {preset: paper, axis: {dp_dot_limit: 5.5}, impact: {rest_height: 0.10}}
    # Cushion, then support: each arm yields at most 0.38 rad in shoulder pitch, and neither
    # in roll nor in the elbow (a bound of the compliance core itself, limit_mode: core). The
    # roll moves the hand sideways (2.3 m/s at its 5.5 rad/s) for almost no height (dz/dq
    # 0.03 m/rad), and the sliding glove's lateral friction then loads the arm. The elbow
    # (30 N m) is the weakest joint: a yield there tilts the forearm, the hand load's lever
    # about the elbow grows with the tilt and the torque-limited elbow is back-driven until
    # the arm folds and the chest lands (with an elbow stroke 0.38: chest 5.9 kN built-in).
    # A yield once made is kept (latch), its offsets are frozen 0.05 s after its hand touches
    # down and then re-extended to 80 % of the frozen yield over 0.5 s, so that the straighter
    # arms carry the torso (off: the compliance acts until the end, as in the paper).
    arm_hold:
      offset_limit: [0.38, 0.0, 0.0]
      delay: 0.05
      latch: true
      support_fraction: 0.8
      support_time: 0.5
    # Rest on the knees and hands: 0.05 s after the first hand touchdown the whole body
    # blends (0.3 s) into the posture of the modelled touchdown (the legs keep their kneel
    # instead of extending to the posture of the modelled chest touchdown), 0.3 s after it
    # into the posture the arm statics choose for the knee-to-hand distance measured then
    # (wbcomp/falling/rest_posture.py: every arm joint within 60 % of its torque limit
    # under the resting load where the grid has one). The arms' frozen yield stays on top
    # (keep_offsets; false: the blend re-extends the yielded arms against the ground and
    # the built-in plant's shoulders rest at their torque limit, margin 0 instead of 0.72).
    # off: the robot rests on its toes and hands with the shoulders at their torque limit.
    rest: {enabled: true, keep_offsets: true}
# The hands slide forwards at 3-4 m/s while the arms yield (the shoulder pitch moves the
# hand more forwards than up); without the projection the linearly implicit contact step
# leaves the Coulomb cone at the touchdown (|f_t| = 1.1 f_n > 0.8 f_n measured).
sim:
  contact: {project_cone: true}
