# BHR-6P robot metadata for wbcomp (see README.md for the sources of every number).
name: bhr6p
urdf: robot.urdf

# Frame roles used by the controllers -> frames of robot.urdf.
frames:
  l_sole: l_sole      # centre of the 0.27 x 0.16 m sole rectangle, at ground level
  r_sole: r_sole
  l_ft: l_ft          # F/T sensor, on the ankle axis, 0.03 m above the sole
  r_ft: r_ft
  imu: imu            # centre of the torso box
  torso: torso        # torso link (after the 3 waist joints)
  l_hand: l_hand      # lowest point of the hand glove with the arm hanging
  r_hand: r_hand
  l_knee: l_knee      # front of the knee pad, on the shank
  r_knee: r_knee
  chest: chest        # front of the chest pad
  pelvis: pelvis      # floating base (waist joint centre)

# The 3 compliant joints of each arm (paper Fig. 5): shoulder pitch, shoulder roll, elbow pitch.
arm_joints:
  left: [l_shoulder_pitch, l_shoulder_roll, l_elbow_pitch]
  right: [r_shoulder_pitch, r_shoulder_roll, r_elbow_pitch]

# Joint roles that task files and controller configurations name -> joints of robot.urdf
# (identity: the URDF's joints are named after the roles).
joint_roles:
  l_hip_yaw: l_hip_yaw
  l_hip_roll: l_hip_roll
  l_hip_pitch: l_hip_pitch
  l_knee_pitch: l_knee_pitch
  l_ankle_pitch: l_ankle_pitch
  l_ankle_roll: l_ankle_roll
  r_hip_yaw: r_hip_yaw
  r_hip_roll: r_hip_roll
  r_hip_pitch: r_hip_pitch
  r_knee_pitch: r_knee_pitch
  r_ankle_pitch: r_ankle_pitch
  r_ankle_roll: r_ankle_roll
  waist_yaw: waist_yaw
  waist_roll: waist_roll
  waist_pitch: waist_pitch
  l_shoulder_pitch: l_shoulder_pitch
  l_shoulder_roll: l_shoulder_roll
  l_elbow_pitch: l_elbow_pitch
  r_shoulder_pitch: r_shoulder_pitch
  r_shoulder_roll: r_shoulder_roll
  r_elbow_pitch: r_elbow_pitch

# Sole rectangle relative to the sole frame (its centre): 0.27 x 0.16 m.
# From the ankle axis the published offsets are front 0.155, back 0.115, inside 0.06,
# outside 0.10 m, i.e. the ankle axis is 0.02 m behind and 0.02 m inside the sole centre.
sole: {front: 0.135, back: 0.135, inside: 0.08, outside: 0.08}

# Penalty-contact points (estimates, see README.md). stiffness/damping are PER POINT.
# Soles: 3 x 3 grid incl. the 4 corners, 9 x 1.1e5 ~ 1e6 N/m per foot (hard rubber sole),
# damping ~ 0.3 of critical for 25 kg per foot.
# Pads: foam cushions, 5e4 N/m and 1e3 N s/m per point.
contacts:
  l_sole: {frame: l_sole, sole_grid: [3, 3], stiffness: 1.1e5, damping: 1.0e3}
  r_sole: {frame: r_sole, sole_grid: [3, 3], stiffness: 1.1e5, damping: 1.0e3}
  l_knee:
    frame: l_knee     # pad surface is the frame's y-z plane (x points out of the knee)
    points: [[0, 0.03, 0.03], [0, -0.03, 0.03], [0, 0.03, -0.03], [0, -0.03, -0.03], [0, 0, 0]]
    stiffness: 5.0e4
    damping: 1.0e3
  r_knee:
    frame: r_knee
    points: [[0, 0.03, 0.03], [0, -0.03, 0.03], [0, 0.03, -0.03], [0, -0.03, -0.03], [0, 0, 0]]
    stiffness: 5.0e4
    damping: 1.0e3
  l_hand:
    frame: l_hand     # glove = sphere of radius 0.04 m whose lowest point is the frame
    points: [[0, 0, 0], [0.0283, 0, 0.0117], [-0.0283, 0, 0.0117], [0, 0.0283, 0.0117], [0, -0.0283, 0.0117]]
    stiffness: 5.0e4
    damping: 1.0e3
  r_hand:
    frame: r_hand
    points: [[0, 0, 0], [0.0283, 0, 0.0117], [-0.0283, 0, 0.0117], [0, 0.0283, 0.0117], [0, -0.0283, 0.0117]]
    stiffness: 5.0e4
    damping: 1.0e3
  chest:
    frame: chest      # pad surface is the frame's y-z plane (x points forward)
    points: [[0, 0.08, 0.06], [0, -0.08, 0.06], [0, 0.08, -0.06], [0, -0.08, -0.06], [0, 0, 0]]
    stiffness: 5.0e4
    damping: 1.0e3

# Standing configuration: these joint angles, base upright; the base position and a
# common hip-pitch / ankle-pitch offset are solved at load time so that both soles are
# flat on z = 0 and the CoM is over the midpoint of the soles.
q_stand:
  joints:
    l_knee_pitch: 0.8
    r_knee_pitch: 0.8
    l_hip_pitch: -0.4
    r_hip_pitch: -0.4
    l_ankle_pitch: -0.4
    r_ankle_pitch: -0.4
    l_shoulder_pitch: -0.15   # arms slightly forward
    r_shoulder_pitch: -0.15
    l_shoulder_roll: 0.05
    r_shoulder_roll: -0.05
    l_elbow_pitch: -0.3
    r_elbow_pitch: -0.3
  hip_pitch: [l_hip_pitch, r_hip_pitch]
  ankle_pitch: [l_ankle_pitch, r_ankle_pitch]

# Named postures (base orientation and joint angles replacing q_stand's), for task files
# (initial.posture).
postures:
  # Kneeling on knees and toes, torso leaning forward, arms in the protective posture: the
  # committed protective motion (wbcomp/falling/data) 0.45 s after its trigger, between
  # the knee and the hand touchdowns. Resting on its lowest contact points, the hands are
  # 0.18 m above the ground.
  kneel_on_hands:
    base_rpy: [0.0, 0.6035, 0.0]      # [rad] whole-body forward pitch
    joints:
      l_hip_pitch: -0.8794
      r_hip_pitch: -0.8794
      l_knee_pitch: 2.2040
      r_knee_pitch: 2.2040
      waist_pitch: 0.3292
      l_shoulder_pitch: -1.3729
      r_shoulder_pitch: -1.3729
