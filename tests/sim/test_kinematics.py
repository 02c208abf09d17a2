"""The kernels' own rigid-body kinematics against Pinocchio's (to rounding)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.sim.builtin.kinematics import Kinematics


def _states(robot, n):
    """Random configurations far from the origin, velocities and accelerations."""
    rng = np.random.default_rng(7)
    for _ in range(n):
        q = np.array(robot.q_stand, dtype=float)
        q[:3] = rng.normal(0.0, 3.0, 3)
        quat = rng.standard_normal(4)
        q[3:7] = quat / np.linalg.norm(quat)
        q[7:] += rng.normal(0.0, 1.0, q.size - 7)
        yield q, rng.normal(0.0, 2.0, robot.nv), rng.normal(0.0, 5.0, robot.nv)


@pytest.fixture
def model(bhr6p):
    model = pin.Model(bhr6p.model)
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    return model


def test_kinematics_match_pinocchio(bhr6p, model):
    data, kin = model.createData(), Kinematics(model)
    for q, v, _ in _states(bhr6p, 20):
        kin.update(q)
        pin.computeJointJacobians(model, data, q)
        pin.ccrba(model, data, q, v)
        for j in range(model.njoints):
            np.testing.assert_allclose(kin.oR[j], data.oMi[j].rotation, atol=1e-14)
            np.testing.assert_allclose(kin.op[j], data.oMi[j].translation, atol=1e-14)
        np.testing.assert_allclose(kin.jac, data.J, atol=1e-13)
        np.testing.assert_allclose(kin.ag, data.Ag, atol=1e-11)
        np.testing.assert_allclose(kin.com, data.com[0], atol=1e-14)
        np.testing.assert_allclose(kin.inertia, data.Ig.inertia, atol=1e-12)


@pytest.mark.parametrize("armature", [0.0, 0.3])
def test_inverse_dynamics_and_joint_twists_match_pinocchio(bhr6p, model, armature):
    """Also with rotor inertias on the joints (Pinocchio's ``model.armature``)."""
    model.armature[6:] = armature
    data, kin = model.createData(), Kinematics(model)
    imu = int(model.frames[model.getFrameId(bhr6p.frames.imu)].parentJoint)
    for q, v, a in _states(bhr6p, 20):
        kin.update(q)
        tau = pin.rnea(model, data, q, v, a)
        np.testing.assert_allclose(kin.rnea(v, a), tau, rtol=0.0, atol=1e-9)
        for joint in (1, imu, model.njoints - 1):
            lin, ang = kin.joint_twist(v, joint)
            np.testing.assert_allclose(lin, data.v[joint].linear, atol=1e-12)
            np.testing.assert_allclose(ang, data.v[joint].angular, atol=1e-12)


def test_frame_poses_match_pinocchio(bhr6p, model):
    data, kin = model.createData(), Kinematics(model)
    q = next(_states(bhr6p, 1))[0]
    kin.update(q)
    pin.framesForwardKinematics(model, data, q)
    for fid, frame in enumerate(model.frames):
        rot, pos = kin.frame(int(frame.parentJoint), frame.placement)
        np.testing.assert_allclose(rot, data.oMf[fid].rotation, atol=1e-14)
        np.testing.assert_allclose(pos, data.oMf[fid].translation, atol=1e-14)


def test_a_prismatic_joint_is_refused():
    model = pin.Model()
    root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    model.addJoint(root, pin.JointModelPX(), pin.SE3.Identity(), "slide")
    with pytest.raises(ParameterError, match="revolute"):
        Kinematics(model)


def test_unaligned_axes_and_rotated_placements_match_pinocchio():
    """The general joint path (Rodrigues, a rotated placement) as well as the aligned one."""
    rng = np.random.default_rng(1)
    model = pin.Model()
    parent = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    joints = [
        pin.JointModelRevoluteUnaligned(0.3, -0.5, 0.8),
        pin.JointModelRX(),
        pin.JointModelRZ(),
    ]
    for k, joint in enumerate(joints):
        placement = pin.SE3(pin.rpy.rpyToMatrix(*rng.normal(size=3)), rng.normal(size=3))
        parent = model.addJoint(parent, joint, placement, f"j{k}")
        model.appendBodyToJoint(parent, pin.Inertia.Random(), pin.SE3.Identity())
    model.appendBodyToJoint(1, pin.Inertia.Random(), pin.SE3.Identity())
    data, kin = model.createData(), Kinematics(model)
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    v, a = rng.normal(size=model.nv), rng.normal(size=model.nv)
    kin.update(q)
    pin.computeJointJacobians(model, data, q)
    pin.ccrba(model, data, q, v)
    np.testing.assert_allclose(kin.jac, data.J, atol=1e-12)
    np.testing.assert_allclose(kin.ag, data.Ag, atol=1e-11)
    np.testing.assert_allclose(kin.rnea(v, a), pin.rnea(model, data, q, v, a), atol=1e-10)
