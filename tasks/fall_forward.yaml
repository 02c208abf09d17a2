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
    # 5.5 rad/s offset rate instead of Table I's 5 (just under the 6 rad/s arm joint limit, so
    # the runner's velocity clamp never acts) and a rest height h0 of 0.14 m instead of 0.06:
    # the 40 N m shoulders (arm inertia 0.34 kg m2, ~8 N m of gravity) need
    # 5.5 * 0.34 / (40 - 8) = 58 ms to reach that rate, while the hands cover 0.06 m in ~30 ms
    # at their ~2 m/s approach; the arms must start yielding >= 0.12 m above the ground
    # (0.14: the middle of the 0.12-0.15 m band where the task push passes; docs/falling.md,
    # "Session 4 (2)"). false (or {preset: rigid}): rigid arms, same motion.
    arm_compliance: {preset: paper, axis: {dp_dot_limit: 5.5}, impact: {rest_height: 0.10}}
    # Cushion, then support: each arm yields at most 0.38 rad in shoulder pitch and elbow and
    # 0.1 rad in roll (a bound of the compliance core itself, limit_mode: core), a yield once
    # made is kept (latch), its offsets are frozen 0.05 s after its hand touches down and then
    # re-extended to 80 % of the frozen yield over 0.5 s, so that the straighter arms carry
    # the torso (off: the compliance acts until the end, as in the paper).
    arm_hold:
      offset_limit: [0.38, 0.0, 0.38]
      delay: 0.05
      latch: true
      support_fraction: 0.8
      support_time: 0.5
sim:
  contact: {project_cone: true}
