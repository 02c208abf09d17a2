"""The protective arm posture from the kinematics: arm chains, the swing IK, compliant joints."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbcomp.falling.arm_posture import (
    SWING_STEP,
    arm_chain,
    compliance_joints,
    shoulder_centre,
    shoulder_joints,
    swing_arm,
    swing_range,
)
from wbcomp.falling.wholebody import WholeBodyFallMap

SIDES = ("left", "right")


def _arm_vector(robot, q, side):
    return robot.frame_position(q, robot.frames.hand(side)) - shoulder_centre(robot, q, side)


def _rot_y(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def test_the_arm_chains_run_from_the_torso_to_the_hand(bhr6p, talos):
    for side in SIDES:
        assert arm_chain(bhr6p, side) == tuple(bhr6p.arm_joints[side])
        assert shoulder_joints(bhr6p, side) == tuple(bhr6p.arm_joints[side][:2])
        chain = arm_chain(talos, side)
        assert chain == tuple(f"arm_{side}_{i}_joint" for i in range(1, 8))
        assert shoulder_joints(talos, side) == chain[:3]


def test_a_shoulder_pitch_joint_swings_the_arm_alone(bhr6p):
    q_bent = WholeBodyFallMap(bhr6p).q_bent
    for side in SIDES:
        q = swing_arm(bhr6p, q_bent, side, 1.2)
        pitch = bhr6p.joint_q_index(bhr6p.arm_joints[side][0])
        changed = np.flatnonzero(np.abs(q - q_bent) > 1e-9)
        assert changed.tolist() == [pitch]
        np.testing.assert_allclose(q[pitch], q_bent[pitch] - 1.2, atol=1e-9)  # axis +y


@pytest.mark.parametrize("forward", [0.4, 1.0, 1.8])
def test_talos_swings_its_arm_about_the_lateral_axis_by_its_three_shoulder_joints(talos, forward):
    q_bent = WholeBodyFallMap(talos).q_bent
    for side in SIDES:
        q = swing_arm(talos, q_bent, side, forward)
        want = _rot_y(-forward) @ _arm_vector(talos, q_bent, side)
        np.testing.assert_allclose(_arm_vector(talos, q, side), want, atol=1e-6)
        moved = {talos.joint_names[i - 7] for i in np.flatnonzero(np.abs(q - q_bent) > 1e-9)}
        assert moved <= set(shoulder_joints(talos, side))
        assert np.all(q[7:] >= talos.q_min) and np.all(q[7:] <= talos.q_max)


def test_the_swing_range_of_a_shoulder_pitch_joint_is_its_joint_range(bhr6p):
    q_bent = WholeBodyFallMap(bhr6p).q_bent
    i = bhr6p.joint_q_index("l_shoulder_pitch")
    lo, hi = swing_range(bhr6p, q_bent, "left")
    # swing = q_stand - q (axis +y); the IK keeps 0.05 rad off the limits, 5 % of the
    # arm length of residual is about 0.05 rad more
    assert abs(hi - (q_bent[i] - bhr6p.q_min[i - 7])) < SWING_STEP + 0.06
    assert abs(lo - (q_bent[i] - bhr6p.q_max[i - 7])) < SWING_STEP + 0.06


def test_the_compliant_swing_joint_is_the_one_of_lateral_axis(bhr6p, talos):
    for robot in (bhr6p, talos):
        q = robot.q_stand.copy()
        for side in SIDES:
            q = swing_arm(robot, q, side, 1.0)
        joints = compliance_joints(robot, q)
        for side in SIDES:
            swing, roll, elbow = joints[side]
            assert elbow == robot.joint_name(robot.arm_joints[side][2])
            assert {swing, roll} <= set(shoulder_joints(robot, side)) and swing != roll
        if robot is bhr6p:
            assert joints == {s: tuple(bhr6p.arm_joints[s]) for s in SIDES}
        else:
            assert joints["left"][0] == "arm_left_2_joint"  # the roll joint, turned sideways
