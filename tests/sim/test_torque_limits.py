"""Actuator torque limits of the simulator at impacts: every reported torque within them.

The torques the simulator reports (``gt/joint_torques``, the last substep of each period)
are the ones it applies; with the second-order servo they must never exceed
``robot.tau_max`` (to rounding), also when the torque-saturated active set is busy:
landings, hand impacts of a fall, an active set that does not settle.
"""

from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin
import pytest

from experiments.falling import MODES
from wbcomp.runner import run_task
from wbcomp.sim import ContactSimulator, SimConfig

TOL = 1e-9  # relative


def _worst_ratio(sim, commands):
    """Largest ``|tau| / tau_max`` over the reported torques of the periods stepped."""
    tau_max = sim.servo.tau_max
    worst = 0.0
    for cmd in commands:
        sim.step(cmd)
        tau = np.asarray(sim.ground_truth().joint_torques)
        worst = max(worst, float((np.abs(tau) / tau_max).max()))
    return worst


def _dropped(robot, height):
    q = robot.q_stand.copy()
    q[2] += height
    return q


@pytest.mark.parametrize("height", [0.2, 0.3])
def test_landing_torques_stay_within_the_limits(bhr6p, height):
    """Dropped from 20-30 cm onto stiff legs: the landing overloads them, they yield.

    (Before the consistent active set: 3x and 36x the limits at the touchdown.)
    """
    sim = ContactSimulator(bhr6p, SimConfig())
    sim.reset(_dropped(bhr6p, height))
    worst = _worst_ratio(sim, [bhr6p.q_stand[7:]] * 100)
    assert sim.saturated.any()  # the limits did act
    assert worst <= 1.0 + TOL, worst


def test_grow_only_fallback_respects_the_limits(bhr6p):
    """With no pivoting iterations at all every saturated substep takes the fallback."""
    sim = ContactSimulator(bhr6p, SimConfig())
    sim.ACTIVE_SET_ITERATIONS = 0  # (an instance override: the grow-only phase at once)
    sim.reset(_dropped(bhr6p, 0.3))
    worst = _worst_ratio(sim, [bhr6p.q_stand[7:]] * 100)
    assert sim.saturated.any() and sim.active_set_fallbacks > 0
    assert worst <= 1.0 + TOL, worst
    sim.reset()
    assert sim.active_set_fallbacks == 0


@pytest.mark.parametrize("mode", ["compliant", "rigid"])
@pytest.mark.slow
def test_fall_forward_torques_stay_within_the_limits(bhr6p, mode):
    """Fig. 8b's fall: hand, knee and torso impacts (before: 10x / 33x the limits)."""
    result = run_task("fall_forward", overrides=dict(MODES[mode]), robot=bhr6p)
    tau = result.log["gt/joint_torques"]
    ratio = np.abs(tau) / bhr6p.tau_max
    assert result.metrics["fallen"]
    assert ratio.max() <= 1.0 + TOL, (ratio.max(), result.log["t"][ratio.max(axis=1).argmax()])


def test_torques_are_those_of_the_full_equations_of_motion(bhr6p):
    """In free flight, with the base velocity from the momentum at ``q`` (the unsaturated
    substep), the torques include the base's velocity-product terms (the centroidal
    ``Ȧ_G v`` that the next configuration's ``A_G`` brings back): they are the joint rows of
    ``M v̇ + n + D v = Sᵀτ`` with the base rows satisfied, not the rows at the momentum's
    base (``M`` with the rotor inertias, ``D`` the joints' viscous friction)."""
    damping = 5.0
    sim = ContactSimulator(bhr6p, SimConfig(armature=0.2, joint_damping=damping))
    rng = np.random.default_rng(3)
    q = bhr6p.q_stand.copy()
    q[2] += 5.0  # no contact
    v = np.zeros(bhr6p.nv)
    v[3:6] = [1.0, -2.0, 1.5]
    v[6:] = rng.uniform(-3.0, 3.0, bhr6p.nv - 6)  # fast joints: large Coriolis terms
    sim.reset(q, v)
    sim.step(bhr6p.q_stand[7:])
    q, v = sim.q, sim.v
    h = sim.config.substep
    a_j = rng.normal(0.0, 50.0, bhr6p.nv - 6)
    v_new = v.copy()
    v_new[6:] += h * a_j
    v_new[:6] = np.linalg.solve(sim._agb, sim._momentum - sim._agj @ v_new[6:])  # momentum at q
    tau = sim._joint_torques(v_new)
    # reference: M, n from Pinocchio; the base acceleration from the full base rows
    model = sim.model
    data = model.createData()
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    nle = pin.nonLinearEffects(model, data, q, v)
    a_b = np.linalg.solve(mass[:6, :6], -(mass[:6, 6:] @ a_j + nle[:6]))
    assert np.allclose(np.diag(mass)[6:] - np.diag(pin.crba(bhr6p.model, data, q))[6:], 0.2)
    expected = mass[6:, :6] @ a_b + mass[6:, 6:] @ a_j + nle[6:] + damping * v_new[6:]
    scale = np.abs(expected).max()
    np.testing.assert_allclose(tau, expected, rtol=0.0, atol=1e-9 * scale)
    # (the rows at the momentum's base differ by much more: what main reported)
    a_m = (v_new - v) / h
    plain = (mass @ a_m + nle)[6:]
    assert np.abs(plain - expected).max() > 1e-3 * scale


@pytest.mark.parametrize(("armature", "damping"), [(0.0, 0.0), (0.2, 5.0)])
def test_a_saturated_joint_accelerates_as_its_limit_over_its_inertia(bhr6p, armature, damping):
    """One elbow commanded far away in free flight, from rest, without gravity: at its
    torque limit it accelerates as ``τ_max / (M̃_jj + I_a + h d)``, ``M̃_jj`` its rigid-body
    inertia with the base free (the Schur complement of the base and the joint, the other
    joints held by their servos), ``I_a`` the rotor inertia and ``h d`` the viscous friction
    over the (implicit) substep ``h``. (The other joints' limits are raised: the shoulder
    would saturate too.)"""
    h = 0.001
    config = SimConfig(dt=h, substep=h, gravity=0.0, armature=armature, joint_damping=damping)
    j = list(bhr6p.joint_names).index("l_elbow_pitch")
    robot = copy.copy(bhr6p)
    robot.tau_max = np.where(np.arange(bhr6p.nv - 6) == j, bhr6p.tau_max, 1e6)
    sim = ContactSimulator(robot, config)
    q = bhr6p.q_stand.copy()
    q[2] += 5.0  # no contact
    sim.reset(q)
    cmd = bhr6p.q_stand[7:].copy()
    cmd[j] -= 0.5  # (towards flexion, inside the range)
    sim.step(cmd)
    model = pin.Model(bhr6p.model)
    mass = pin.crba(model, model.createData(), q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    x = [*range(6), 6 + j]
    rigid = 1.0 / np.linalg.inv(mass[np.ix_(x, x)])[-1, -1]
    expected = -bhr6p.tau_max[j] / (rigid + armature + h * damping)
    assert np.flatnonzero(sim.saturated).tolist() == [j]
    np.testing.assert_allclose(sim.ground_truth().joint_torques[j], -bhr6p.tau_max[j])
    np.testing.assert_allclose(sim.v[6 + j] / h, expected, rtol=1e-6)
