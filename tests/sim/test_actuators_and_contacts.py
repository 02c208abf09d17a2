"""Unilateral contacts and torque-limited actuators, checked at every substep.

With ``dt = substep`` each :meth:`~wbcomp.sim.ContactSimulator.step` is one substep, so
the contact forces and joint rates read after every step are those of every substep.
"""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.sim import BoxConfig, ContactSimulator, PushConfig, SimConfig, TerrainConfig

ONE_SUBSTEP = SimConfig(dt=0.001, substep=0.001)


def _min_normal_force(sim, cmd, n):
    """Smallest normal force [N] of any point over ``n`` substeps, and the largest total."""
    worst, peak = np.inf, 0.0
    for _ in range(n):
        sim.step(cmd)
        points, forces, _ = sim.contact_state()
        _, normal = sim.terrain.penetration(points)
        fn = (forces * normal).sum(axis=1)
        worst = min(worst, float(fn.min()))
        peak = max(peak, float(fn.sum()))
    return worst, peak


@pytest.mark.parametrize("height", [0.1, 0.3, 0.6])
def test_contact_never_pulls_at_any_substep_of_a_hard_landing(bhr6p, height):
    """Dropped onto stiff legs: the landing saturates the knees and the soles bounce.

    (Before pulling points were released: -130 N, -522 N and -396 N on one point.)
    """
    q0 = bhr6p.q_stand.copy()
    q0[2] += height
    sim = ContactSimulator(bhr6p, ONE_SUBSTEP)
    sim.reset(q0)
    worst, peak = _min_normal_force(sim, bhr6p.q_stand[7:], 600)
    assert peak > 2.0 * bhr6p.mass * 9.81  # an impact
    assert sim.saturated.any()
    assert worst >= 0.0, worst


def test_contact_never_pulls_on_a_box_edge(bhr6p):
    """Landing with the toes of the left sole on a box edge (normals of top and sides)."""
    sole = bhr6p.frame_position(bhr6p.q_stand, "l_sole")
    box = BoxConfig(center=(sole[0] + 0.12, sole[1]), size=(0.1, 0.25), height=0.03)
    q0 = bhr6p.q_stand.copy()
    q0[2] += 0.3
    sim = ContactSimulator(bhr6p, ONE_SUBSTEP, terrain=TerrainConfig(boxes=(box,)))
    sim.reset(q0)
    worst, _ = _min_normal_force(sim, bhr6p.q_stand[7:], 600)
    assert worst >= 0.0, worst


def test_back_driven_joint_yields_like_a_torque_limited_actuator(bhr6p):
    """A hand pushed far beyond what the arm can hold, in free flight.

    The shoulder and elbow saturate and are back-driven by the load past their velocity
    limits (a torque-limited actuator, not a rigid stop on the rate), while the torque
    they report never exceeds their limit.
    """
    names = list(bhr6p.joint_names)
    arm = [names.index(n) for n in ("l_shoulder_pitch", "l_shoulder_roll", "l_elbow_pitch")]
    q0 = bhr6p.q_stand.copy()
    q0[2] += 5.0  # no contact
    push = PushConfig(name="load", frame="l_hand", start=0.005, duration=0.03, force=(0, 0, 600))
    sim = ContactSimulator(bhr6p, ONE_SUBSTEP, actions=[push])
    sim.reset(q0)
    v_max, tau_max = np.asarray(bhr6p.v_max), np.asarray(bhr6p.tau_max)
    rate, torque = 0.0, 0.0
    for _ in range(40):
        sim.step(bhr6p.q_stand[7:])
        rate = max(rate, float((np.abs(sim.v[6:][arm]) / v_max[arm]).max()))
        tau = np.abs(sim.ground_truth().joint_torques)
        torque = max(torque, float((tau / tau_max).max()))
    assert sim.saturated[arm].any()
    assert rate > 1.5, rate  # back-driven past the velocity limit
    assert torque <= 1.0 + 1e-9, torque
