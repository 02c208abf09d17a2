"""The resting posture on knees and hands chosen by the arm statics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from wbcomp.exceptions import ConfigError, ControlError
from wbcomp.falling.controller_config import RestStageConfig
from wbcomp.falling.rest_posture import (
    RestPostureConfig,
    choose_rest_posture,
    fit_distance,
    knee_hand_distance,
    motion_touchdown,
    place_on_knees_and_hands,
    rest_candidate,
    rest_candidates,
    select_rest_posture,
)

#: A small grid: the tests check the search, not the shipped ranges.
SMALL = RestPostureConfig(
    hip_offsets=(-0.15, 0.0, 0.15), shoulder_offsets=(-0.3, 0.0, 0.3), elbow_values=(0.15,)
)


def _pad_points(robot, q, frames):
    """World positions of the contact points of the bodies on ``frames`` (n, 3) [m]."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    out = []
    for body in robot.contact_bodies:
        if body.frame in frames:
            T = data.oMf[robot.frame_id(body.frame)]
            out.append(np.asarray(body.points) @ T.rotation.T + T.translation)
    return np.vstack(out)


def _lowest(robot, q, frames):
    return float(_pad_points(robot, q, frames)[:, 2].min())


@pytest.fixture(scope="module")
def touchdown(bhr6p, packaged_motion):
    return motion_touchdown(bhr6p, packaged_motion)


@pytest.fixture(scope="module")
def candidates(bhr6p, touchdown):
    return rest_candidates(bhr6p, touchdown[0], SMALL)


def test_placement_puts_knees_and_hands_on_the_ground(bhr6p, touchdown):
    q = place_on_knees_and_hands(bhr6p, touchdown[0])
    f = bhr6p.frames
    assert q is not None
    np.testing.assert_allclose(_lowest(bhr6p, q, (f.l_knee, f.r_knee)), 0.0, atol=1e-9)
    np.testing.assert_allclose(_lowest(bhr6p, q, (f.l_hand, f.r_hand)), 0.0, atol=1e-6)


def test_touchdown_distance_is_the_placed_postures(bhr6p, touchdown):
    q_joints, distance = touchdown
    cand = rest_candidate(bhr6p, q_joints)
    assert cand is not None and 0.5 < distance < 1.2  # [m] the modelled BHR-6P touchdown
    np.testing.assert_allclose(cand.distance, knee_hand_distance(bhr6p, cand.q), atol=1e-9)
    assert 0.0 < cand.torque_ratio < 1.0 and cand.chest_height > 0.1


def _pads_mean(robot, q, frames):
    return _pad_points(robot, q, frames).mean(0)


@pytest.mark.parametrize("pitch", [0.3, 1.57, 2.0])  # [rad] the pelvis x axis past the vertical
def test_distance_is_forwards_whatever_the_base_pitch(bhr6p, touchdown, pitch):
    yaw = 0.4  # [rad]
    R = pin.rpy.rpyToMatrix(0.0, pitch, yaw)
    q = bhr6p.configuration(touchdown[0], np.zeros(3), R)
    f = bhr6p.frames
    delta = _pads_mean(bhr6p, q, (f.l_hand, f.r_hand)) - _pads_mean(bhr6p, q, (f.l_knee, f.r_knee))
    heading = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    np.testing.assert_allclose(knee_hand_distance(bhr6p, q), delta @ heading, atol=1e-9)


def test_selection_keeps_the_distance_and_prefers_the_smallest_change(candidates, touchdown):
    cfg = SMALL
    chosen = select_rest_posture(candidates, touchdown[1], cfg)
    assert abs(chosen.distance - touchdown[1]) <= cfg.distance_tolerance
    within = [
        c
        for c in candidates
        if abs(c.distance - touchdown[1]) <= cfg.distance_tolerance
        and c.torque_ratio <= cfg.max_torque_ratio
    ]
    assert within and chosen.change == min(c.change for c in within)
    strict = RestPostureConfig(**{**SMALL.to_dict(), "max_torque_ratio": 0.0})
    least = select_rest_posture(candidates, touchdown[1], strict)  # none within: least ratio
    near = [c for c in candidates if abs(c.distance - touchdown[1]) <= cfg.distance_tolerance]
    assert least.torque_ratio == min(c.torque_ratio for c in near)


def test_a_longer_distance_loads_the_arms_more(candidates):
    short, long = (select_rest_posture(candidates, d, SMALL) for d in (0.75, 1.0))
    assert long.distance > short.distance and long.torque_ratio > short.torque_ratio


def test_fit_distance_closes_the_difference(bhr6p, candidates, touchdown):
    chosen = select_rest_posture(candidates, touchdown[1], SMALL)
    target = chosen.distance + 0.03
    fitted = fit_distance(bhr6p, chosen, target)
    np.testing.assert_allclose(fitted.distance, target, atol=1e-4)
    arm = [bhr6p.joint_q_index(j) for s in ("left", "right") for j in bhr6p.arm_joints[s]]
    np.testing.assert_allclose(fitted.q[arm], chosen.q[arm])  # only the hips move


def test_no_candidate_raises(bhr6p, touchdown):
    high = RestPostureConfig(**{**SMALL.to_dict(), "min_chest_height": 5.0})
    with pytest.raises(ControlError, match="no resting posture"):
        choose_rest_posture(bhr6p, touchdown[0], touchdown[1], high)


def test_rest_stage_config_names_a_bad_field():
    with pytest.raises(ConfigError, match=r"rest\.posture\.max_torque_ratio"):
        RestStageConfig.from_dict({"posture": {"max_torque_ratio": 2.0}}, "rest")
    assert not RestStageConfig().enabled
