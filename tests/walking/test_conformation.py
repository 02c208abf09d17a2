"""Sole conformation (not in the paper): the law of its corrections and the sole tilt."""

import math

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError, ParameterError
from wbcomp.walking.conformation import SoleConformation, SoleConformationConfig, sole_tilt

DT = 0.004
CLAMP = np.radians([5.0, 5.0])
STAND = np.array([True, True])
LOADED = np.array([400.0, 400.0])


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def run(conf, n, tilt, offset, fz=LOADED, standing=STAND):
    for _ in range(n):
        out = conf.update(np.asarray(tilt), np.asarray(offset), CLAMP, np.asarray(fz), standing)
    return out.copy()


def test_follows_a_conforming_sole_up_to_where_it_rests_at_the_rate():
    """Toes on a box edge, heel down: the sole is 10 deg toe-up, the compliance's offset
    saturated at -5 deg (pushing toe-up): the correction goes to alpha - offset = -5 deg at
    ``rate`` and stops there (the IK's sole then matches the real one)."""
    conf = SoleConformation(SoleConformationConfig(rate=0.5), DT)
    tilt = np.radians([[0.0, 0.0], [0.0, -10.0]])
    off = np.radians([[0.0, 0.0], [0.0, -5.0]])
    c = run(conf, 10, tilt, off)
    assert c[1, 1] == pytest.approx(-10 * 0.5 * DT)  # rate-limited
    assert c[0].tolist() == [0.0, 0.0]  # the other foot: no push, no correction
    c = run(conf, 200, tilt, off)
    assert c[1, 1] == pytest.approx(math.radians(-5.0))  # the real sole, not beyond
    assert c[1, 0] == 0.0


def test_never_follows_a_sole_tipping_against_the_compliance():
    """The robot rolls forward over a sole's toes (sole toe-down) while the compliance turns
    it toe-up: the correction stays zero."""
    conf = SoleConformation(SoleConformationConfig(), DT)
    c = run(conf, 300, np.radians([[0.0, 8.0], [6.0, 0.0]]), np.radians([[0.0, -3.0], [-3.0, 0.0]]))
    assert np.array_equal(c, np.zeros((2, 2)))


def test_activation_threshold_and_limit():
    conf = SoleConformation(SoleConformationConfig(activation=0.3, limit=math.radians(8.0)), DT)
    # below 30 % of the clamp (1.5 deg): held
    c = run(conf, 300, np.radians([[0.0, 20.0], [0.0, 0.0]]), np.radians([[0.0, 1.4], [0.0, 0.0]]))
    assert c[0, 1] == 0.0
    # above it: follows, clamped to the limit
    c = run(conf, 1000, np.radians([[0.0, 20.0], [0.0, 0.0]]), np.radians([[0.0, 1.6], [0.0, 0.0]]))
    assert c[0, 1] == pytest.approx(math.radians(8.0))


def test_returns_to_zero_when_unloaded_and_holds_when_the_push_stops():
    conf = SoleConformation(SoleConformationConfig(rate=1.0), DT)
    tilt = np.radians([[-9.0, 0.0], [0.0, 0.0]])
    c = run(conf, 400, tilt, np.radians([[-5.0, 0.0], [0.0, 0.0]]))
    assert c[0, 0] == pytest.approx(math.radians(-4.0))
    # loaded, the compliance no longer pushes: held
    c = run(conf, 100, tilt, np.zeros((2, 2)))
    assert c[0, 0] == pytest.approx(math.radians(-4.0))
    # swinging (not standing) or unloaded: back to zero at the rate
    held = c[0, 0]
    c = run(conf, 5, tilt, np.zeros((2, 2)), standing=np.array([False, True]))
    assert c[0, 0] == pytest.approx(held + 5 * 1.0 * DT)
    c = run(conf, 200, tilt, np.zeros((2, 2)), fz=np.array([10.0, 400.0]))
    assert c[0, 0] == 0.0


def test_non_finite_inputs_hold_and_disabled_stays_zero():
    conf = SoleConformation(SoleConformationConfig(), DT)
    tilt = np.radians([[0.0, -9.0], [0.0, -9.0]])
    off = np.radians([[0.0, -5.0], [0.0, -5.0]])
    c = run(conf, 50, tilt, off).copy()
    nan_tilt = tilt.copy()
    nan_tilt[0, 1] = math.nan
    c2 = run(conf, 10, nan_tilt, off, fz=np.array([400.0, math.nan]))
    assert c2[0, 1] == c[0, 1] and c2[1, 1] == c[1, 1]
    off_conf = SoleConformation(SoleConformationConfig(enabled=False), DT)
    assert np.array_equal(run(off_conf, 50, tilt, off), np.zeros((2, 2)))


def test_config_and_dt_validated():
    with pytest.raises(ConfigError, match="activation"):
        SoleConformationConfig.from_dict({"activation": 1.5}, "conformation")
    with pytest.raises(ConfigError, match="rate"):
        SoleConformationConfig.from_dict({"rate": 0.0}, "conformation")
    with pytest.raises(ConfigError, match="unknown"):
        SoleConformationConfig.from_dict({"gain": 1.0}, "conformation")
    with pytest.raises(ParameterError, match="dt"):
        SoleConformation(dt=0.0)


@pytest.mark.parametrize("yaw", [0.0, 0.7, -2.5])
def test_sole_tilt_inverts_the_offset_rotation_whatever_the_yaw(yaw):
    """The real sole is the plan turned by R_x(roll) R_y(pitch) (the compliance offsets'
    rotation) and then yawed about its own normal: the tilt is (roll, pitch)."""
    roll, pitch = 0.12, -0.2
    R_plan = np.stack([rot_z(yaw), rot_z(yaw + 0.3)])
    R_real = np.stack(
        [R_plan[0] @ rot_x(roll) @ rot_y(pitch) @ rot_z(0.4), R_plan[1] @ rot_y(pitch)]
    )
    t = sole_tilt(R_plan, R_real)
    np.testing.assert_allclose(t[0], [roll, pitch], atol=1e-12)
    np.testing.assert_allclose(t[1], [0.0, pitch], atol=1e-12)
