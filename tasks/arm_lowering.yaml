description: Fig. 8a - the kneeling robot, held by a hoist on the chest, is lowered towards the ground on its hands (rigid hands would go 0.3 m into it), then lifted (arm compliance controller, Eqs. 30-32).
robot: bhr6p
duration: 6.0
seed: 0
# Kneeling on knees and toes, torso leaning forward, arms in the protective posture
# (robots/<robot>/robot.yaml, postures), resting on its lowest contact points.
initial:
  posture: kneel_on_hands
  clearance: 0.0                    # lowest contact point (knee pads, toes) on the ground
actions:
  # A rope on the chest pad: lowering it pitches the robot forwards about its knees (the
  # hook drops 0.3 m for ~0.7 m of hand travel), lifting it brings the robot back.
  - type: hoist
    name: hoist
    frame: chest
    keyframes: [[0.0, 0.0], [0.5, 0.0], [1.5, -0.25], [2.5, -0.25], [3.5, 0.0]]   # [s, m]
    stiffness_per_kg: 1000.0        # [N/m/kg] BHR-6P (50 kg): 5e4 N/m
    damping_per_kg: 60.0            # [N s/m/kg] BHR-6P: 3e3 N s/m
    angular_stiffness: 0.0          # a bare rope: the robot pivots on its knees
    angular_damping_per_kg: 1.0     # [N m s/rad/kg] BHR-6P: 50 N m s/rad
    lateral_stiffness: 0.0
    lateral_damping_per_kg: 4.0     # [N s/m/kg] BHR-6P: 200 N s/m
controller:
  name: arm_compliance
  config:
    inner: {name: hold, config: {posture: initial}}
    arm_compliance: {preset: paper}   # K 2e5, B 1e5, h0 0.06; {preset: rigid}: rigid arms
metrics:
  # Kneeling is not a fall, and neither is being caught on the hands: the hoist lowers the
  # kneeling robot onto its hands on purpose (Fig. 8a, the compliant arms yield as the hands
  # press on the ground). On a plant whose hand estimate lags (MuJoCo: ~1 kN at the first
  # touch) the hands do land; the test is how hard (peak_hand_force_N), not whether.
  support_bodies: [l_sole, r_sole, l_knee, r_knee, l_hand, r_hand]
  fall_tilt_deg: 120.0            # leaning over on the hoist (torso up to ~90 deg) is the test
