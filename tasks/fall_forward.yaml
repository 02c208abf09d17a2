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
    # Compliant arms: the paper's Eq. (32) K 2e5 N/m, B 1e5 N s/m, h0 0.06 m (implicit
    # stepping) with a 5.5 rad/s offset rate instead of Table I's 5 (just under the 6 rad/s
    # arm joint limit), on the hand height anticipated 30 ms ahead (lead_time): the yield
    # starts ~45 ms before the touchdown at the ~4 m/s the hands fall at, whatever that speed,
    # so that the torque-limited joints are still moving when the hand lands (h0 alone
    # starts it 15 ms before: the elbow barely moves). false (or {preset: rigid}): rigid arms.
    arm_compliance:
      {preset: paper, axis: {dp_dot_limit: 5.5}, lead_time: 0.03}
    # Cushion with a bent elbow, then straighten: each arm yields at most 0.3 rad in
    # shoulder pitch and in the elbow, and not in roll (a bound of the compliance core itself,
    # limit_mode: core). The roll moves the hand sideways (2.3 m/s at its 5.5 rad/s) for
    # almost no height (dz/dq 0.03 m/rad), and the sliding glove's lateral friction then
    # loads the arm. The shoulder alone moves the hand 1.7x more forwards than up (the arm is
    # ~30 deg ahead of vertical at the touchdown): a straight arm whose contact force lies
    # inside the friction cone is a strut that couples the whole torso to the hand. The
    # elbow's flexion lifts the hand and moves it back, and a bent elbow gives the contact
    # force a lever about the torque-limited elbow (30 N m), which gives way at the impact.
    # A yield once made is kept (latch), its offsets are frozen 0.01 s after its hand touches
    # down and then returned to zero over 0.1 s (support_fraction 0): the straightened
    # arms carry the torso (off: the compliance acts until the end, as in the paper).
    arm_hold:
      offset_limit: [0.3, 0.0, 0.3]
      delay: 0.01
      latch: true
      support_fraction: 0.0
      support_time: 0.1
    # The hold of arms that land as struts (arm_strategy: strut, the hands under the
    # shoulders: Talos): the shoulders yield, the straight elbows do not; frozen 0.05 s after
    # the touchdown, then 80 % of the yield is kept while the arms carry the torso.
    strut_hold:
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
    # under the resting load where the grid has one). The arms' offsets stay on top
    # (keep_offsets; arm_hold returns them to zero 0.11 s after the touchdown, early in the
    # first blend; false: the blend takes the command with them).
    # off: the robot rests on its toes and hands with the shoulders at their torque limit.
    rest: {enabled: true, keep_offsets: true}
# The hands slide forwards at 3-4 m/s while the arms yield (the shoulder pitch moves the
# hand more forwards than up); without the projection the linearly implicit contact step
# leaves the Coulomb cone at the touchdown (|f_t| = 1.1 f_n > 0.8 f_n measured).
sim:
  contact: {project_cone: true}
