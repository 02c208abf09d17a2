"""Sole conformation (not in the paper): the law of its corrections and the sole tilt."""

import math

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError, ParameterError
from wbcomp.walking import _kernels
from wbcomp.walking.conformation import SoleConformation, SoleConformationConfig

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


def soles(tilt, yaw=0.0):
    """Base-frame sole rotations R_z(yaw) R_x(roll) R_y(pitch) for tilts (2, 2) (base = world)."""
    return tuple(rot_z(yaw) @ rot_x(float(r)) @ rot_y(float(p)) for r, p in np.asarray(tilt))


def ik_offset(offset):
    """The (2, 3) offsets with roll/pitch ``offset`` (2, 2) and a z column."""
    off = np.full((2, 3), 0.005)
    off[:, 1:] = offset
    return off


def run(conf, n, tilt, offset, fz=LOADED, standing=STAND, leveling=None):
    """``n`` periods with the compliance's offsets ``offset`` (the IK's: plus ``leveling``)."""
    R = soles(tilt)
    none = np.zeros(2, dtype=bool)
    lev = np.zeros((2, 2)) if leveling is None else np.asarray(leveling)
    for _ in range(n):
        push = ik_offset(offset)
        off = ik_offset(np.asarray(offset) + lev)
        out = conf.step(np.eye(3), R, push, off, CLAMP, np.asarray(fz, float), standing, none)
        # the corrections are added to the IK's roll/pitch, the height is left alone, the
        # compliance's own offsets are not touched
        np.testing.assert_array_equal(off, ik_offset(np.asarray(offset) + lev + out))
        np.testing.assert_array_equal(push, ik_offset(offset))
    return out.copy()


@pytest.mark.slow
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
def test_sole_tilt_is_about_the_soles_own_axes_whatever_the_heading(yaw):
    """The real sole is R_z(yaw) R_x(roll) R_y(pitch) (the compliance offsets' rotation on a
    yawed level sole), the base anywhere: the tilt is (roll, pitch), whatever the yaw (a
    drift of the robot's heading does not mix roll into pitch)."""
    roll, pitch = 0.12, -0.2
    R_world = (rot_z(yaw) @ rot_x(roll) @ rot_y(pitch), rot_z(yaw + 0.3) @ rot_y(pitch))
    R_wb = rot_z(1.1) @ rot_x(0.3)
    R_bs = tuple(R_wb.T @ R for R in R_world)
    conf = SoleConformation(SoleConformationConfig(), DT)
    conf.step(R_wb, R_bs, np.zeros((2, 3)), np.zeros((2, 3)), CLAMP, LOADED, STAND, ~STAND)
    np.testing.assert_allclose(conf.tilt[0], [roll, pitch], atol=1e-12)
    np.testing.assert_allclose(conf.tilt[1], [0.0, pitch], atol=1e-12)


def test_the_rule_reads_the_compliance_not_the_leveling():
    """A landing foot's swing leveling (-3 deg, decaying) is in the IK's offset but is no
    push of the compliance (0.5 deg here, under its 1.5 deg activation): no correction. The
    target counts the leveling: with the compliance pushing, the IK's sole ends at the real
    one."""
    conf = SoleConformation(SoleConformationConfig(), DT)
    tilt = np.radians([[0.0, -9.0], [0.0, 0.0]])
    lev = np.radians([[0.0, -3.0], [0.0, 0.0]])
    c = run(conf, 300, tilt, np.radians([[0.0, -0.5], [0.0, 0.0]]), leveling=lev)
    assert c[0, 1] == 0.0
    c = run(conf, 600, tilt, np.radians([[0.0, -2.0], [0.0, 0.0]]), leveling=lev)
    assert c[0, 1] == pytest.approx(math.radians(-9.0 + 2.0 + 3.0))


def test_an_early_touch_counts_as_standing():
    conf = SoleConformation(SoleConformationConfig(), DT)
    R = soles(np.radians([[0.0, -9.0], [0.0, -9.0]]))
    push = ik_offset(np.radians([[0.0, -5.0], [0.0, -5.0]]))
    for _ in range(20):
        off = push.copy()
        conf.step(np.eye(3), R, push, off, CLAMP, LOADED, np.array([False, False]), STAND)
    assert (conf.correction[:, 1] < 0.0).all()
    conf.reset()
    assert not conf.correction.any() and not conf.tilt.any()


@pytest.mark.skipif(_kernels.conformation_step is None, reason="needs numba")
def test_compiled_step_matches_the_reference():
    rng = np.random.default_rng(7)
    for _ in range(200):
        R_wb = rot_z(rng.uniform(-3, 3)) @ rot_x(rng.uniform(-0.3, 0.3))
        R_bl, R_br = (rot_x(a) @ rot_y(b) for a, b in rng.uniform(-0.3, 0.3, (2, 2)))
        push = rng.uniform(-0.09, 0.09, (2, 3))
        offset = push + rng.uniform(-0.03, 0.03, (2, 3))
        fz = rng.choice([0.0, 30.0, 400.0, math.nan], 2)
        contact, touched = rng.random(2) < 0.6, rng.random(2) < 0.3
        c0 = rng.uniform(-0.2, 0.2, (2, 2))
        outs = []
        for fn in (_kernels.conformation_step, _kernels.conformation_step_reference):
            corr, tilt, off = c0.copy(), np.zeros((2, 2)), offset.copy()
            fn(
                R_wb,
                R_bl,
                R_br,
                push,
                off,
                CLAMP,
                fz,
                contact,
                touched,
                corr,
                tilt,
                0.3,
                0.003,
                0.2,
                50.0,
            )
            outs.append((corr, tilt, off))
        for a, b in zip(*outs, strict=True):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-15)


def test_push_and_offset_must_be_three_columns():
    conf = SoleConformation(SoleConformationConfig(), DT)
    with pytest.raises(ParameterError, match="offset"):
        conf.step(
            np.eye(3), soles(np.zeros((2, 2))), np.zeros((2, 3)), np.zeros((2, 2)), CLAMP, LOADED,
            STAND, STAND,
        )  # fmt: skip
    with pytest.raises(ParameterError, match="push"):
        conf.step(np.eye(3), soles(np.zeros((2, 2))), [0.0], np.zeros((2, 3)), CLAMP, LOADED,
                  STAND, STAND)  # fmt: skip
