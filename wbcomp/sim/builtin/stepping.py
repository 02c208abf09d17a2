"""The control period of the built-in simulator: substeps, torque checks, divergence checks.

A period without actions and without torque-saturated joints runs in one kernel call
(:func:`~wbcomp.sim._kernels.period`, :func:`compiled_substeps`); the others substep by
substep (:func:`substep`), with the actions' wrenches evaluated mid-substep and the
saturated solve of :mod:`.saturation`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...exceptions import SimulationError
from ...interfaces import Observation
from .. import _kernels as _k

if TYPE_CHECKING:
    from ..simulator import ContactSimulator


def _cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors, written out (np.cross is slow on 3-vectors)."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def step(sim: ContactSimulator, q_cmd: np.ndarray) -> Observation:
    """Apply joint position command ``q_cmd`` (n_joints,) [rad] for one period.

    Raises:
        SimulationError: Command of the wrong shape or not finite, or the
            simulation diverged.
    """
    if not sim._reset_done:
        sim.reset()
    cmd = sim._take_command(q_cmd)
    servo = sim.servo
    servo.check_position = _k.begin_period(
        sim._q, sim._cmd, cmd, sim._kJA, sim._kST, servo.limit_position
    )
    refresh = sim._k % 2 == 0  # bodies far from the ground cannot reach it in 2 periods
    t0 = sim._k * sim.dt
    n, h = sim._n_sub, sim._h
    sim._impulse[:] = 0.0
    i = 0
    while i < n:
        if sim.actions or sim._any_sat:
            sim._substep(i * h, t0 + i * h, i == n - 1, refresh and i == 0)
            i += 1
        else:
            i = sim._compiled_substeps(i, refresh)
    sim._cmd = cmd
    sim._k += 1
    sim._end_period()
    return sim._observe()


def substep(sim: ContactSimulator, ih: float, t: float, last: bool, refresh: bool) -> None:
    """One substep ``ih`` [s] into the period starting at ``t - ih`` (see the module).

    ``refresh``: every contact point and the bodies near the terrain first. The
    substep of the actions and of the torque-saturated joints; the others run in
    :func:`~wbcomp.sim._kernels.period`.
    """
    servo = sim.servo
    q, v = sim._q, sim._v
    v_new = sim._vbufs[0] if sim._vbufs[0] is not v else sim._vbufs[1]
    any_sat = sim._any_sat
    phase = (1 if (sim.actions or any_sat) else 3) | (8 if refresh else 0)
    q_new = np.empty(sim.nq)  # (written by phase 2)
    args = (q, v, v_new, ih)
    flags = (servo.ideal, servo.limit_position and servo.check_position, last)
    ig = (q_new,)
    _k.substep(*sim._kargs, *args, phase, *flags, *ig)
    wrench = sim._wrench
    if sim.actions:  # evaluated mid-substep, held over it
        fa, ma = sim._actions_wrench(t + 0.5 * sim._h, sim._twists)
        wrench[:3] += fa
        wrench[3:] += ma
    if not sim._watch and servo.limit_torque and wrench[2] > sim._impact_force:
        sim._watch = True  # an impact (contact force > 1.5 m g)
    tau = None
    if not any_sat:
        if phase & 1 and not phase & 2:
            _k.substep(*sim._kargs, *args, 2, *flags, *ig)
        tau, over = sim._check_torques(v_new, ih == 0.0 or last, sim._watch)
        if over is not None:
            sim._sat, sim._any_sat = over, True
    sim._finish_substep(v_new, q_new, tau, last)


def finish_substep(
    sim: ContactSimulator, v_new: np.ndarray, q_new: np.ndarray, tau: np.ndarray | None, last: bool
) -> None:
    """The saturated solve if some joint is saturated; the reported torques; commit."""
    if sim._any_sat and not sim.servo.ideal:
        v_new, q_new, momentum, sat, any_sat, tau = sim._saturated_solve(sim._sat, v_new)
        sim._kST[_k.S_MOMNEW : _k.S_MOMNEW + 6] = momentum
        sim._sat, sim._any_sat = sat, any_sat
    if last:
        sim._tau = sim._joint_torques(v_new) if tau is None else tau
    kin = sim.kin
    _k.commit(*kin.arrays, sim._mats, sim._kST, sim._kPI, sim._f, sim._impulse, q_new, v_new)
    sim._q, sim._v = q_new, v_new


def compiled_substeps(sim: ContactSimulator, i: int, refresh: bool) -> int:
    """Substeps ``i ..`` in one kernel call, up to the period's end or a saturated one.

    Returns the next substep to run (a saturated one has been finished here).
    """
    servo = sim.servo
    q_new, v_new = sim._trial
    flags = (
        refresh, servo.ideal, servo.limit_position and servo.check_position,
        servo.limit_torque, sim._watch, sim._impact_force,
    )  # fmt: skip
    stop, sim._watch = _k.period(
        *sim._pargs, sim._q, sim._v, q_new, v_new, i, sim._n_sub, flags
    )  # fmt: skip
    if stop == sim._n_sub:
        sim._tau = sim._TQ[_k.T_TAU].copy()
        return stop
    tau = sim._TQ[_k.T_TRIAL].copy()
    sim._tau_sign = np.where(tau > 0.0, 1.0, -1.0)
    sim._sat, sim._any_sat = np.abs(tau) > servo.tau_max, True
    sim._finish_substep(v_new.copy(), q_new.copy(), tau, stop == sim._n_sub - 1)
    return stop + 1


def end_period(sim: ContactSimulator) -> None:
    """The torque watch of the next period; divergence checks."""
    finite, speed, over = _k.end_period(sim._q, sim._v, sim._tau, sim._tau_watch)
    if sim.servo.limit_torque:
        sim._watch = bool(sim._any_sat or over)
        if not sim._watch:
            sim._sat = np.zeros(sim.nj, dtype=bool)
            sim._any_sat = False
    if not finite:
        raise SimulationError(f"simulation diverged (non-finite state) at t={sim.t:.4f} s")
    if speed > sim.config.max_speed:
        raise SimulationError(
            f"simulation diverged at t={sim.t:.4f} s: base speed {speed:.1f} m/s "
            f"> max_speed {sim.config.max_speed:g}"
        )


def check_torques(
    sim: ContactSimulator, v_new: np.ndarray, check: bool, watch: bool
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """Joint torques of the substep to ``v_new`` when checked, and the joints over limit.

    Torques are checked while the period is watched and at the first and the last
    substep of every period (``check``): the servo's demand can jump at a period
    boundary (a new command line) without any contact impact, so an unwatched period
    whose first-substep torques are above ``TORQUE_WATCH`` of a limit is watched from
    this substep on, and a demand beyond the actuators is saturated; the last
    substep's torques are the logged ones (computed anyway), so they are never above
    the limits either.

    Returns:
        ``(tau, over)``: ``tau`` (n_joints,) [N·m] or ``None`` (not checked); ``over``
        the joints above their limit (their sign in ``_tau_sign``), or ``None``.
    """
    servo = sim.servo
    tau = None
    if check and not watch and servo.limit_torque:
        tau = sim._joint_torques(v_new)
        watch = sim._watch = bool((np.abs(tau) > sim._tau_watch).any())
    if not watch:
        return tau, None
    if tau is None:
        tau = sim._joint_torques(v_new)
    over = np.abs(tau) > servo.tau_max
    if not over.any():
        return tau, None
    sim._tau_sign = np.where(tau > 0.0, 1.0, -1.0)
    return tau, over


def joint_torques(
    sim: ContactSimulator, v_new: np.ndarray, momentum_base: bool = True
) -> np.ndarray:
    """Joint torques [N·m] of the substep from ``sim._v`` to ``v_new``: inverse dynamics.

    With ``momentum_base`` (the unsaturated substep), the base velocity of ``v_new``
    is the one the momentum gives at ``q``: ``A_G(q) (v_new − v) = h (Σ W_ext + m g)``,
    the base rows of ``M v̇ + g = Sᵀτ + Jᵀf`` *without* the velocity-product terms
    ``c_b = (n(q, v) − g(q))_b`` (the centroidal ``Ȧ_G v``). Those come back through
    ``A_G`` at the next configuration, where the base velocity is solved again: the
    base accelerates as the full equations of motion say, by ``M_bb⁻¹ c_b`` less
    than the base rows at ``q``. The joint torques of that motion are the joint rows
    at the full base acceleration: the rows of ``rnea`` at ``v̇ = (v_new − v) / h``
    minus the coupling ``M_jb M_bb⁻¹ c_b``, where ``c_b`` is the base-row residual of
    that same ``rnea`` call (``base_coupling`` in :mod:`wbcomp.sim._kernels`). Without
    it the torques are off by up to half an actuator limit in walk_uneven and a third
    in fall_forward.
    ``momentum_base=False``: ``v_new`` already satisfies the full base rows (the
    saturated solve).
    """
    out = np.empty(sim.nj)
    _k.substep_torques(
        sim._kP, sim._g3, sim._kPI, sim._kST, sim._mats, sim._body_force,
        sim._body_moment, sim._wrenches, sim._gen_force, sim._mask, sim.kin.arrays,
        sim._v, v_new, momentum_base, out,
    )  # fmt: skip
    return out


def aggregate(sim: ContactSimulator, generalized: bool) -> None:
    """Per-body wrenches of the point forces; generalized forces J^T w if asked."""
    _k.aggregate(
        sim._f, sim._g3, sim._kPI, sim._kST, sim._mats, sim._body_force,
        sim._body_moment, sim._wrenches, sim.kin.jac, sim._mask, sim._gen_force,
        generalized,
    )  # fmt: skip


def actions_wrench(
    sim: ContactSimulator, t: float, twists: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Force [N] and moment about the CoM [N·m] of the actions; their columns in _wrenches."""
    force = np.zeros(3)
    moment = np.zeros(3)
    c = sim._com
    w = sim._wrenches
    for a, action in enumerate(sim.actions):
        col = sim._n_b + a
        if not action.active(t):
            sim._action_force[action.name] = np.zeros(3)
            w[:, col] = 0.0
            sim._action_wrench_com[:, a] = 0.0
            continue
        rot, pos = sim._frame_pose(sim._action_fids[a])
        p = pos + rot @ action.offset
        omega = twists[3:, col]
        vp = twists[:3, col] + _cross3(omega, p - c)  # twists are at the CoM
        fa, ta = action.wrench(t, p, rot, vp, omega)
        fa = np.asarray(fa, dtype=float)
        moment_com = ta + _cross3(p - c, fa)
        force += fa
        moment += moment_com
        w[:3, col] = fa
        w[3:, col] = ta + _cross3(p, fa)  # about the origin
        sim._action_wrench_com[:3, a] = fa
        sim._action_wrench_com[3:, a] = moment_com
        sim._action_force[action.name] = fa.copy()
    return force, moment
