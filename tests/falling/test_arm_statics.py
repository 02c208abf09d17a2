"""Static arm torques τ = −Jᵀ F and the weight share on the hands."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.falling.arm_statics import (
    arm_joint_indices,
    arm_static_torques,
    resting_hand_forces,
    torque_ratio,
)


def _hand_positions(robot, q):
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return [
        data.oMf[robot.frame_id(f)].translation.copy()
        for f in (robot.frames.l_hand, robot.frames.r_hand)
    ]


def test_torques_do_the_virtual_work_of_the_hand_forces(bhr6p):
    """τ · δq = −F · δx for a small arm motion (the actuators balance the ground force)."""
    q = bhr6p.q_stand.copy()
    forces = np.array([[30.0, -10.0, 150.0], [-20.0, 5.0, 120.0]])
    tau = arm_static_torques(bhr6p, q, forces)
    arm = arm_joint_indices(bhr6p)
    rng = np.random.default_rng(0)
    dq = 1e-6 * rng.standard_normal(6)
    q2 = q.copy()
    q2[[7 + i for i in arm]] += dq
    dx = np.array(_hand_positions(bhr6p, q2)) - np.array(_hand_positions(bhr6p, q))
    np.testing.assert_allclose(tau @ dq, -np.sum(forces * dx), rtol=1e-4)


def test_a_hanging_arm_pulled_along_itself_carries_no_elbow_torque(bhr6p):
    q = bhr6p.q_stand.copy()
    names = list(bhr6p.joint_names)
    for side in ("left", "right"):
        for j in bhr6p.arm_joints[side]:
            q[7 + names.index(j)] = 0.0
    q[3:7] = [0.0, 0.0, 0.0, 1.0]
    tau = arm_static_torques(bhr6p, q, np.array([[0.0, 0.0, -100.0]] * 2))
    assert torque_ratio(bhr6p, tau) < 1e-9  # the force acts along the straight arm


def test_weight_share_on_the_hands(bhr6p):
    q = bhr6p.q_stand.copy()
    weight = pin.computeTotalMass(bhr6p.model) * 9.81
    com_x = pin.centerOfMass(bhr6p.model, bhr6p.model.createData(), q)[0]
    hand_x = np.mean([p[0] for p in _hand_positions(bhr6p, q)])
    rear = com_x - 0.5 * (hand_x - com_x)  # the CoM a third of the way to the hands
    f = resting_hand_forces(bhr6p, q, rear)
    np.testing.assert_allclose(f[:, 2].sum(), weight / 3.0, rtol=1e-9)
    assert np.all(f[:, :2] == 0.0)
    with pytest.raises(ParameterError, match="rear_x"):
        resting_hand_forces(bhr6p, q, hand_x + 0.1)
    with pytest.raises(ParameterError, match="hand_forces"):
        arm_static_torques(bhr6p, q, np.zeros(3))
