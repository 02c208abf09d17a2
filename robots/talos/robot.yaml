# PAL Robotics Talos (from example-robot-data 4.3.0) for wbcomp.
# The URDF is example-robot-data's talos_reduced.urdf; wbcomp copies it to its cache
# folder (~/.cache/wbcomp/talos-<hash>/robot.urdf, or $WBCOMP_CACHE_DIR) with absolute
# mesh paths and the extra frames below added as fixed links, so that PlaCo can load it.
# Frame placements of the extra frames are approximations read off the Talos meshes.
name: talos
source:
  example_robot_data: talos_data/robots/talos_reduced.urdf

extra_frames:
  - {name: wbcomp_l_ft, parent: left_sole_link, xyz: [0, 0, 0.03]}      # 0.03 m above the sole (wbcomp convention)
  - {name: wbcomp_r_ft, parent: right_sole_link, xyz: [0, 0, 0.03]}
  - {name: wbcomp_imu, parent: torso_2_link, xyz: [0.049, 0, 0.078]}    # at imu_link, axes of the torso (imu_link has z down)
  - {name: wbcomp_l_hand, parent: gripper_left_base_link, xyz: [0, 0, -0.12]}   # finger tips
  - {name: wbcomp_r_hand, parent: gripper_right_base_link, xyz: [0, 0, -0.12]}
  - {name: wbcomp_l_knee, parent: leg_left_4_link, xyz: [0.08, 0, -0.03]}      # front of the knee, on the shank
  - {name: wbcomp_r_knee, parent: leg_right_4_link, xyz: [0.08, 0, -0.03]}
  - {name: wbcomp_chest, parent: torso_2_link, xyz: [0.14, 0, 0.20]}           # front of the chest
  - {name: head, parent: head_2_link, xyz: [0.02, 0, 0.12]}                    # head centre (the protective motion keeps it off the ground)

frames:
  l_sole: left_sole_link     # under the ankle axis (Talos convention), not the rectangle centre
  r_sole: right_sole_link
  l_ft: wbcomp_l_ft
  r_ft: wbcomp_r_ft
  imu: wbcomp_imu
  torso: torso_2_link
  l_hand: wbcomp_l_hand
  r_hand: wbcomp_r_hand
  l_knee: wbcomp_l_knee
  r_knee: wbcomp_r_knee
  chest: wbcomp_chest
  pelvis: base_link

# Talos has 7-DoF arms whose first joint is a shoulder yaw-like joint (axis z); the 3
# joints closest to shoulder pitch / shoulder roll / elbow pitch are used.
arm_joints:
  left: [arm_left_1_joint, arm_left_2_joint, arm_left_4_joint]
  right: [arm_right_1_joint, arm_right_2_joint, arm_right_4_joint]

# Joint roles that task files and controller configurations name -> joints of Talos.
# Talos has no waist roll. Nor has it a shoulder pitch joint: its first arm joint turns
# about the torso's vertical axis; the shoulder and elbow roles name the same joints as
# arm_joints (above).
joint_roles:
  l_hip_yaw: leg_left_1_joint
  l_hip_roll: leg_left_2_joint
  l_hip_pitch: leg_left_3_joint
  l_knee_pitch: leg_left_4_joint
  l_ankle_pitch: leg_left_5_joint
  l_ankle_roll: leg_left_6_joint
  r_hip_yaw: leg_right_1_joint
  r_hip_roll: leg_right_2_joint
  r_hip_pitch: leg_right_3_joint
  r_knee_pitch: leg_right_4_joint
  r_ankle_pitch: leg_right_5_joint
  r_ankle_roll: leg_right_6_joint
  waist_yaw: torso_1_joint
  waist_pitch: torso_2_joint
  l_shoulder_pitch: arm_left_1_joint
  l_shoulder_roll: arm_left_2_joint
  l_elbow_pitch: arm_left_4_joint
  r_shoulder_pitch: arm_right_1_joint
  r_shoulder_roll: arm_right_2_joint
  r_elbow_pitch: arm_right_4_joint

# Sole rectangle relative to left_sole_link / right_sole_link, as in the TSID Talos demo
# (lxp = 0.10, lxn = 0.11, lyp = lyn = 0.069).
sole: {front: 0.10, back: 0.11, inside: 0.069, outside: 0.069}

# Estimates scaled to Talos' 90 kg (per point).
contacts:
  l_sole: {frame: l_sole, sole_grid: [3, 3], stiffness: 2.0e5, damping: 2.0e3}
  r_sole: {frame: r_sole, sole_grid: [3, 3], stiffness: 2.0e5, damping: 2.0e3}
  l_knee: {frame: l_knee, points: [[0, 0.03, 0.03], [0, -0.03, 0.03], [0, 0.03, -0.03], [0, -0.03, -0.03]], stiffness: 5.0e4, damping: 1.0e3}
  r_knee: {frame: r_knee, points: [[0, 0.03, 0.03], [0, -0.03, 0.03], [0, 0.03, -0.03], [0, -0.03, -0.03]], stiffness: 5.0e4, damping: 1.0e3}
  l_hand: {frame: l_hand, points: [[0, 0, 0], [0.03, 0, 0.01], [-0.03, 0, 0.01]], stiffness: 5.0e4, damping: 1.0e3}
  r_hand: {frame: r_hand, points: [[0, 0, 0], [0.03, 0, 0.01], [-0.03, 0, 0.01]], stiffness: 5.0e4, damping: 1.0e3}
  chest: {frame: chest, points: [[0, 0.1, 0.08], [0, -0.1, 0.08], [0, 0.1, -0.08], [0, -0.1, -0.08]], stiffness: 5.0e4, damping: 1.0e3}

# Talos "half_sitting" (talos.srdf) joint angles; hip/ankle pitch offsets and base solved.
q_stand:
  joints:
    leg_left_3_joint: -0.411354
    leg_left_4_joint: 0.859395
    leg_left_5_joint: -0.448041
    leg_right_3_joint: -0.411354
    leg_right_4_joint: 0.859395
    leg_right_5_joint: -0.448041
    torso_2_joint: 0.006761
    arm_left_1_joint: 0.25847
    arm_left_2_joint: 0.173046
    arm_left_3_joint: -0.0002
    arm_left_4_joint: -0.525366
    arm_left_7_joint: 0.1
    arm_right_1_joint: -0.25847
    arm_right_2_joint: -0.173046
    arm_right_3_joint: 0.0002
    arm_right_4_joint: -0.525366
    arm_right_7_joint: 0.1
    # half_sitting leaves the grippers at 0, their upper limit; q_stand must lie strictly
    # inside the joint range (a joint held on a limit is clamped at every tick by rounding)
    gripper_left_joint: -0.01
    gripper_right_joint: -0.01
  hip_pitch: [leg_left_3_joint, leg_right_3_joint]
  ankle_pitch: [leg_left_5_joint, leg_right_5_joint]

# Named postures (base orientation and joint angles replacing q_stand's), for task files
# (initial.posture).
postures:
  # Kneeling on its knees, torso leaning forward, hands ahead of the shoulders: BHR-6P's
  # kneel_on_hands (robots/bhr6p/robot.yaml) carried over by geometric targets, solved
  # once (least squares, wbcomp's kinematics) and written down here. Targets, in the
  # sagittal plane of the robot resting on its lowest contact point: base pitch 0.6035
  # rad; hip-to-knee axis 15.81 deg, knee-to-ankle axis -110.47 deg from the downward
  # vertical; torso pitch 53.44 deg (all as BHR-6P); the hand frame 0.188 m above the
  # ground, on a line from the shoulder roll axis 34.27 deg ahead of the vertical and
  # 0.033 m outwards of it (as BHR-6P's); ankle pitch: the one of lowest toes in range
  # (Talos' toes stay 4.2 cm above the ground, BHR-6P's 1.0 cm). Talos' hip, knee and
  # waist pitch come out equal to BHR-6P's; its arm reaches forward through the shoulder
  # yaw and roll joints (it has no shoulder pitch joint).
  kneel_on_hands:
    base_rpy: [0.0, 0.6035, 0.0]
    joints:
      leg_left_3_joint: -0.8794
      leg_right_3_joint: -0.8794
      leg_left_4_joint: 2.2040
      leg_right_4_joint: 2.2040
      leg_left_5_joint: -1.1765
      leg_right_5_joint: -1.1765
      torso_2_joint: 0.3292
      arm_left_1_joint: -1.0521
      arm_right_1_joint: 1.0521
      arm_left_2_joint: 1.5261
      arm_right_2_joint: -1.5261
      arm_left_4_joint: -0.7824
      arm_right_4_joint: -0.7824
