"""Compiled (numba) fast paths of the walking tick's small-array arithmetic.

The same IEEE operations as the numpy code they replace, in the same order (see
:mod:`wbcomp.control._kernels` for the rules: no fast-math, numpy's NaN and signed-zero
semantics of ``maximum``/``minimum``/``clip``). ``None`` without numba: the callers then
keep their numpy paths.
"""

from __future__ import annotations

import math
from typing import Any

from ..control._kernels import (
    clear_stale_caches,
    fma,
    fmax,
    fmin,
    gemm,
    gemv_c,
    gemv_f,
    inline,
    njit,
)

clear_stale_caches(__file__)  # they inline helpers of wbcomp.control._kernels

__all__ = [
    "ankle_damping",
    "conformation_step",
    "conformation_step_reference",
    "estimate",
    "level_positions_step",
    "level_positions_step_reference",
    "rate_error",
    "stabilizer_step",
    "walking_metrics",
]


def _rate_error(rates: Any, deadband: Any, limit: Any, err: Any, a: Any, f_dot: Any) -> None:
    """Force-rate error ḟ - ḟ^d with deadband and clamp, and the ḟ fed to Eq. (18).

    ``rates`` holds the measured rates (first half) then the desired ones (second half).
    """
    n = err.shape[0]
    for i in range(n):
        d = rates[n + i]
        e = rates[i] - d
        v = fmin(fmax(abs(e) - deadband[i], 0.0), limit[i])
        a[i] = v
        e = math.copysign(v, e)
        err[i] = e
        f_dot[i] = d + e


def _ankle_damping(
    m: Any,
    filt: Any,
    des: Any,
    min_force: float,
    frozen: Any,
    damp: Any,
    step: Any,
    tot: Any,
    dp: Any,
    lim: Any,
    leak: float,
    gain: float,
) -> None:
    """``AnkleCompliance._damping`` on the (2, 3) wrenches: foot damping on roll/pitch.

    ``dp`` is the (2, 3) offset buffer; its roll/pitch columns are updated in place.
    """
    for i in range(2):
        ok = math.isfinite(m[i, 0]) and math.isfinite(m[i, 1]) and math.isfinite(m[i, 2])
        fr = not ok or not (filt[i, 0] > min_force)
        for j in range(2):
            frozen[i, j] = fr
            hi = lim[j]
            lo = -hi
            dm = damp[i, j] * leak
            s = (filt[i, j + 1] - des[i, j + 1]) * gain
            if fr or not math.isfinite(s):
                s = 0.0
            p = dp[i, j + 1]
            t = p + dm
            if (t >= hi and s > 0.0) or (t <= lo and s < 0.0):
                s = 0.0
            step[i, j] = s
            dm = fmin(fmax(dm + s, lo), hi)
            damp[i, j] = dm
            t = p + dm
            tot[i, j] = t
            dp[i, j + 1] = fmin(fmax(t, lo), hi)


@inline
def _gemv(a: Any, x0: float, x1: float, x2: float, i: int) -> float:
    """Row ``i`` of numpy's ``A @ x`` for a C- or F-contiguous (3, 3) ``A``."""
    if a.strides[1] == 8:
        return gemv_c(a, x0, x1, x2, i)
    return gemv_f(a, x0, x1, x2, i)


@inline
def _gemm_t(a: Any, bt: Any, i: int, j: int) -> float:
    """Entry ``(i, j)`` of numpy's ``A @ Bt.T`` for (3, 3) operands (``dgemm``)."""
    return fma(a[i, 2], bt[j, 2], fma(a[i, 1], bt[j, 1], a[i, 0] * bt[j, 0]))


@inline
def _blas_layout(a: Any) -> bool:
    """Whether numpy hands the (3, 3) ``a`` to BLAS as it is (C- or F-contiguous)."""
    return a.strides[1] == 8 or a.strides[0] == 8


@inline
def _cop(
    f: Any, tau: Any, d: float, R_sole: Any, p_ft: Any, R: Any, b0: float, b1: float, b2: float
) -> tuple[float, float, float]:
    """CoP of one foot on its sole plane, in the world (``StateEstimator.update``)."""
    inv = 1.0 / f[2]
    l0 = (-tau[1] - d * f[0]) * inv
    l1 = (tau[0] - d * f[1]) * inv
    l2 = -d
    g0 = p_ft[0] + _gemv(R_sole, l0, l1, l2, 0)
    g1 = p_ft[1] + _gemv(R_sole, l0, l1, l2, 1)
    g2 = p_ft[2] + _gemv(R_sole, l0, l1, l2, 2)
    return (
        b0 + gemv_c(R, g0, g1, g2, 0),
        b1 + gemv_c(R, g0, g1, g2, 1),
        b2 + gemv_c(R, g0, g1, g2, 2),
    )


def _estimate(
    R_world_imu: Any,
    gyro: Any,
    R_b_imu: Any,
    R_b_torso: Any,
    R_l: Any,
    t_l: Any,
    R_r: Any,
    t_r: Any,
    ft_l: Any,
    ft_r: Any,
    c_b: Any,
    vc_b: Any,
    vel_l: Any,
    vel_r: Any,
    w_imu: Any,
    fa: Any,
    fb: Any,
    ta: Any,
    tb: Any,
    lever: Any,
    foot_position: Any,
    planned_contact: Any,
    height: Any,
    params: Any,
    R: Any,
    wrench: Any,
    loaded: Any,
    weights: Any,
    base: Any,
    sole_position: Any,
    sole_yaw: Any,
    com: Any,
    vel: Any,
    dcm: Any,
    cop: Any,
    zmp: Any,
    vrp: Any,
    tilt: Any,
    tilt_rate: Any,
) -> tuple[int, float]:
    """``StateEstimator.update`` after its Pinocchio calls (F/T frames = sole frames).

    The same operations as the numpy code, in its order; the ``R @ x`` products as
    numpy's BLAS computes them. ``params`` = [contact_force, support_force, alpha, b,
    com_height, shift_torque, started]. Returns ``(code, total vertical force)``; code -1,
    changing nothing, if a 3x3 operand is neither C- nor F-contiguous, else bit 0 =
    supported, bit 1 = velocity filter started.
    """
    if not (
        _blas_layout(R_world_imu)
        and _blas_layout(R_b_imu)
        and _blas_layout(R_b_torso)
        and _blas_layout(R_l)
        and _blas_layout(R_r)
    ):
        return -1, 0.0
    contact_force, support_force, alpha, b, com_height = (
        params[0],
        params[1],
        params[2],
        params[3],
        params[4],
    )
    shift_torque, started = params[5] != 0.0, params[6] != 0.0
    for i in range(3):
        for j in range(3):
            R[i, j] = _gemm_t(R_world_imu, R_b_imu, i, j)
    # foot wrenches [f_z, τ_x, τ_y]
    if shift_torque:
        ra, rb = lever[0], lever[1]
        wrench[0, 0] = fa[2]
        wrench[0, 1] = ta[0] + (ra[1] * fa[2] - ra[2] * fa[1])
        wrench[0, 2] = ta[1] + (ra[2] * fa[0] - ra[0] * fa[2])
        wrench[1, 0] = fb[2]
        wrench[1, 1] = tb[0] + (rb[1] * fb[2] - rb[2] * fb[1])
        wrench[1, 2] = tb[1] + (rb[2] * fb[0] - rb[0] * fb[2])
    else:
        wrench[0, 0], wrench[0, 1], wrench[0, 2] = fa[2], ta[0], ta[1]
        wrench[1, 0], wrench[1, 1], wrench[1, 2] = fb[2], tb[0], tb[1]
    f0, f1 = fa[2], fb[2]
    loaded[0] = f0 > contact_force
    loaded[1] = f1 > contact_force
    total = f0 + f1
    supported = total >= support_force
    w0 = f0 if f0 > 0.0 else 0.0
    w1 = f1 if f1 > 0.0 else 0.0
    wsum = w0 + w1
    if wsum >= contact_force:
        w0, w1 = w0 / wsum, w1 / wsum
    else:
        c0 = 1.0 if planned_contact[0] else 0.0
        c1 = 1.0 if planned_contact[1] else 0.0
        n = int(c0) + int(c1)
        if n == 0:
            w0, w1 = 0.5, 0.5
        else:
            w0, w1 = c0 / n, c1 / n
    weights[0] = w0
    weights[1] = w1
    # base position, sole positions and headings, CoM
    pb0 = w0 * t_l[0] + w1 * t_r[0]
    pb1 = w0 * t_l[1] + w1 * t_r[1]
    pb2 = w0 * t_l[2] + w1 * t_r[2]
    fp = foot_position
    plan0 = w0 * fp[0, 0] + w1 * fp[1, 0]
    plan1 = w0 * fp[0, 1] + w1 * fp[1, 1]
    plan2 = w0 * fp[0, 2] + w1 * fp[1, 2]
    base0 = plan0 - gemv_c(R, pb0, pb1, pb2, 0)
    base1 = plan1 - gemv_c(R, pb0, pb1, pb2, 1)
    base2 = plan2 - gemv_c(R, pb0, pb1, pb2, 2)
    base[0], base[1], base[2] = base0, base1, base2
    for i in range(3):
        bi = base[i]
        sole_position[0, i] = gemv_c(R, t_l[0], t_l[1], t_l[2], i) + bi
        sole_position[1, i] = gemv_c(R, t_r[0], t_r[1], t_r[2], i) + bi
    xl0 = gemv_c(R, R_l[0, 0], R_l[1, 0], R_l[2, 0], 0)
    xl1 = gemv_c(R, R_l[0, 0], R_l[1, 0], R_l[2, 0], 1)
    xr0 = gemv_c(R, R_r[0, 0], R_r[1, 0], R_r[2, 0], 0)
    xr1 = gemv_c(R, R_r[0, 0], R_r[1, 0], R_r[2, 0], 1)
    sole_yaw[0] = math.atan2(xl1, xl0)
    sole_yaw[1] = math.atan2(xr1, xr0)
    d0, d1, d2 = c_b[0] - pb0, c_b[1] - pb1, c_b[2] - pb2
    r0 = gemv_c(R, d0, d1, d2, 0)
    r1 = gemv_c(R, d0, d1, d2, 1)
    r2 = gemv_c(R, d0, d1, d2, 2)
    c0, c1, c2 = plan0 + r0, plan1 + r1, plan2 + r2
    com[0], com[1], com[2] = c0, c1, c2
    # CoM velocity
    wx = _gemv(R_world_imu, gyro[0], gyro[1], gyro[2], 0)
    wy = _gemv(R_world_imu, gyro[0], gyro[1], gyro[2], 1)
    wz = _gemv(R_world_imu, gyro[0], gyro[1], gyro[2], 2)
    i0 = gemv_c(R, w_imu[0], w_imu[1], w_imu[2], 0)
    i1 = gemv_c(R, w_imu[0], w_imu[1], w_imu[2], 1)
    i2 = gemv_c(R, w_imu[0], w_imu[1], w_imu[2], 2)
    e0 = (vc_b[0] - w0 * vel_l[0]) - w1 * vel_r[0]
    e1 = (vc_b[1] - w0 * vel_l[1]) - w1 * vel_r[1]
    e2 = (vc_b[2] - w0 * vel_l[2]) - w1 * vel_r[2]
    u0 = gemv_c(R, e0, e1, e2, 0)
    u1 = gemv_c(R, e0, e1, e2, 1)
    u2 = gemv_c(R, e0, e1, e2, 2)
    o0, o1, o2 = wx - i0, wy - i1, wz - i2
    vx = o1 * r2 - o2 * r1 + u0
    vy = o2 * r0 - o0 * r2 + u1
    vz = o0 * r1 - o1 * r0 + u2
    if not started or alpha >= 1.0:
        started = True
    else:
        p0, p1, p2 = vel[0], vel[1], vel[2]
        vx = p0 + alpha * (vx - p0)
        vy = p1 + alpha * (vy - p1)
        vz = p2 + alpha * (vz - p2)
    vel[0], vel[1], vel[2] = vx, vy, vz
    dcm[0], dcm[1], dcm[2] = c0 + b * vx, c1 + b * vy, c2 + b * vz
    # per-foot CoP and the ZMP
    zsum = zx = zy = zz = 0.0
    for i in range(2):
        if loaded[i]:
            f_i, t_i, R_i, ft_i = (fa, ta, R_l, ft_l) if i == 0 else (fb, tb, R_r, ft_r)
            p0, p1, p2 = _cop(f_i, t_i, height[i], R_i, ft_i, R, base0, base1, base2)
            cop[i, 0], cop[i, 1], cop[i, 2] = p0, p1, p2
            fzi = f_i[2]
            zsum += fzi
            zx += fzi * p0
            zy += fzi * p1
            zz += fzi * p2
    if zsum > 0.0:
        inv = 1.0 / zsum
        zmp[0], zmp[1], zmp[2] = zx * inv, zy * inv, zz * inv
    vrp[0], vrp[1], vrp[2] = zmp[0], zmp[1], zmp[2] + com_height
    # torso tilt in the heading frame
    r00 = gemm(R, R_b_torso, 0, 0)
    r10 = gemm(R, R_b_torso, 1, 0)
    r20 = gemm(R, R_b_torso, 2, 0)
    r21 = gemm(R, R_b_torso, 2, 1)
    r22 = gemm(R, R_b_torso, 2, 2)
    yaw = math.atan2(r10, r00)
    cy, sy = math.cos(yaw), math.sin(yaw)
    tilt[0] = math.atan2(r21, r22)
    tilt[1] = math.atan2(-r20, math.sqrt(r21 * r21 + r22 * r22))
    tilt_rate[0] = cy * wx + sy * wy
    tilt_rate[1] = -sy * wx + cy * wy
    return (1 if supported else 0) + (2 if started else 0), total


def _stabilizer_step(
    vrp_error: Any,
    dcm_error: Any,
    last: Any,
    M: Any,
    N: Any,
    x: Any,
    lim: Any,
    dt: float,
    new: Any,
    jerk: Any,
) -> int:
    """``CoMStabilizer.update`` (Eq. (27)) on finite inputs: ``new = M x + N e``, clamps.

    The products as numpy's BLAS ``dgemm`` rounds them. Returns -1, changing nothing, if
    an input is not finite; else 1 if a limit was hit (saturated), 0 otherwise.
    """
    n = x.shape[1]
    for j in range(n):
        if not (math.isfinite(vrp_error[j]) and math.isfinite(dcm_error[j])):
            return -1
    for j in range(n):
        last[0, j] = vrp_error[j]
        last[1, j] = dcm_error[j]
    saturated = False
    for i in range(3):
        for j in range(n):
            a = fma(M[i, 2], x[2, j], fma(M[i, 1], x[1, j], M[i, 0] * x[0, j]))
            b = fma(N[i, 1], last[1, j], N[i, 0] * last[0, j])
            v = a + b
            new[i, j] = v
            if abs(v) > lim[i, 0]:
                saturated = True
    if saturated:
        for i in range(3):
            hi = lim[i, 0]
            for j in range(n):
                new[i, j] = fmin(fmax(new[i, j], -hi), hi)
        for j in range(n):
            if abs(new[0, j]) >= lim[0, 0]:
                p = new[0, j]
                if new[1, j] * p > 0.0:
                    new[1, j] = 0.0
                if new[2, j] * p > 0.0:
                    new[2, j] = 0.0
    for j in range(n):
        jerk[j] = (new[2, j] - x[2, j]) / dt
    for i in range(3):
        for j in range(n):
            x[i, j] = new[i, j]
    return 1 if saturated else 0


def _walking_metrics(
    t: float,
    k: int,
    dcm_des: Any,
    com: Any,
    dcm: Any,
    tilt_rp: Any,
    fz: Any,
    offset: Any,
    zmp: Any,
    loaded: Any,
    total_force: float,
    supported: bool,
    ik_ok: bool,
    max_dcm: float,
    max_tilt: float,
    peak_fz: Any,
    max_offset: Any,
    history: Any,
    n: int,
) -> tuple[float, float]:
    """``WalkingMetrics.update`` but the IK failure count and the history's growth.

    Python's ``min``/``max`` semantics kept (NaN handling included). Returns the new
    ``(max_dcm, max_tilt)``.
    """
    if supported:
        dx = dcm[0] - dcm_des[0]
        dy = dcm[1] - dcm_des[1]
        d = math.sqrt(dx * dx + dy * dy)
        if d > max_dcm:
            max_dcm = d
    x = math.cos(tilt_rp[0]) * math.cos(tilt_rp[1])
    x = x if x < 1.0 else 1.0  # min(1.0, x)
    x = x if x > -1.0 else -1.0  # max(-1.0, x)
    tilt = math.acos(x)
    if tilt > max_tilt:
        max_tilt = tilt
    if fz[0] > peak_fz[0]:
        peak_fz[0] = fz[0]
    if fz[1] > peak_fz[1]:
        peak_fz[1] = fz[1]
    z = 0.0
    for j in range(3):
        a0, a1 = abs(offset[0, j]), abs(offset[1, j])
        a = a1 if a1 > a0 else a0  # max(a0, a1)
        if a > max_offset[j]:
            max_offset[j] = a
        if j == 0:
            z = a
    row = history[n]
    row[0] = t
    row[1] = total_force
    row[2] = z
    row[3] = zmp[0]
    row[4] = zmp[1]
    row[5] = 1.0 if loaded[0] else 0.0
    row[6] = 1.0 if loaded[1] else 0.0
    row[7] = k
    row[8] = 1.0 if supported else 0.0
    row[9] = 1.0 if ik_ok else 0.0
    row[10] = tilt
    row[11] = com[0]
    row[12] = com[1]
    return max_dcm, max_tilt


def _conformation_step(
    R_wb: Any,
    R_bl: Any,
    R_br: Any,
    push: Any,
    offset: Any,
    clamp: Any,
    fz: Any,
    contact: Any,
    touched: Any,
    corr: Any,
    tilt: Any,
    activation: float,
    step: float,
    limit: float,
    min_force: float,
) -> None:
    """One period of :class:`wbcomp.walking.conformation.SoleConformation` (in place).

    Run as plain Python (the reference) or compiled: scalar operations only, so both run
    the same IEEE operations. ``R_wb`` the base orientation, ``R_bl``/``R_br`` the soles'
    in the base frame; ``push`` (2, 3) the compliance's ``[Δp_z, Δθ_r, Δθ_p]`` per sole (the
    activation and direction rule), ``offset`` (2, 3) the IK's (the compliance's plus the
    swing leveling, clamped); a foot stands if ``contact`` or ``touched``. Writes the real
    sole tilts to ``tilt``, updates ``corr`` and adds it to the roll/pitch columns of
    ``offset``.
    """
    for i in range(2):
        R_bs = R_bl if i == 0 else R_br
        # the sole's y axis and normal in the world: R_wb (R_bs e_y), R_wb (R_bs e_z)
        b0, b1, b2 = R_bs[0, 1], R_bs[1, 1], R_bs[2, 1]
        y0 = R_wb[0, 0] * b0 + R_wb[0, 1] * b1 + R_wb[0, 2] * b2
        y1 = R_wb[1, 0] * b0 + R_wb[1, 1] * b1 + R_wb[1, 2] * b2
        b0, b1, b2 = R_bs[0, 2], R_bs[1, 2], R_bs[2, 2]
        w0 = R_wb[0, 0] * b0 + R_wb[0, 1] * b1 + R_wb[0, 2] * b2
        w1 = R_wb[1, 0] * b0 + R_wb[1, 1] * b1 + R_wb[1, 2] * b2
        w2 = R_wb[2, 0] * b0 + R_wb[2, 1] * b1 + R_wb[2, 2] * b2
        # ... the normal in the sole's own heading frame (heading of its y axis, exact
        # for R_z(ψ) R_x(θ_r) R_y(θ_p))
        h = math.sqrt(y0 * y0 + y1 * y1)
        cy, sy = (y1 / h, -y0 / h) if h > 0.0 else (1.0, 0.0)
        n0 = cy * w0 + sy * w1
        n1 = cy * w1 - sy * w0
        tilt[i, 0] = math.atan2(-n1, w2)
        tilt[i, 1] = math.atan2(n0, math.sqrt(n1 * n1 + w2 * w2))
        f = fz[i]
        hold = not f == f  # NaN: hold
        loaded = (contact[i] or touched[i]) and f >= min_force
        for a in range(2):
            c = corr[i, a]
            o = offset[i, 1 + a]
            move = not hold
            t = 0.0  # not loaded: back to zero at the rate
            if move and loaded:
                al = tilt[i, a]
                u = push[i, 1 + a]
                t = al - o
                t = t if t > -limit else -limit
                t = t if t < limit else limit
                # only where the compliance pushes, beyond its activation
                move = abs(u) >= activation * clamp[a] and al == al and (t - c) * u > 0.0
            if move:
                lo, hi = c - step, c + step
                t = t if t > lo else lo
                c = t if t < hi else hi
                corr[i, a] = c
            offset[i, 1 + a] = o + c


def _level_positions_step(
    R_plan: Any,
    T: Any,
    offset: Any,
    shift: Any,
    standing: Any,
    gain: float,
    decay: float,
) -> None:
    """One period of :meth:`wbcomp.walking.swing.SoleLeveler.level_positions` (in place).

    Run as plain Python (the reference) or compiled: scalar operations only, so both run
    the same IEEE operations. ``R_plan`` (2, >=3, >=3) the planned sole orientations,
    ``T`` (2, 4, 4) the sole targets (positions moved), ``offset`` (2, 2) the leveling's
    ``[Δθ_r, Δθ_p]`` per sole [rad], ``shift`` (2, 3) the displacement per sole [m]
    (updated), ``standing`` (2,) bool, ``gain`` the ``position_gain`` [-], ``decay`` the
    per-period decay factor ``e^(-dt/position_decay_time)`` [-].
    """
    q00, q01, q02 = T[0, 0, 3], T[0, 1, 3], T[0, 2, 3]
    q10, q11, q12 = T[1, 0, 3], T[1, 1, 3], T[1, 2, 3]
    for i in range(2):
        if standing[i]:  # held, decaying
            shift[i, 0] *= decay
            shift[i, 1] *= decay
            shift[i, 2] *= decay
        elif standing[1 - i]:  # swinging: turned about the stance sole
            if i == 0:
                p0, p1, p2, c0, c1, c2 = q00, q01, q02, q10, q11, q12
            else:
                p0, p1, p2, c0, c1, c2 = q10, q11, q12, q00, q01, q02
            R = R_plan[i]
            v0, v1, v2 = p0 - c0, p1 - c1, p2 - c2
            # w = R^T v
            w0 = R[0, 0] * v0 + R[1, 0] * v1 + R[2, 0] * v2
            w1 = R[0, 1] * v0 + R[1, 1] * v1 + R[2, 1] * v2
            w2 = R[0, 2] * v0 + R[1, 2] * v1 + R[2, 2] * v2
            # u = R_x(roll) R_y(pitch) w (the rotation of the sole offsets, Eq. (21))
            roll, pitch = gain * offset[i, 0], gain * offset[i, 1]
            cr, sr = math.cos(roll), math.sin(roll)
            cp, sp = math.cos(pitch), math.sin(pitch)
            u0 = cp * w0 + sp * w2
            u1 = sr * sp * w0 + cr * w1 - sr * cp * w2
            u2 = -cr * sp * w0 + sr * w1 + cr * cp * w2
            # the new position c + R u, as a displacement
            shift[i, 0] = c0 + (R[0, 0] * u0 + R[0, 1] * u1 + R[0, 2] * u2) - p0
            shift[i, 1] = c1 + (R[1, 0] * u0 + R[1, 1] * u1 + R[1, 2] * u2) - p1
            shift[i, 2] = c2 + (R[2, 0] * u0 + R[2, 1] * u1 + R[2, 2] * u2) - p2
    for i in range(2):
        T[i, 0, 3] += shift[i, 0]
        T[i, 1, 3] += shift[i, 1]
        T[i, 2, 3] += shift[i, 2]


#: Compiled kernels (``None`` without numba).
rate_error = njit(_rate_error)
ankle_damping = njit(_ankle_damping)
estimate = njit(_estimate)
stabilizer_step = njit(_stabilizer_step)
walking_metrics = njit(_walking_metrics)
conformation_step = njit(_conformation_step)
level_positions_step = njit(_level_positions_step)
#: The plain-Python reference of :data:`conformation_step` (always available).
conformation_step_reference = _conformation_step
#: The plain-Python reference of :data:`level_positions_step` (always available).
level_positions_step_reference = _level_positions_step
