"""The torque-saturated substep (numpy): base and saturated joints solved together.

Rare (falls, overloads): a joint whose torque would exceed ``robot.tau_max`` becomes a
torque source at its limit; an active set finds which (see :func:`saturated_solve`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ...exceptions import SimulationError
from .. import _kernels as _k

if TYPE_CHECKING:
    from ..simulator import ContactSimulator


def saturated_setup(
    sim: ContactSimulator,
    f: np.ndarray,
    gain_n: np.ndarray,
    gain_t: np.ndarray,
    normal: np.ndarray | None,
) -> tuple[Any, ...]:
    """What :meth:`_saturated_step` needs that does not depend on the saturated set.

    Computed once per substep (the active-set iterations only change the set): the
    symmetrised mass matrix at ``q`` (with the rotor inertias on the joints' diagonal),
    the contact gains per body and the wrenches of the uncorrected point forces ``f``
    per loaded body.
    """
    data = sim.data
    pin.crba(sim.model, data, sim._q)  # fills the upper triangle
    mass = np.triu(data.M) + np.triu(data.M, 1).T
    g3 = sim._g3
    n_pts = g3.shape[2]
    sel = sim.contact.sum_by_body
    body_force = f @ sel
    body_moment = (g3[3:] * f[None]).sum(axis=1) @ sel
    wn = gain_n - gain_t
    gn = g3[:, 2, :] if normal is None else (g3 * normal[None]).sum(axis=1)
    kpts = np.einsum("rki,ski->rsi", g3 * gain_t, g3) + gn[:, None] * (gn * wn)[None]
    kbody = np.ascontiguousarray((kpts.reshape(36, n_pts) @ sel).T).reshape(-1, 6, 6)
    loaded = np.flatnonzero(body_force.any(axis=0)).tolist()  # NaN counts as loaded
    wrenches = [np.concatenate((body_force[:, b], body_moment[:, b])) for b in loaded]
    return mass, wn, kbody, loaded, wrenches


def saturated_step(
    sim: ContactSimulator,
    sat: np.ndarray,
    v_star: np.ndarray,
    a0: np.ndarray,
    f: np.ndarray,
    gain_t: np.ndarray,
    normal: np.ndarray | None,
    setup: tuple[Any, ...],
) -> tuple[np.ndarray, np.ndarray]:
    """Base and saturated joints solved together, torque-limited, contacts implicit.

    With ``x`` the base and the saturated joints ``S`` (the other joints keep the
    servo's accelerations ``a_U``) and ``K_x = J_xᵀ C J_x`` the contact gains seen by
    ``x``, solves the rows ``x`` of the equations of motion linearised about ``v*``:
    ``(M_xx + h K_x + h D_x) ẍ = [0; τ_S,lim] + J_xᵀ f* + K_x (v*_x − v_x) − D_x v_x
    − (M_xU a_U + n(q, v))_x``. ``M`` includes the joints' rotor inertias (the armature
    on the diagonal, ``pin.crba``), ``D_x`` the saturated joints' viscous friction
    (zero on the base), implicit in their new rates.
    The base rows are those of the equations of motion, with their velocity-product
    terms: the base acceleration of the simulated motion (the base velocity the
    momentum gives at the *next* configuration; see :meth:`_joint_torques`), so the
    joint torques of the solve (inverse dynamics of ``v_new``) are the ones of the
    motion the substep makes. ``v*`` is the linearisation point of the trial forces
    ``f`` (the old base velocity and the servo's joint rates), ``a0`` (nv,) the
    servo's accelerations after its velocity limits and stops (zero on the base).
    A saturated joint is a torque source at its limit: a load that overcomes the limit
    back-drives it, past its velocity limit if need be (the velocity limit bounds what
    the servo demands, not what a load can impose). ``setup`` is
    :meth:`_saturated_setup` of this substep.

    Returns:
        ``(v_new (nv,), corrected point forces (3, n))``.
    """
    mass, wn, kbody, loaded, wrenches = setup
    v, h = sim._v, sim._h
    idx_s = np.flatnonzero(sat)
    x = np.concatenate((np.arange(6), 6 + idx_s))
    a_u = a0.copy()
    a_u[6 + idx_s] = 0.0
    bias = sim.kin.rnea(v, a_u)
    jx = sim._jc[:, x]
    mask_x = sim._mask[x]  # (x, n_frames)
    kx = np.zeros((x.size, x.size))
    rhs = -bias[x]
    rhs[6:] += sim._tau_sign[idx_s] * sim.servo.tau_max[idx_s]
    for b, wrench in zip(loaded, wrenches, strict=True):
        jb = jx * mask_x[:, b]
        kx += jb.T @ kbody[b] @ jb
        rhs += jb.T @ wrench
    for a in range(len(sim.actions)):
        rhs += (jx * mask_x[:, sim._n_b + a]).T @ sim._action_wrench_com[:, a]
    v_x = v[x]
    rhs += kx @ (v_star[x] - v_x)
    mat = mass.take(x, 0).take(x, 1) + h * kx
    damping = sim._joint_damping[idx_s]  # the saturated joints' friction, implicit
    rows = np.arange(6, x.size)
    mat[rows, rows] += h * damping
    rhs[6:] -= damping * v_x[6:]
    xdd = np.linalg.solve(mat, rhs)
    v_new = v_star.copy()
    v_new[x] = v_x + h * xdd
    if sim.servo.limit_position and idx_s.size:
        v_new = sim._stopped(idx_s, x, mat, rhs, v_new)
    dtw = (jx * (v_new[x] - v_star[x])) @ mask_x  # twist change of every frame at the CoM
    dv = (sim._g3 * dtw[:, sim.contact.body_index][:, None, :]).sum(axis=0)
    f = f - gain_t * dv
    if normal is None:
        f[2] -= wn * dv[2]
    else:
        f -= (wn * (dv * normal).sum(axis=0)) * normal
    return v_new, f


def stopped(
    sim: ContactSimulator,
    idx_s: np.ndarray,
    x: np.ndarray,
    mat: np.ndarray,
    rhs: np.ndarray,
    v_new: np.ndarray,
) -> np.ndarray:
    """The saturated joints that the solve drives through a hard stop, stopped on it.

    A mechanical stop takes whatever torque it must: a saturated joint whose new rate
    would carry it past its range within the substep gets the rate that ends the
    substep on the stop, as a row of the solve (``mat``, ``rhs`` of
    :meth:`_saturated_step`), and the base and the other joints are solved again with
    it (joints only added, at most once each), so the contact forces see the stopped
    joint. Returns the new velocity (nv,).
    """
    h, servo = sim._h, sim.servo
    q_s, v_x = sim._q[7 + idx_s], sim._v[x]
    q_min, q_max = servo.q_min[idx_s], servo.q_max[idx_s]
    clamped = np.zeros(idx_s.size, dtype=bool)
    while True:
        v_s = v_new[6 + idx_s]
        q_next = q_s + h * v_s
        hit = ((q_next < q_min) & (v_s < 0.0)) | ((q_next > q_max) & (v_s > 0.0))
        hit &= ~clamped
        if not hit.any():
            return v_new
        clamped |= hit
        rows = 6 + np.flatnonzero(hit)
        target = (np.clip(q_next[hit], q_min[hit], q_max[hit]) - q_s[hit]) / h
        mat[rows] = 0.0
        mat[rows, rows] = 1.0
        rhs[rows] = (target - v_x[rows]) / h
        v_new[x] = v_x + h * np.linalg.solve(mat, rhs)


def saturated_solve(
    sim: ContactSimulator, sat: np.ndarray, v_star: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool, np.ndarray]:
    """The torque-saturated substep (numpy): active set on ``sat``.

    The torque limits are a complementarity problem on the linearised substep
    (:meth:`_saturated_step`): a free joint follows the servo's demand ``a0`` with
    ``|τ| ≤ τ_max``; a saturated one gets ``τ = ±τ_max`` and falls short of its demand
    in the direction of that torque. Its matrix (the joint block of
    ``(M + h JᵀCJ)⁻¹``'s Schur complement) is positive definite, and the torques
    checked (inverse dynamics of the solve) are exactly the solve's, so the active
    set is consistent: every iteration adds the free joints above their limit and
    drops the saturated ones that would overshoot their demand, until neither is
    left. The demand is the servo's acceleration *after* its velocity limits and
    hard stops: a joint that its own actuator would drive past its velocity limit
    falls back to that demand (released), one that a load back-drives stays at its
    torque limit.

    Block pivoting of several joints at once can cycle: after
    ``ACTIVE_SET_ITERATIONS`` iterations the set only grows (joints above their
    limit enter, none leaves), which ends within ``n_joints`` more iterations with
    every torque within its limit; a saturated joint may then overshoot its demand
    for that substep. Such substeps are counted in ``active_set_fallbacks``.

    After the solve the momentum is integrated by Newton–Euler with the corrected
    forces, the hard stops act on the joint rates, and the base velocity follows
    from the momentum (at ``q``: it differs from the solve's by the ``h Ȧ_G v`` that
    the next configuration's ``A_G`` brings back, see :meth:`_joint_torques`). The
    torques returned are the actuators' of the solve (the limit on the saturated
    joints, inverse dynamics on the free ones), never above the limits; the impulse
    of a hard stop is not an actuator torque.

    Sets the corrected forces, ``sim._tau_sign`` and ``sim._saturated``.

    Returns:
        ``(v_new, q_new, momentum, sat, any_sat, tau)``.
    """
    v, h, P = sim._v, sim._h, sim._kP
    f_star, gain_n, gain_t = P[_k.FSTAR : _k.FSTAR + 3], P[_k.GAINS + 2], P[_k.GAINS]
    v_star = v_star.copy()
    v_star[:6] = v[:6]  # the trial forces' linearisation point (not a base re-solve)
    a0 = (v_star - v) / h  # the servo's demand after its velocity limits, stops
    a0[:6] = 0.0
    setup = sim._saturated_setup(f_star, gain_n, gain_t, sim._normal)
    pivots = sim.ACTIVE_SET_ITERATIONS
    for it in range(pivots + sim.nj + 1):
        if it == pivots:
            sim.active_set_fallbacks += 1  # from now on the set only grows
        v_new, f = sim._saturated_step(sat, v_star, a0, f_star, gain_t, sim._normal, setup)
        sim._f[...] = f
        tau = sim._joint_torques(v_new, momentum_base=False)
        over = (np.abs(tau) > sim._tau_limit_tol) & ~sat
        release = np.zeros(sim.nj, dtype=bool)
        if it < pivots:
            a_sat = (v_new[6:] - v[6:]) / h
            release = sat & (sim._tau_sign * (a_sat - a0[6:]) > 0.0)
        if not (over.any() or release.any()):
            break
        sim._tau_sign = np.where(over, np.where(tau > 0.0, 1.0, -1.0), sim._tau_sign)
        sat = (sat | over) & ~release
    else:  # pragma: no cover - the grow-only phase ends by n_joints additions
        raise SimulationError(f"torque-limit active set did not end at t={sim.t:.4f} s")
    tau[sat] = sim._tau_sign[sat] * sim.servo.tau_max[sat]  # (the solve's, exactly)
    sim._saturated |= sat
    q_new, momentum = _after_solve(sim, f_star, v_new)
    return v_new, q_new, momentum, sat, bool(sat.any()), tau


def _after_solve(
    sim: ContactSimulator, f_star: np.ndarray, v_new: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The saturated substep's end: forces that act, momentum, base velocity, positions.

    Pulling points are released (with ``project_cone`` every force goes onto its cone);
    the joint rates keep the solve, the momentum is integrated by Newton–Euler with the
    forces that act (``f_star`` the trial forces of the substep's wrench), the hard stops
    act on the joint rates and the base velocity ``v_new[:6]`` follows from the momentum.

    Returns:
        ``(q_new (nq,), momentum (6,))``.
    """
    q, h, P = sim._q, sim._h, sim._kP
    if _k.project_cone(P, sim._g3, sim._flat, h, np.zeros(6), sim._project_cone):
        sim._aggregate(generalized=False)  # the wrenches of the forces that act
    gf = sim._gf
    wrench = sim._kST[_k.S_WRENCH : _k.S_WRENCH + 6]
    momentum = sim._momentum + h * (wrench - gf @ f_star.ravel() + gf @ sim._f.ravel())
    vj = v_new[6:]
    qj = q[7:] + h * vj
    if sim.servo.limit_position:  # the stops first: the base moves with the final rates
        _k.hard_stops(qj, vj, sim._kJA)
    v_new[:6] = np.linalg.solve(sim._agb, momentum - sim._agj @ vj)
    q_new = np.empty(sim.nq)
    _k.integrate(q, v_new, h, qj, q_new)
    return q_new, momentum
