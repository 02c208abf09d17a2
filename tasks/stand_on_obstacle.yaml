description: Fig. 7(a) - the hoisted robot is lowered with its left foot onto an unknown 2.5 cm box, stands on its own, is lifted again; the foot offset recovers (walking controller, stand mode).
robot: bhr6p
duration: 9.0
seed: 0
initial:
  base_offset: [0.0, 0.0, 0.06]       # soles 6 cm above the ground at t = 0 (hanging)
terrain:
  boxes:
    - {center: [0.0, 0.105], size: [0.36, 0.21], height: 0.025}   # under the whole left sole; its inner edge (y = 0) midway between the soles, 15 mm from each
actions:
  - type: hoist                       # a rope on the pelvis: pulls up only, no lateral or angular hold
    name: hoist
    frame: torso
    offset: [0.0432, 0.0, 0.3]        # hook 0.3 m above the pelvis, right above the CoM
    keyframes: [[0.0, 0.0], [0.5, 0.0], [2.5, -0.085], [5.5, -0.085], [7.0, 0.02]]
    relative: true
    stiffness: 50000.0
    damping: 3000.0
    lateral_stiffness: 0.0
    lateral_damping: 0.0
    angular_stiffness: 0.0            # a bare rope: no torque holds the robot upright
    angular_damping: 0.0
metrics:
  fall_tilt_deg: 15.0                 # the slack rope would catch a robot tipping over at ~30 deg
controller:
  name: walking
  config:
    mode: stand
    stabilizer: on
    posture: on
    ankle_compliance: on
