"""Ankle compliance of both feet (Eqs. (18)-(21)) on the compliance core."""

import dataclasses
import math

import numpy as np
import pytest

from wbcomp.control import PRESETS
from wbcomp.exceptions import ConfigError, ParameterError
from wbcomp.walking.ankle import AnkleCompliance, AnkleComplianceConfig, default_axes

DT = 0.004


def wrench(fz_l, fz_r, tau_l=(0.0, 0.0), tau_r=(0.0, 0.0)):
    return np.array([[fz_l, *tau_l], [fz_r, *tau_r]], dtype=float)


def run(ankle, measured, fz_des, tau_des, n, delta_tau=None):
    for _ in range(n):
        out = ankle.update(measured, fz_des, tau_des, delta_tau)
    return out


def test_default_axes_are_the_table_i_presets():
    axes = default_axes()
    for name, preset in (("z", "ankle_z"), ("roll", "ankle_roll"), ("pitch", "ankle_pitch")):
        p = PRESETS[preset]
        a = axes[name]
        assert (a.k1, a.k2, a.b, a.R, a.Q, a.dp_limit) == (p.k1, p.k2, p.b, p.R, p.Q, p.dp_limit)
    assert axes["z"].dp_limit == pytest.approx(0.02)
    assert axes["roll"].dp_limit == pytest.approx(math.radians(5.0))
    ankle = AnkleCompliance(dt=DT)
    np.testing.assert_allclose(ankle.limits, [0.02, math.radians(5.0), math.radians(5.0)])
    assert ankle.controller.n == 6


@pytest.mark.parametrize("desired_force", ["measured_total", "pattern"])
def test_equal_measured_and_desired_wrenches_keep_the_offsets_zero(desired_force):
    """Time-varying loads that match their references never move the feet."""
    ankle = AnkleCompliance(AnkleComplianceConfig(desired_force=desired_force), DT)
    rng = np.random.default_rng(0)
    for k in range(500):
        s = 0.5 + 0.5 * math.sin(2 * math.pi * k * DT)  # weight shifting between the feet
        fz = np.array([490.0 * s, 490.0 * (1 - s)])
        tau = rng.normal(scale=5.0, size=(2, 2)) * fz[:, None] / 490.0
        measured = np.column_stack([fz, tau])
        out = ankle.update(measured, fz, tau, None)
        assert np.all(out.offset == 0.0)
    np.testing.assert_allclose(out.desired, measured)


@pytest.mark.parametrize(
    ("axis", "sign"),
    [(0, 1.0), (1, 1.0), (2, 1.0)],
)
def test_an_excess_of_force_or_torque_moves_the_foot_away(axis, sign):
    """Sign convention of wbcomp.control: f - f^d > 0 makes the offset grow (Eq. (18) alone)."""
    ankle = AnkleCompliance(AnkleComplianceConfig(desired_force="pattern", damping=None), DT)
    measured = wrench(245.0, 245.0)
    excess = [50.0, 5.0, 5.0][axis]
    measured[0, axis] += excess
    out = run(ankle, measured, np.array([245.0, 245.0]), np.zeros((2, 2)), 300)
    assert sign * out.offset[0, axis] > 0.0
    others = [j for j in range(3) if j != axis]
    assert np.all(out.offset[0, others] == 0.0)
    assert np.all(out.offset[1] == 0.0)
    # at rest, Δp = compliance x error (Eq. (17) with Δp̈ = Δṗ = 0)
    g = ankle.controller.gains[axis]
    out = run(ankle, measured, np.array([245.0, 245.0]), np.zeros((2, 2)), 3000)
    assert out.offset[0, axis] == pytest.approx(g.steady_state_compliance * excess, rel=1e-3)


def test_offsets_stay_within_their_clamps():
    ankle = AnkleCompliance(dt=DT)
    limits = ankle.limits
    rng = np.random.default_rng(1)
    worst = np.zeros(3)
    for _ in range(40):  # random loads, each held for 0.2 s, plus per-tick noise
        measured = rng.uniform([0.0, -400.0, -400.0], [3000.0, 400.0, 400.0], size=(2, 3))
        fz_des = rng.uniform(0.0, 490.0, size=2)
        tau_des = rng.uniform(-50.0, 50.0, size=(2, 2))
        delta = rng.normal(scale=40.0, size=2)
        for _ in range(50):
            noisy = measured + rng.normal(scale=20.0, size=(2, 3))
            out = ankle.update(noisy, fz_des, tau_des, delta)
            assert np.all(np.abs(out.offset) <= limits + 1e-12)
            worst = np.maximum(worst, np.abs(out.offset).max(axis=0))
    assert np.all(worst >= 0.5 * limits)  # the random errors do drive the feet far


def test_eq_19_shares_are_added_to_the_desired_torques():
    """Δτ^d is split by the measured vertical forces and added to the pattern torques."""
    ankle = AnkleCompliance(AnkleComplianceConfig(desired_force="pattern"), DT)
    measured = wrench(300.0, 100.0, (1.0, 2.0), (-1.0, 0.5))
    tau_des = np.array([[0.5, -0.5], [1.0, 1.5]])
    delta = np.array([8.0, -4.0])
    out = ankle.update(measured, np.array([300.0, 100.0]), tau_des, delta)
    np.testing.assert_allclose(out.delta_tau[0], 0.75 * delta)
    np.testing.assert_allclose(out.delta_tau[1], 0.25 * delta)
    np.testing.assert_allclose(out.delta_tau.sum(axis=0), delta)
    np.testing.assert_allclose(out.desired[:, 1:], tau_des + out.delta_tau)


def test_measured_total_reference_follows_the_load():
    """A hoisted robot (no ground force) wants no force: offsets return to zero."""
    ankle = AnkleCompliance(dt=DT)
    # standing on a box under the left foot: the left foot yields, the right reaches down
    out = run(ankle, wrench(350.0, 140.0), np.array([245.0, 245.0]), np.zeros((2, 2)), 1500)
    np.testing.assert_allclose(out.desired[:, 0], [245.0, 245.0])
    assert out.offset[0, 0] > 0.005 and out.offset[1, 0] < -0.005
    # lifted: both forces vanish
    out = run(ankle, wrench(0.0, 0.0), np.array([245.0, 245.0]), np.zeros((2, 2)), 750)
    np.testing.assert_allclose(out.desired, 0.0)
    assert np.all(np.abs(out.offset[:, 0]) < 1e-3)
    # the pattern reference instead keeps asking m g / 2: the feet reach for the ground
    ankle = AnkleCompliance(AnkleComplianceConfig(desired_force="pattern"), DT)
    out = run(ankle, wrench(0.0, 0.0), np.array([245.0, 245.0]), np.zeros((2, 2)), 750)
    np.testing.assert_allclose(out.offset[:, 0], -0.02)


def test_force_rate_deadband_and_clamp():
    cfg = AnkleComplianceConfig(
        rate_deadband=(1e4, 100.0, 100.0),
        rate_error_limit=(500, 50, 50),
        rate_lead_time=(0.0, 0.0, 0.0),
        desired_force="pattern",
    )
    ankle = AnkleCompliance(cfg, DT)
    fz = np.array([245.0, 245.0])
    ankle.update(wrench(245.0, 245.0), fz, np.zeros((2, 2)))
    out = ankle.update(wrench(255.0, 245.0), fz, np.zeros((2, 2)))  # small step: in the band
    assert np.all(out.rate_error == 0.0)
    out = ankle.update(wrench(1500.0, 245.0), fz, np.zeros((2, 2)))  # impact: passes, clamped
    assert out.rate_error[0, 0] == pytest.approx(500.0)
    assert np.all(out.rate_error[1] == 0.0)
    # without deadband or clamp the rate error is the plain forward difference
    plain = AnkleCompliance(AnkleComplianceConfig(rate_deadband=0.0, rate_error_limit=math.inf), DT)
    plain.update(wrench(245.0, 245.0), fz, np.zeros((2, 2)))
    out = plain.update(wrench(255.0, 245.0), fz, np.zeros((2, 2)))
    assert out.rate_error[0, 0] > 0.0


def test_force_rate_lead_adds_the_rate_error_at_t_kappa1_over_kappa2():
    t = 0.01
    cfg = AnkleComplianceConfig(rate_lead_time=(t, t, t), desired_force="pattern")
    plain = AnkleComplianceConfig(
        rate_deadband=0.0, rate_error_limit=math.inf, rate_lead_time=0.0, desired_force="pattern"
    )
    outs = []
    for c in (cfg, plain):
        ankle = AnkleCompliance(c, DT)
        fz = np.array([245.0, 245.0])
        ankle.update(wrench(245.0, 245.0), fz, np.zeros((2, 2)))
        outs.append(ankle.update(wrench(255.0, 245.0, (1.0, 0.0)), fz, np.zeros((2, 2))))
    led, rate = outs[0].rate_error, outs[1].rate_error  # rate: the filters' ḟ - ḟ^d
    assert rate[0, 0] > 0.0 and rate[0, 1] > 0.0  # inside the default deadband
    kappa = ankle.controller.kappa
    lead = t * np.abs(kappa[:3, 0] / kappa[:3, 1])
    np.testing.assert_allclose(led[0], lead * rate[0], rtol=1e-9)
    assert lead[0] * abs(kappa[0, 1]) == pytest.approx(t * abs(kappa[0, 0]))  # κ2 e' = t κ1 e
    np.testing.assert_array_equal(led[1], 0.0)


def test_non_finite_measurements_are_rejected_and_counted():
    ankle = AnkleCompliance(dt=DT)
    fz = np.array([245.0, 245.0])
    ankle.update(wrench(300.0, 190.0), fz, np.zeros((2, 2)))
    bad = wrench(np.nan, 190.0, (np.inf, 0.0))
    for _ in range(10):
        out = ankle.update(bad, fz, np.zeros((2, 2)))
        assert np.all(np.isfinite(out.offset))
    assert ankle.controller.fault
    assert ankle.controller.fault_count[0] == 10


def test_disabled_compliance_keeps_zero_offsets_but_reports_the_references():
    ankle = AnkleCompliance(AnkleComplianceConfig(enabled=False), DT)
    out = run(ankle, wrench(400.0, 90.0), np.array([245.0, 245.0]), np.zeros((2, 2)), 100)
    assert np.all(out.offset == 0.0)
    np.testing.assert_allclose(out.desired[:, 0], [245.0, 245.0])


def test_reset_zeroes_the_state():
    ankle = AnkleCompliance(dt=DT)
    run(ankle, wrench(400.0, 90.0), np.array([245.0, 245.0]), np.zeros((2, 2)), 200)
    assert np.any(ankle.offset != 0.0)
    ankle.reset()
    assert np.all(ankle.offset == 0.0)
    assert not ankle.controller.fault


def test_config_from_dict():
    assert AnkleComplianceConfig.from_dict({"enabled": False}).enabled is False
    assert AnkleComplianceConfig.from_dict(None) == AnkleComplianceConfig()
    cfg = AnkleComplianceConfig.from_dict(
        {"z": {"R": 300.0, "derivative": {"cutoff": 20.0}}, "rate_deadband": [1.0, 2.0, 3.0]}
    )
    assert cfg.z.R == 300.0
    assert cfg.z.derivative.cutoff == 20.0
    assert cfg.z.derivative.derivative_limit == default_axes()["z"].derivative.derivative_limit
    assert cfg.z.k1 == PRESETS["ankle_z"].k1
    assert cfg.rate_deadband == (1.0, 2.0, 3.0)


@pytest.mark.parametrize(
    ("data", "path"),
    [
        ({"stiffness": 1.0}, "ankle_compliance.stiffness"),
        ({"z": {"R": -1.0}}, "ankle_compliance.z.R"),
        ({"z": 3}, "ankle_compliance.z"),
        ({"desired_force": "model"}, "ankle_compliance.desired_force"),
        ({"rate_deadband": [1.0, 2.0]}, "ankle_compliance.rate_deadband"),
        ({"rate_lead_time": [0.01, -0.01, 0.0]}, "ankle_compliance.rate_lead_time"),
        ("yes", "ankle_compliance"),
    ],
)
def test_config_errors_name_the_field(data, path):
    with pytest.raises(ConfigError) as info:
        AnkleComplianceConfig.from_dict(data, "ankle_compliance")
    assert info.value.path == path


def test_bad_shapes_raise():
    ankle = AnkleCompliance(dt=DT)
    with pytest.raises(ParameterError):
        ankle.update(np.zeros(6), np.zeros(2), np.zeros((2, 2)))


def test_landed_force_limit_lets_the_z_axis_absorb_an_impact():
    """A landed foot follows its measured force only up to the limit: the excess moves it away."""
    free = AnkleCompliance(AnkleComplianceConfig(landed_force_limit=math.inf), DT)
    capped = AnkleCompliance(AnkleComplianceConfig(landed_force_limit=100.0), DT)
    landed = np.array([False, True])
    measured = wrench(490.0, 60.0)
    for ankle in (free, capped):  # below the limit both follow the measured force
        out = ankle.update(measured, np.array([490.0, 0.0]), np.zeros((2, 2)), landed=landed)
        assert out.desired[1, 0] == pytest.approx(60.0)
        assert out.offset[1, 0] == 0.0
    impact = wrench(490.0, 900.0)
    for _ in range(5):
        out_free = free.update(impact, np.array([490.0, 0.0]), np.zeros((2, 2)), landed=landed)
        out_cap = capped.update(impact, np.array([490.0, 0.0]), np.zeros((2, 2)), landed=landed)
    assert out_free.desired[1, 0] == pytest.approx(900.0)
    assert out_free.offset[1, 0] == 0.0
    assert out_cap.desired[1, 0] == pytest.approx(100.0)
    assert out_cap.offset[1, 0] > 0.0  # yields (moves up, away from the obstacle)


def test_landed_height_limit_bounds_the_yield_while_a_foot_is_landed_early():
    """An impact on a foot landed early moves the z offsets by at most the limit, then ±0.02 m."""
    free = AnkleCompliance(AnkleComplianceConfig(landed_height_limit=None), DT)
    bounded = AnkleCompliance(AnkleComplianceConfig(landed_height_limit=0.003), DT)
    landed = np.array([False, True])
    impact = wrench(490.0, 1500.0)
    for _ in range(40):
        out_free = free.update(impact, np.array([490.0, 0.0]), np.zeros((2, 2)), landed=landed)
        out_b = bounded.update(impact, np.array([490.0, 0.0]), np.zeros((2, 2)), landed=landed)
    assert out_free.offset[1, 0] > 0.003
    assert out_b.offset[1, 0] == pytest.approx(0.003)
    assert out_b.offset[0, 0] == pytest.approx(-0.003)
    for _ in range(40):  # the planned touch-down: the full clamp again
        out_b = bounded.update(impact, np.array([245.0, 245.0]), np.zeros((2, 2)))
    assert out_b.offset[1, 0] > 0.003
    bounded.reset()
    assert bounded.controller.bounds[1][0::3] == pytest.approx([0.02, 0.02])


@pytest.mark.parametrize(
    ("data", "path"),
    [
        ({"landed_height_limit": 0}, "ankle_compliance.landed_height_limit"),
        ({"landed_force_limit": 0}, "ankle_compliance.landed_force_limit"),
        ({"landed_force_limit": "x"}, "ankle_compliance.landed_force_limit"),
    ],
)
def test_new_limits_are_validated(data, path):
    with pytest.raises(ConfigError) as err:
        AnkleComplianceConfig.from_dict(data, "ankle_compliance")
    assert err.value.path == path


def test_foot_damping_turns_a_loaded_foot_until_the_torque_error_vanishes():
    """Eq. (18) alone is stiff at rest; the damping term keeps turning, within the clamp."""
    plain = AnkleCompliance(AnkleComplianceConfig(desired_force="pattern", damping=None), DT)
    damped = AnkleCompliance(
        AnkleComplianceConfig(desired_force="pattern", damping=300.0, damping_leak_time=10.0),
        DT,
    )
    measured = wrench(490.0, 0.0, tau_l=(0.0, 30.0))  # CoP 6 cm behind the wanted one
    for ankle in (plain, damped):
        out = run(ankle, measured, np.array([490.0, 0.0]), np.zeros((2, 2)), 50)  # 0.2 s
    assert 0.0 < plain.output.offset[0, 2] < math.radians(0.5)  # Eq. (18) alone: stiff
    # damping adds ~ T·n·err/D = 0.2 s · 30 / 300 = 0.02 rad (minus a 2 % leak)
    extra = damped.output.offset[0, 2] - plain.output.offset[0, 2]
    assert extra == pytest.approx(0.2 * 30.0 / 300.0, rel=0.05)
    out = run(damped, measured, np.array([490.0, 0.0]), np.zeros((2, 2)), 2000)
    assert out.offset[0, 2] == pytest.approx(math.radians(5.0))  # clamped
    # an unloaded foot only leaks back: e^(-8 s / 10 s) of the clamp is left after 8 s
    out = run(damped, wrench(0.0, 0.0), np.zeros(2), np.zeros((2, 2)), 2000)
    assert out.offset[0, 2] == pytest.approx(math.radians(5.0) * math.exp(-0.8), abs=5e-3)


def test_foot_damping_is_scaled_to_the_robot_mass():
    """for_mass keeps the sole's turn rate per CoP error: D grows with the load."""
    base = AnkleComplianceConfig()
    heavy = base.for_mass(90.0)
    assert heavy.damping == pytest.approx(base.damping * 90.0 / base.reference_mass)
    assert heavy.reference_mass == 90.0
    assert heavy.for_mass(90.0) == heavy  # the same law again
    assert base.for_mass(base.reference_mass) == base
    assert AnkleComplianceConfig(damping=None).for_mass(90.0).damping is None
    with pytest.raises(ConfigError):
        base.for_mass(math.nan)
    # the same CoP error under a load 90/50 times larger turns the sole at the same rate
    rates = []
    for mass, fz in ((50.0, 490.0), (90.0, 882.0)):
        cfg = AnkleComplianceConfig(desired_force="pattern", damping_leak_time=1e3)
        ankle = AnkleCompliance(cfg.for_mass(mass), DT)
        plain = AnkleCompliance(dataclasses.replace(cfg, damping=None), DT)
        measured = wrench(fz, 0.0, tau_l=(0.0, 0.06 * fz))  # CoP 6 cm behind
        for a in (ankle, plain):
            run(a, measured, np.array([fz, 0.0]), np.zeros((2, 2)), 25)
        rates.append(ankle.output.offset[0, 2] - plain.output.offset[0, 2])
    assert rates[1] == pytest.approx(rates[0], rel=1e-6)


@pytest.mark.parametrize("key", ["damping", "damping_leak_time", "damping_min_force"])
def test_damping_settings_are_validated(key):
    with pytest.raises(ConfigError) as err:
        AnkleComplianceConfig.from_dict({key: -1.0}, "ankle_compliance")
    assert err.value.path == f"ankle_compliance.{key}"


def test_foot_damping_roll_sign_matches_eq_18():
    """More roll torque than wanted turns the foot the same way as Eq. (18) does."""
    plain = AnkleCompliance(AnkleComplianceConfig(desired_force="pattern", damping=None), DT)
    damped = AnkleCompliance(AnkleComplianceConfig(desired_force="pattern"), DT)
    measured = wrench(490.0, 0.0, tau_l=(20.0, 0.0))
    for ankle in (plain, damped):
        run(ankle, measured, np.array([490.0, 0.0]), np.zeros((2, 2)), 50)
    assert plain.output.offset[0, 1] > 0.0
    assert damped.output.offset[0, 1] > plain.output.offset[0, 1]


def test_foot_damping_does_not_wind_up_and_freezes_on_a_rejected_sample():
    cfg = AnkleComplianceConfig(desired_force="pattern", damping=100.0, damping_leak_time=1e3)
    ankle = AnkleCompliance(cfg, DT)
    lim = math.radians(5.0)
    far = wrench(490.0, 0.0, tau_l=(0.0, 80.0))
    out = run(ankle, far, np.array([490.0, 0.0]), np.zeros((2, 2)), 3000)  # 12 s at the clamp
    assert out.offset[0, 2] == pytest.approx(lim)
    assert ankle._damp[0, 1] <= lim + 1e-12  # the state itself stays inside the limit
    # the error reverses: the foot leaves the clamp at once (no stored excess to unwind)
    back = wrench(490.0, 0.0, tau_l=(0.0, -80.0))
    out = run(ankle, back, np.array([490.0, 0.0]), np.zeros((2, 2)), 25)  # 0.1 s
    assert out.offset[0, 2] < lim - 0.02
    # a NaN sample: the damping state only leaks (here: stays), it does not integrate
    before = ankle._damp.copy()
    nan = wrench(490.0, 0.0, tau_l=(0.0, math.nan))
    run(ankle, nan, np.array([490.0, 0.0]), np.zeros((2, 2)), 10)
    np.testing.assert_allclose(ankle._damp, before * math.exp(-10 * DT / 1e3))


# ------------------------------------------------------------------ DCM torque (dcm_cop_gain)


def test_dcm_error_moves_the_desired_cop_and_is_split_by_eq_19():
    """Δτ = (F Δc_y, -F Δc_x), Δc = gain (ξ - ξ^d), added to Δτ^d before the Eq. (19) split."""
    cfg = AnkleComplianceConfig(desired_force="pattern", dcm_cop_gain=(1.0, 0.5))
    ankle = AnkleCompliance(cfg, DT)
    measured = wrench(300.0, 100.0)
    tau_des = np.array([[0.5, -0.5], [1.0, 1.5]])
    delta = np.array([8.0, -4.0])
    err = np.array([-0.05, 0.02])  # DCM 5 cm behind, 2 cm to the left of its reference
    out = ankle.update(measured, np.array([300.0, 100.0]), tau_des, delta, dcm_error=err)
    # CoP 5 cm back (τ_p = +F 0.05) and 1 cm left (τ_r = +F 0.01), F = 400 N
    np.testing.assert_allclose(out.dcm_torque, [4.0, 20.0])
    np.testing.assert_allclose(out.delta_tau.sum(axis=0), delta + out.dcm_torque)
    np.testing.assert_allclose(out.delta_tau[0], 0.75 * (delta + out.dcm_torque))
    np.testing.assert_allclose(out.desired[:, 1:], tau_des + out.delta_tau)
    # without a posture torque the DCM torque alone is split
    out = ankle.update(measured, np.array([300.0, 100.0]), tau_des, None, dcm_error=err)
    np.testing.assert_allclose(out.delta_tau.sum(axis=0), [4.0, 20.0])


def test_dcm_cop_shift_is_clamped_ignores_nan_and_can_be_switched_off():
    ankle = AnkleCompliance(AnkleComplianceConfig(dcm_cop_gain=(1.0, 1.0)), DT)
    measured = wrench(245.0, 245.0)
    fz, tau = np.array([245.0, 245.0]), np.zeros((2, 2))
    out = ankle.update(measured, fz, tau, None, dcm_error=np.array([0.5, -0.5]))
    np.testing.assert_allclose(out.dcm_torque, [-490.0 * 0.1, -490.0 * 0.1])  # 0.1 m clamp
    out = ankle.update(measured, fz, tau, None, dcm_error=np.array([math.nan, 0.02]))
    np.testing.assert_allclose(out.dcm_torque, [490.0 * 0.02, 0.0])
    out = ankle.update(measured, fz, tau, None, dcm_error=None)  # hoisted / not given
    np.testing.assert_array_equal(out.dcm_torque, 0.0)
    np.testing.assert_array_equal(out.delta_tau, 0.0)
    off = AnkleCompliance(AnkleComplianceConfig(dcm_cop_gain=(0.0, 0.0)), DT)
    out = off.update(measured, fz, tau, None, dcm_error=np.array([0.05, 0.05]))
    np.testing.assert_array_equal(out.dcm_torque, 0.0)
    # the default acts along the heading only
    out = AnkleCompliance(dt=DT).update(measured, fz, tau, None, dcm_error=np.array([0.05, 0.05]))
    np.testing.assert_allclose(out.dcm_torque, [0.0, -490.0 * 0.05])


def test_a_heel_cop_that_catches_a_lagging_dcm_is_not_undone():
    """Sole on its heel (CoP 0.135 m behind the centre), DCM behind its reference.

    Without the DCM torque the heel CoP is a torque error and the ankle plantarflexes
    (Eq. (18) and the damping term turn the toes down, which on a sole that cannot turn
    further turns the robot back); with it the desired CoP is where the recovery needs it.
    """
    fz = 485.0
    heel = wrench(0.0, fz, tau_r=(0.0, 0.135 * fz))  # right foot in single support
    fz_des, tau_des = np.array([0.0, fz]), np.zeros((2, 2))
    err = np.array([-0.135, 0.0])  # the CoP the neutral capture-point law puts at the heel
    cfg = AnkleComplianceConfig(desired_force="pattern", dcm_cop_limit=0.2)
    plain, dcm = AnkleCompliance(cfg, DT), AnkleCompliance(cfg, DT)
    for _ in range(100):  # 0.4 s
        plain.update(heel, fz_des, tau_des, None)
        dcm.update(heel, fz_des, tau_des, None, dcm_error=err)
    assert plain.output.offset[1, 2] > math.radians(2.0)  # toes down by degrees
    np.testing.assert_allclose(dcm.output.desired[1, 2], 0.135 * fz)
    assert abs(dcm.output.offset[1, 2]) < 1e-9


@pytest.mark.parametrize(
    ("data", "path"),
    [
        ({"dcm_cop_gain": [1.0]}, "ankle_compliance.dcm_cop_gain"),
        ({"dcm_cop_gain": [1.0, -0.5]}, "ankle_compliance.dcm_cop_gain"),
        ({"dcm_cop_gain": 1.0}, "ankle_compliance.dcm_cop_gain"),
        ({"dcm_cop_limit": 0.0}, "ankle_compliance.dcm_cop_limit"),
        ({"dcm_cop_limit": math.inf}, "ankle_compliance.dcm_cop_limit"),
    ],
)
def test_dcm_cop_settings_are_validated(data, path):
    with pytest.raises(ConfigError) as err:
        AnkleComplianceConfig.from_dict(data, "ankle_compliance")
    assert err.value.path == path


SOLES = np.array([[-0.11, 0.10, -0.069, 0.069]] * 2)  # Talos-sized rectangles [m]


def test_desired_cop_is_kept_inside_the_sole_less_the_margin():
    """A posture torque beyond the sole's capacity is cut at the edge less ``cop_margin``."""
    cfg = AnkleComplianceConfig(desired_force="pattern")
    ankle = AnkleCompliance(cfg, DT, SOLES)
    measured = wrench(800.0, 100.0)
    fz = np.array([800.0, 100.0])
    out = ankle.update(measured, fz, np.zeros((2, 2)), np.array([-120.0, 200.0]))
    # CoP asked for: (-τ_p, τ_r) / f_z, each inside [edge + 0.02, edge - 0.02]
    np.testing.assert_allclose(out.desired[:, 1], -fz * (0.069 - 0.02))
    np.testing.assert_allclose(out.desired[:, 2], fz * (0.11 - 0.02))
    np.testing.assert_allclose(out.delta_tau.sum(axis=0), [-120.0, 200.0])  # Eq. (19) as is
    small = ankle.update(measured, fz, np.zeros((2, 2)), np.array([9.0, -9.0]))
    np.testing.assert_allclose(small.desired[:, 1:], small.delta_tau)  # inside: unchanged
    free = AnkleCompliance(AnkleComplianceConfig(desired_force="pattern", cop_margin=None), DT)
    wide = free.update(measured, fz, np.zeros((2, 2)), np.array([-120.0, 200.0]))
    np.testing.assert_allclose(wide.desired[:, 1:], wide.delta_tau)


def test_a_margin_that_leaves_no_sole_or_bad_bounds_raise():
    with pytest.raises(ParameterError, match="cop_margin"):
        AnkleCompliance(AnkleComplianceConfig(cop_margin=0.07), DT, SOLES)
    with pytest.raises(ParameterError, match="sole_bounds"):
        AnkleCompliance(AnkleComplianceConfig(), DT, SOLES[:, :3])


def z_difference(ankle, roll, n=250):
    measured = wrench(550.0, 350.0)  # the left foot carries more than half of 900 N
    for _ in range(n):
        out = ankle.update(measured, np.array([450.0, 450.0]), np.zeros((2, 2)), tilt=roll)
    return float(out.offset[0, 0] - out.offset[1, 0]), out


def test_tilt_guard_holds_the_z_difference_that_leans_the_robot_further():
    """Retracting the loaded left foot leans the robot left (roll < 0): held there only."""
    s, out = z_difference(AnkleCompliance(dt=DT), np.array([-0.05, 0.0]))
    assert s == pytest.approx(0.0, abs=1e-12)
    s_right, _ = z_difference(AnkleCompliance(dt=DT), np.array([0.05, 0.0]))
    s_free, _ = z_difference(AnkleCompliance(AnkleComplianceConfig(tilt_guard=False), DT), None)
    assert s_right > 0.005 and s_right == pytest.approx(s_free)
    # the mirrored case: the right foot loaded, the robot leaning right
    ankle = AnkleCompliance(dt=DT)
    for _ in range(250):
        out = ankle.update(
            wrench(350.0, 550.0), np.array([450.0, 450.0]), np.zeros((2, 2)), tilt=[0.05, 0.0]
        )
    assert out.offset[0, 0] - out.offset[1, 0] == pytest.approx(0.0, abs=1e-12)


def test_tilt_guard_leaves_a_single_support_alone():
    ankle = AnkleCompliance(dt=DT)
    out = ankle.update(wrench(900.0, 0.0), np.array([450.0, 450.0]), np.zeros((2, 2)))
    for _ in range(100):
        out = ankle.update(
            wrench(900.0, 0.0), np.array([450.0, 450.0]), np.zeros((2, 2)), tilt=[-0.05, 0.0]
        )
    assert out.offset[0, 0] - out.offset[1, 0] > 0.005
