from __future__ import annotations

import math

import numpy as np
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.falling.fall_simulation import simulate
from wbcomp.falling.pendulum import FallModel, SagittalGeometry
from wbcomp.falling.profiles import ViaPointProfile

MODEL = FallModel()


def test_profile_derivatives_and_range():
    p = ViaPointProfile(0.8, (0.55, 0.6), (0.3, 0.25))
    t = np.linspace(-0.1, 0.7, 801)
    v, d1, d2 = p.evaluate(t)
    h = 1e-6
    vp, d1p, _ = p.evaluate(t + h)
    vm, d1m, _ = p.evaluate(t - h)
    np.testing.assert_allclose(d1, (vp - vm) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(d2, (d1p - d1m) / (2 * h), atol=1e-3)
    assert v.min() >= 0.55 - 1e-12 and v.max() <= 0.8 + 1e-12
    assert v[0] == 0.8 and v[-1] == pytest.approx(0.6)
    for ti in (-0.05, 0.1, 0.3, 0.42, 0.9):
        np.testing.assert_allclose(p.at(ti), [x.item() for x in p.evaluate(ti)], atol=1e-12)
    with pytest.raises(ParameterError):
        ViaPointProfile(0.0, (1.0,), (0.0,))
    with pytest.raises(ParameterError):
        ViaPointProfile(0.0, (1.0, 2.0), (0.1,))


def test_leg_triangle_derivatives():
    for length in (0.55, 0.65, 0.75):
        h = 1e-6
        g1, g2 = MODEL._gamma_derivatives(length)
        assert g1 == pytest.approx(
            (MODEL.gamma(length + h) - MODEL.gamma(length - h)) / (2 * h), rel=1e-5
        )
        d1p, _ = MODEL._gamma_derivatives(length + h)
        d1m, _ = MODEL._gamma_derivatives(length - h)
        assert g2 == pytest.approx((d1p - d1m) / (2 * h), rel=1e-4)
        da = (MODEL.alpha(length + h) - MODEL.alpha(length - h)) / (2 * h)
        assert MODEL._alpha_rate(length, 2.0) == pytest.approx(2.0 * da, rel=1e-5)
        kappa = MODEL.knee_angle(length)
        assert MODEL.length_from_knee_angle(kappa) == pytest.approx(length)


def test_points_are_consistent_with_the_pendulum():
    # standing: the model points are the geometry's
    g = MODEL.geometry
    pts = MODEL.points(g.knee_joint, MODEL.stand_thigh_angle, 0.0, MODEL.stand_lower_leg_angle)
    for name in ("knee", "mass", "hip", "waist", "chest", "head"):
        np.testing.assert_allclose(pts[name], getattr(g, name), atol=1e-12)
    # any leg length and angle: the mass point is at distance l from the toe, angle θ
    theta, length = 0.3, 0.6
    beta = theta + MODEL.alpha(length)
    a = MODEL.lower_leg_length
    joint = (g.toe[0] + a * math.sin(beta), a * math.cos(beta))
    pts = MODEL.points(joint, theta - MODEL.gamma(length), 0.4, beta)
    np.testing.assert_allclose(
        pts["mass"], (g.toe[0] + length * math.sin(theta), length * math.cos(theta)), atol=1e-12
    )
    np.testing.assert_allclose(pts["knee"], MODEL.knee_contact(beta), atol=1e-12)


def test_model_validation():
    with pytest.raises(ParameterError):
        FallModel(leg_length_range=(0.6, 0.7))  # does not contain the standing length
    with pytest.raises(ParameterError):
        FallModel(flywheel_range=(0.1, 1.0))
    with pytest.raises(ParameterError):
        FallModel(mass=0.0)
    with pytest.raises(ParameterError):
        FallModel(geometry=SagittalGeometry(knee_joint=(-0.3, 0.41)))  # knee behind the toe line
    with pytest.raises(ParameterError):
        SagittalGeometry(toe=(0.1, 0.05))


def test_passive_single_model_conserves_energy():
    sim = simulate(
        MODEL, ViaPointProfile.constant(MODEL.stand_length), ViaPointProfile.constant(0.0),
        MODEL.stand_angle + 0.05, 0.5, two_phase=False, dt=1e-3,
    )  # fmt: skip
    m, g, inertia, length = MODEL.mass, MODEL.gravity, MODEL.inertia, MODEL.stand_length
    energy = 0.5 * (m * length**2 + inertia) * sim.rate**2 + m * g * length * np.cos(sim.angle)
    assert sim.ended
    np.testing.assert_allclose(energy, energy[0], rtol=1e-8)
    assert np.isnan(sim.events.knee_time)
    assert abs(sim.chest_z[-1]) < 1e-9 and np.all(sim.chest_z[:-1] > 0.0)


def test_telescoping_phase_balances_angular_momentum():
    leg = ViaPointProfile(MODEL.stand_length, (0.55,), (0.5,))
    fly = ViaPointProfile(0.0, (0.8,), (0.6,))
    sim = simulate(MODEL, leg, fly, MODEL.stand_angle + 0.2, 0.8, dt=5e-4)
    p1 = (sim.phase == 1) & (sim.t < sim.events.knee_time - 0.01)
    t, th, thd = sim.t[p1], sim.angle[p1], sim.rate[p1]
    length, _, _ = leg.evaluate(t)
    gamma = np.array([MODEL.gamma(v) for v in length])
    psi, _, _ = fly.evaluate(t)
    theta_f = th - gamma + psi
    m, inertia = MODEL.mass, MODEL.inertia
    dt = np.diff(t)
    theta_f_rate = np.diff(theta_f) / dt
    mid = 0.5 * (t[1:] + t[:-1])
    lm, _, _ = leg.evaluate(mid)
    H = m * lm**2 * 0.5 * (thd[1:] + thd[:-1]) + inertia * theta_f_rate
    dH = np.diff(H) / np.diff(mid)
    th_mid2 = 0.25 * (th[:-2] + 2 * th[1:-1] + th[2:])
    torque = m * MODEL.gravity * length[1:-1] * np.sin(th_mid2)
    np.testing.assert_allclose(dH, torque, rtol=2e-3, atol=0.5)


def test_knee_touchdown_event_and_impact_map():
    leg = ViaPointProfile(MODEL.stand_length, (0.55,), (0.45,))
    fly = ViaPointProfile(0.0, (0.6, 0.0), (0.4, 0.4))
    sim = simulate(MODEL, leg, fly, MODEL.stand_angle + 0.2, 0.8)
    ev = sim.events
    assert sim.ended and ev.knee_time < ev.chest_time
    k = int(np.argmax(sim.phase == 2))
    assert sim.t[k - 1] == sim.t[k] == ev.knee_time
    assert abs(sim.knee_z[k - 1]) < 1e-9
    assert np.all(sim.knee_z[: k - 1] > 0.0)
    # the knee stays put in phase 2
    np.testing.assert_allclose(sim.knee_z[k:], 0.0, atol=1e-12)
    np.testing.assert_allclose(sim.knee_x[k:], ev.knee_position[0])
    # angular momentum about the knee axis is conserved through the impact
    m, inertia, b = MODEL.mass, MODEL.inertia, MODEL.thigh_length
    length, length_rate, _ = leg.evaluate(ev.knee_time)
    th, thd = sim.angle[k - 1], sim.rate[k - 1]
    g = MODEL.geometry
    mass = np.array([g.toe[0] + length * math.sin(th), length * math.cos(th)])
    v_mass = length_rate * np.array([math.sin(th), math.cos(th)]) + length * thd * np.array(
        [math.cos(th), -math.sin(th)]
    )
    r = mass - np.array(ev.knee_joint_position)
    g1, _ = MODEL._gamma_derivatives(float(length))
    thigh_rate = thd - g1 * length_rate
    _, psi_rate, _ = fly.evaluate(ev.knee_time)
    h_before = m * (r[1] * v_mass[0] - r[0] * v_mass[1]) + inertia * (thigh_rate + psi_rate)
    h_after = (m * b * b + inertia) * sim.rate[k] + inertia * psi_rate
    assert h_after == pytest.approx(h_before, rel=1e-9)
    assert np.linalg.norm(r) == pytest.approx(b)
    assert ev.knee_impulse > 0.0 and ev.knee_force > 0.0 and ev.knee_speed > 0.0
    # knee extends as the thigh rotates about the knee
    assert np.all(np.diff(sim.knee_angle[k:]) * np.sign(sim.rate[k:-1]) >= -1e-12)
    assert abs(sim.chest_z[-1]) < 1e-9


def test_impact_force_estimate():
    sim = simulate(
        MODEL, ViaPointProfile.constant(MODEL.stand_length), ViaPointProfile.constant(0.0),
        MODEL.stand_angle + 0.2, 0.8, two_phase=False,
    )  # fmt: skip
    ev = sim.events
    assert ev.chest_force == pytest.approx(
        ev.chest_speed * math.sqrt(MODEL.chest_stiffness * ev.chest_effective_mass)
    )
    assert 0.0 < ev.chest_effective_mass <= MODEL.mass
