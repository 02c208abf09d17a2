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
    arm_compliance: {preset: sim}   # false (or {preset: rigid}): rigid arms, same motion
    # Cushion, then support: each arm yields at most 0.3 rad in shoulder pitch and elbow and
    # 0.1 rad in roll (a bound of the compliance core itself, limit_mode: core), a yield once
    # made is kept (latch), and its offsets are frozen 0.05 s after its hand touches down;
    # the arms then carry the torso (off: the compliance acts until the end, as in the paper).
    arm_hold: {offset_limit: [0.3, 0.1, 0.3], delay: 0.05, latch: true}
