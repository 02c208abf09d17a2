"""Actuator torque limits of the simulator at impacts: every reported torque within them.

The torques the simulator reports (``gt/joint_torques``, the last substep of each period)
are the ones it applies; with the second-order servo they must never exceed
``robot.tau_max`` (to rounding), also when the torque-saturated active set is busy:
landings, hand impacts of a fall, an active set that does not settle.
"""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.falling.experiments import MODES
from wbcomp.runner import run_task
from wbcomp.sim import ContactSimulator, SimConfig

from .test_kernel import _check, _pair, _run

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


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
@pytest.mark.parametrize("height", [0.2, 0.3])
def test_landing_torques_stay_within_the_limits(bhr6p, kernel, height):
    """Dropped from 20-30 cm onto stiff legs: the landing overloads them, they yield.

    (Before the consistent active set: 3x and 36x the limits at the touchdown.)
    """
    sim = ContactSimulator(bhr6p, SimConfig(kernel=kernel))
    sim.reset(_dropped(bhr6p, height))
    worst = _worst_ratio(sim, [bhr6p.q_stand[7:]] * 100)
    assert sim.saturated.any()  # the limits did act
    assert worst <= 1.0 + TOL, worst


def test_landing_kernels_agree(bhr6p):
    sims = _pair(bhr6p)
    worst = _run(
        bhr6p, sims, [np.asarray(bhr6p.q_stand[7:], dtype=float)] * 100, _dropped(bhr6p, 0.2)
    )
    assert np.array_equal(sims[0].saturated, sims[1].saturated)
    _check(worst, scale=100.0)  # (as test_kernel.py's saturated fall)


@pytest.mark.parametrize("kernel", ["numpy", "numba"])
def test_grow_only_fallback_respects_the_limits(bhr6p, kernel):
    """With no pivoting iterations at all every saturated substep takes the fallback."""
    sim = ContactSimulator(bhr6p, SimConfig(kernel=kernel))
    sim.ACTIVE_SET_ITERATIONS = 0  # (an instance override: the grow-only phase at once)
    sim.reset(_dropped(bhr6p, 0.3))
    worst = _worst_ratio(sim, [bhr6p.q_stand[7:]] * 100)
    assert sim.saturated.any() and sim.active_set_fallbacks > 0
    assert worst <= 1.0 + TOL, worst
    sim.reset()
    assert sim.active_set_fallbacks == 0


@pytest.mark.parametrize("mode", ["compliant", "rigid"])
def test_fall_forward_torques_stay_within_the_limits(bhr6p, mode):
    """Fig. 8b's fall: hand, knee and torso impacts (before: 10x / 33x the limits)."""
    result = run_task("fall_forward", overrides=dict(MODES[mode]), robot=bhr6p)
    tau = result.log["gt/joint_torques"]
    ratio = np.abs(tau) / bhr6p.tau_max
    assert result.metrics["fallen"]
    assert ratio.max() <= 1.0 + TOL, (ratio.max(), result.log["t"][ratio.max(axis=1).argmax()])
