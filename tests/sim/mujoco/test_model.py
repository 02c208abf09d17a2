from __future__ import annotations

import numpy as np
import pytest

from wbcomp.exceptions import RobotDescriptionError
from wbcomp.sim import BoxConfig, ServoConfig, TerrainConfig
from wbcomp.sim.mujoco import MujocoConfig, joint_inertia, mjcf_from_robot, servo_gains

mujoco = pytest.importorskip("mujoco")


def _load(robot, config=None, terrain=None):
    model = mujoco.MjModel.from_xml_string(mjcf_from_robot(robot, config, terrain=terrain))
    data = mujoco.MjData(model)
    q = robot.q_stand
    data.qpos[:3] = q[:3]
    data.qpos[3], data.qpos[4:7] = q[6], q[3:6]
    data.qpos[7:] = q[7:]
    mujoco.mj_forward(model, data)
    return model, data


def test_same_dofs_mass_com_and_joint_order(bhr6p):
    model, data = _load(bhr6p, MujocoConfig(timestep=0.001))
    assert (model.nq, model.nv, model.nu) == (bhr6p.nq, bhr6p.nv, bhr6p.n_joints)
    assert model.opt.timestep == pytest.approx(0.001)
    assert float(model.body_mass.sum()) == pytest.approx(bhr6p.mass)
    np.testing.assert_allclose(data.subtree_com[1], bhr6p.com(bhr6p.q_stand), atol=1e-9)
    for k, name in enumerate(bhr6p.joint_names):
        assert mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, k) == name
        jid = model.actuator_trnid[k, 0]
        assert model.jnt_qposadr[jid] == bhr6p.joint_q_index(name)


def test_contact_spheres_sit_on_the_contact_points(bhr6p):
    radius = 0.004
    model, data = _load(bhr6p, MujocoConfig(sole="points", sphere_radius=radius))
    q = bhr6p.q_stand
    n_geoms = 0
    for body in bhr6p.contact_bodies:
        T = bhr6p.frame_placement(q, body.frame)
        for k, p in enumerate(np.asarray(body.points)):
            gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{body.name}_{k}")
            expected = T.act(p) + radius * T.rotation[:, 2]
            np.testing.assert_allclose(data.geom_xpos[gid], expected, atol=1e-9)
            n_geoms += 1
    assert n_geoms == sum(len(b.points) for b in bhr6p.contact_bodies)


def test_soles_and_pads_are_plates_and_hands_spheres(bhr6p):
    thickness, recess = 0.02, 0.0005
    model, data = _load(bhr6p, MujocoConfig(plate_thickness=thickness, plate_recess=recess))
    q = bhr6p.q_stand
    sole = bhr6p.sole
    for name in ("l_sole", "r_sole"):
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{name}_plate")
        assert model.geom_type[gid] == mujoco.mjtGeom.mjGEOM_BOX
        half = [0.5 * sole.length, 0.5 * sole.width, 0.5 * thickness]
        np.testing.assert_allclose(np.sort(model.geom_size[gid]), np.sort(half), atol=1e-9)
        T = bhr6p.frame_placement(q, name)
        mid = 0.5 * (sole.front - sole.back)
        centre = T.act(np.array([mid, 0.0, 0.5 * thickness + recess]))
        np.testing.assert_allclose(data.geom_xpos[gid], centre, atol=1e-9)
    for pad in ("l_knee", "r_knee", "chest"):
        assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{pad}_plate") >= 0
    for hand in ("l_hand", "r_hand"):
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{hand}_0")
        assert model.geom_type[gid] == mujoco.mjtGeom.mjGEOM_SPHERE


def test_sole_ribs_lie_on_the_sole_face_and_reach_its_outline(bhr6p):
    radius = 0.003
    model, data = _load(bhr6p, MujocoConfig(sole_ribs=(3, 1), rib_radius=radius))
    sole = bhr6p.sole
    for name in ("l_sole", "r_sole"):
        T_inv = bhr6p.frame_placement(bhr6p.q_stand, name).inverse()
        ends = []
        for k in range(4):
            gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{name}_rib_{k}")
            assert model.geom_type[gid] == mujoco.mjtGeom.mjGEOM_CAPSULE
            r, half = model.geom_size[gid][:2]
            axis = data.geom_xmat[gid].reshape(3, 3)[:, 2]
            for sign in (-1.0, 1.0):
                end = T_inv.act(data.geom_xpos[gid] + sign * half * axis)
                assert end[2] == pytest.approx(r)  # the capsule's bottom in the sole plane
                ends.append(end[:2])
        ends = np.array(ends)
        x0, x1, y0, y1 = sole.bounds("left" if name == "l_sole" else "right")
        np.testing.assert_allclose(ends[:, 0].min() - radius, x0, atol=1e-9)
        np.testing.assert_allclose(ends[:, 0].max() + radius, x1, atol=1e-9)
        np.testing.assert_allclose(ends[:, 1].min() - radius, y0, atol=1e-9)
        np.testing.assert_allclose(ends[:, 1].max() + radius, y1, atol=1e-9)
    bare, _ = _load(bhr6p, MujocoConfig(sole_ribs=(0, 0)))
    assert mujoco.mj_name2id(bare, mujoco.mjtObj.mjOBJ_GEOM, "l_sole_rib_0") == -1


def test_boxes_are_kept_with_plates(bhr6p):
    box = BoxConfig(center=(0.5, 0.1), size=(0.4, 0.2), height=0.025)
    model, _ = _load(bhr6p, terrain=TerrainConfig(boxes=(box,)))
    gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "box_0")
    np.testing.assert_allclose(model.geom_size[gid], [0.2, 0.1, 0.0125])


def test_boxes_are_shrunk_by_the_sphere_radius(bhr6p):
    radius = 0.003
    box = BoxConfig(center=(0.5, 0.1), size=(0.4, 0.2), height=0.025)
    terrain = TerrainConfig(ground_height=0.01, boxes=(box,))
    points = MujocoConfig(sole="points", sphere_radius=radius)
    model, _ = _load(bhr6p, points, terrain)
    gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "box_0")
    np.testing.assert_allclose(model.geom_size[gid], [0.2 - radius, 0.1 - radius, 0.0125])
    np.testing.assert_allclose(model.geom_pos[gid], [0.5, 0.1, 0.01 + 0.0125])
    narrow = TerrainConfig(boxes=(BoxConfig(size=(0.005, 0.2)),))
    with pytest.raises(RobotDescriptionError, match=r"terrain\.boxes\.0"):
        mjcf_from_robot(bhr6p, points, terrain=narrow)


def test_actuators_follow_the_servo_configuration(bhr6p):
    model, _ = _load(bhr6p, MujocoConfig(servo_tracking="law"))
    servo = ServoConfig()
    _, kv = servo_gains(bhr6p, servo.bandwidth, servo.damping_ratio, MujocoConfig().armature)
    whole = 2.0 * servo.damping_ratio * 2.0 * np.pi * servo.bandwidth
    np.testing.assert_allclose(model.actuator_gainprm[:, 0], kv)  # "law" on "joint"
    np.testing.assert_allclose(model.actuator_biasprm[:, 2], -model.actuator_gainprm[:, 0])
    assert (model.actuator_biastype == mujoco.mjtBias.mjBIAS_AFFINE).all()  # rate feedback
    np.testing.assert_allclose(model.actuator_forcerange[:, 1], bhr6p.tau_max)
    stiff, _ = _load(bhr6p, MujocoConfig(servo_inertia="whole_robot", servo_tracking="law"))
    expected = whole * joint_inertia(bhr6p, MujocoConfig().armature, True)
    np.testing.assert_allclose(stiff.actuator_gainprm[:, 0], expected)
    tracking = MujocoConfig(servo_tracking="stiff", servo_stiffness=2.0e4)
    drive, _ = _load(bhr6p, tracking)
    inertia = joint_inertia(bhr6p, tracking.armature, True)
    np.testing.assert_allclose(drive.actuator_gainprm[:, 0], 2.0 * np.sqrt(2.0e4 * inertia))
    np.testing.assert_allclose(drive.actuator_biasprm[:, 2], -drive.actuator_gainprm[:, 0])
    assert (drive.actuator_biastype == mujoco.mjtBias.mjBIAS_AFFINE).all()  # rate feedback
    unlimited = mujoco.MjModel.from_xml_string(
        mjcf_from_robot(bhr6p, servo=ServoConfig(torque_limits=False))
    )
    assert not unlimited.actuator_forcelimited.any()


def test_whole_robot_inertia_bounds_the_joint_inertia(bhr6p):
    own = joint_inertia(bhr6p, 0.0)
    whole = joint_inertia(bhr6p, 0.0, whole_robot=True)
    assert (whole >= own - 1e-12).all()
    # an ankle moves its foot alone, or the whole robot about the ankle when standing
    ankle = bhr6p.joint_names.index("l_ankle_pitch")
    assert whole[ankle] > 100 * own[ankle]


def test_servo_gains_scale_with_bandwidth_squared(bhr6p):
    kp1, kv1 = servo_gains(bhr6p, 10.0, 1.0, 0.02)
    kp2, kv2 = servo_gains(bhr6p, 20.0, 1.0, 0.02)
    np.testing.assert_allclose(kp2, 4.0 * kp1)
    np.testing.assert_allclose(kv2, 2.0 * kv1)
    assert (kp1 > 0).all() and kp1.shape == (bhr6p.n_joints,)


def test_yawed_boxes_and_the_rough_field_are_the_builtin_terrain(bhr6p):
    from wbcomp.sim import RoughConfig, Terrain

    box = BoxConfig(center=(0.5, 0.1), size=(0.3, 0.1), height=0.02, yaw=0.3)
    terrain = TerrainConfig(boxes=(box,), rough=RoughConfig(seed=1, count=5))
    model, data = _load(bhr6p, terrain=terrain)
    rows = Terrain(terrain).boxes
    for j in range(rows.shape[1]):
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"box_{j}")
        np.testing.assert_allclose(data.geom_xpos[gid][:2], rows[:2, j], atol=1e-9)
        np.testing.assert_allclose(model.geom_size[gid][:2], rows[2:4, j], atol=1e-9)
        rot = data.geom_xmat[gid].reshape(3, 3)
        np.testing.assert_allclose(rot[:2, 0], rows[5:7, j], atol=1e-9)


def test_a_tilted_box_has_the_builtin_top_face(bhr6p):
    from wbcomp.sim import Terrain

    box = BoxConfig(center=(0.5, 0.1), size=(0.6, 0.3), height=0.04, yaw=0.4, slope=-0.09)
    terrain = TerrainConfig(ground_height=0.01, boxes=(box,))
    model, data = _load(bhr6p, terrain=terrain)
    gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "box_0")
    half, rot = model.geom_size[gid], data.geom_xmat[gid].reshape(3, 3)
    signs = np.array([[x, y, z] for z in (1, -1) for x in (1, -1) for y in (1, -1)])
    corners = data.geom_xpos[gid] + (signs * half) @ rot.T
    top = corners[:4]
    inside = [0.5, 0.1] + (1.0 - 1e-6) * (top[:, :2] - [0.5, 0.1])
    heights = Terrain(terrain).height(inside[:, 0], inside[:, 1])
    np.testing.assert_allclose(heights, top[:, 2], atol=1e-6)
    footprint = np.abs((top[:, :2] - [0.5, 0.1]) @ _rotation_z(0.4)[:2, :2])
    np.testing.assert_allclose(footprint, np.tile([0.3, 0.15], (4, 1)), atol=1e-9)
    assert corners[4:, 2].max() <= 0.01 + 1e-9  # the bottom face below the ground


def _rotation_z(yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
