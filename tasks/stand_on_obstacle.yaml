description: Fig. 7(a) - the hoisted robot is lowered with its left foot onto an unknown 2.5 cm box, stands on its own, is lifted again; the foot offset recovers (walking controller, stand mode).
robot: bhr6p
duration: 9.0
seed: 0
initial:
  base_offset: [0.0, 0.0, 0.06]       # soles 6 cm above the ground at t = 0 (hanging)
terrain:
  boxes:
    # under the whole left sole of the standing robot, reaching 4.5 cm beyond its front
    # and back, 3.5 cm beyond its outer side and 1.5 cm beyond its inner side (BHR-6P: the
    # box's inner edge midway between the soles, 15 mm from each, so no sole edge lies on
    # a box edge)
    - {under: l_sole, margin: {front: 0.045, back: 0.045, inside: 0.015, outside: 0.035}, height: 0.025}
actions:
  - type: hoist                       # a rope on the pelvis: pulls up only, no lateral or angular hold
    name: hoist
    frame: torso
    offset: [0.0, 0.0, 0.3]           # hook 0.3 m above the torso frame...
    over_com: true                    # ...right above the CoM of the standing robot
    keyframes: [[0.0, 0.0], [0.5, 0.0], [2.5, -0.085], [5.5, -0.085], [7.0, 0.02]]
    relative: true
    stiffness_per_kg: 1000.0          # [N/m/kg] 1 cm static stretch; BHR-6P (50 kg): 5e4 N/m
    damping_per_kg: 60.0              # [N s/m/kg] damping ratio 0.95; BHR-6P: 3e3 N s/m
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
