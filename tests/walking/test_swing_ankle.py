"""Swing ankle relief (not in the paper): a swinging sole pitches instead of its ankle's limit."""

import math

import numpy as np
import pytest

import wbcomp
from wbcomp.exceptions import ConfigError, ParameterError
from wbcomp.walking.controller_config import WalkingControllerConfig
from wbcomp.walking.swing_ankle import (
    SwingAnkleRelief,
    SwingAnkleReliefConfig,
    sole_pitch_per_ankle,
)

DT = 0.004
LO, HI = np.array([-0.8, -0.8]), np.array([0.8, 0.8])
SWING = np.array([False, False])
STAND = np.array([True, True])


def relief(gain=(1.0, 1.0), **cfg):
    """A relief on a 2-joint command ``[left ankle, right ankle]``."""
    return SwingAnkleRelief(SwingAnkleReliefConfig(**cfg), (0, 1), LO, HI, np.array(gain), DT)


def test_inside_the_margins_the_relief_is_zero():
    r = relief(margin=0.05)
    np.testing.assert_array_equal(r.update(np.array([-0.74, 0.74]), SWING), [0.0, 0.0])


@pytest.mark.parametrize("gain", [1.0, -1.0])
def test_a_swinging_ankle_past_the_margin_is_relieved_by_its_deficit(gain):
    r = relief(gain=(gain, gain), margin=0.05)
    out = r.update(np.array([-0.78, 0.79]), SWING)
    np.testing.assert_allclose(out, [gain * 0.03, -gain * 0.04])
    # the IK then holds the ankle at the margin with the relief applied: a fixed point
    q_free = np.array([-0.78, 0.79])
    for _ in range(5):
        out = r.update(q_free + out / gain, SWING)
    np.testing.assert_allclose(out, [gain * 0.03, -gain * 0.04])


def test_the_relief_follows_the_ankle_back_and_is_clamped():
    r = relief(margin=0.05, limit=0.1)
    assert r.update(np.array([-1.0, 0.0]), SWING)[0] == pytest.approx(0.1)
    q_ik = np.array([-0.75 + 0.1, 0.0])  # the free ankle is back inside the margin
    r.update(q_ik + np.array([0.05, 0.0]), SWING)
    assert r.relief[0] == pytest.approx(0.0)


def test_a_standing_foot_returns_at_its_rate_and_a_disabled_relief_stays_zero():
    r = relief(margin=0.05, return_rate=1.0)
    r.update(np.array([-0.85, 0.0]), SWING)
    before = r.relief[0]
    r.update(np.array([0.0, 0.0]), STAND)
    assert r.relief[0] == pytest.approx(before - 1.0 * DT)
    off = relief(enabled=False)
    assert not off.update(np.array([-0.85, 0.85]), SWING).any()
    r.reset()
    assert not r.relief.any()


def test_invalid_arguments_name_the_field():
    with pytest.raises(ParameterError):
        relief(gain=(1.0, 0.0))
    with pytest.raises(ParameterError):
        SwingAnkleRelief(SwingAnkleReliefConfig(margin=0.5), (0, 1), LO, LO + 0.5, np.ones(2), DT)
    with pytest.raises(ConfigError) as info:
        WalkingControllerConfig.from_dict({"swing_ankle": {"margin": -0.1}})
    assert info.value.path == "controller.config.swing_ankle.margin"


def test_switch_and_preset():
    assert WalkingControllerConfig.from_dict(None).swing_ankle.enabled
    assert not WalkingControllerConfig.from_dict({"swing_ankle": False}).swing_ankle.enabled
    assert not WalkingControllerConfig.from_dict({"preset": "paper"}).swing_ankle.enabled


def test_the_sole_turns_with_its_ankle_pitch_on_bhr6p():
    robot = wbcomp.load_robot("bhr6p")
    for side in ("left", "right"):
        k = sole_pitch_per_ankle(robot, robot.q_stand, side)
        assert math.isclose(abs(k), 1.0, rel_tol=1e-3), side
