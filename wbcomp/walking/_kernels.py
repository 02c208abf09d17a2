"""Compiled (numba) periods of the foot damping, the sole conformation and the swing leveling.

Each function here is the reference: plain Python on scalars, run as it is when numba is
missing (or ``NUMBA_DISABLE_JIT`` is set) and compiled with ``numba.njit`` otherwise (no
fast-math, numpy's error model). The two kernels inline no helper from another file, so
numba's on-disk cache, keyed on this file, cannot go stale.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

try:
    import numba
except ImportError:  # pragma: no cover - numba is optional
    numba = None  # type: ignore[assignment]

__all__ = [
    "stabilizer_step",
    "conformation_step",
    "foot_damping_step",
    "conformation_step_reference",
    "level_positions_step",
    "level_positions_step_reference",
]


def _compile(fn: Callable[..., Any]) -> Any:
    """``fn`` compiled by numba (cached on disk), or ``None`` without numba."""
    if numba is None or getattr(numba.config, "DISABLE_JIT", False):
        return None
    return numba.njit(cache=True, error_model="numpy", nogil=True)(fn)


def _stabilizer_step(
    e: Any, last: Any, M: Any, N: Any, x: Any, lim: Any, new: Any, faults: Any
) -> int:
    """One period of the CoM stabilizer, Eq. (27) as ``X+ = M X + N E`` (per axis).

    The finite entries of the errors replace the held ones (a rejected entry counts a
    fault of its axis); the new state is clamped to ``±lim`` per row and, with the offset
    on its limit, rate and acceleration pushing further out are zeroed (anti-windup).

    Args:
        e: Errors ``[γ - γ^d; ξ - ξ^d]`` (2, n) [m].
        last: Held errors (2, n) [m], updated.
        M: (3, 3) state matrix of the closed loop [-].
        N: (3, 2) error matrix [-].
        x: State ``[Δx_c; Δẋ_c; Δẍ_c]`` (3, n) [m, m/s, m/s²] (read).
        lim: Limits of the three rows (3,) [m, m/s, m/s²].
        new: (3, n) receives the new state.
        faults: (n,) int fault counters, updated.

    Returns:
        Bit 0: a limit was hit (saturated); bit 1: an error entry was rejected.
    """
    n = x.shape[1]
    code = 0
    for j in range(n):
        bad = False
        for r in range(2):
            if math.isfinite(e[r, j]):
                last[r, j] = e[r, j]
            else:
                bad = True
        if bad:
            faults[j] += 1
            code |= 2
    saturated = False
    for i in range(3):
        for j in range(n):
            v = M[i, 0] * x[0, j] + M[i, 1] * x[1, j] + M[i, 2] * x[2, j]
            v += N[i, 0] * last[0, j] + N[i, 1] * last[1, j]
            new[i, j] = v
            saturated = saturated or abs(v) > lim[i]
    if saturated:
        for j in range(n):
            for i in range(3):
                new[i, j] = min(max(new[i, j], -lim[i]), lim[i])
            p = new[0, j]
            if abs(p) >= lim[0]:
                for i in (1, 2):
                    if new[i, j] * p > 0.0:
                        new[i, j] = 0.0
        code |= 1
    return code


def _foot_damping_step(
    tau: Any, tau_des: Any, loaded: Any, dp: Any, damp: Any, lim: Any, gain: float, leak: float
) -> None:
    """Foot damping control on roll/pitch (the paper's ref. [4]), one period (in place).

    Per foot ``i`` and axis ``j`` (roll, pitch): the damping state leaks by ``leak`` and,
    on a loaded foot, grows by ``gain (τ - τ^d)`` (``gain = T / D``) unless the output
    already sits on its limit in that direction (anti-windup); the state and the output
    ``Δθ_Eq.(18) + Δθ_damping`` are clamped to ``±lim[j]``.

    Args:
        tau: Measured ``[τ_r, τ_p]`` per foot (2, 2) [N·m].
        tau_des: Desired ``[τ_r, τ_p]`` per foot (2, 2) [N·m].
        loaded: (2,) bool, feet loaded with a finite sample this period.
        dp: ``[Δp_z, Δθ_r, Δθ_p]`` per foot (2, 3) [m, rad, rad]: the Eq. (18) offsets in,
            the sums out (roll/pitch columns).
        damp: Damping rotations (2, 2) [rad], updated.
        lim: Roll/pitch limits (2,) [rad].
        gain: ``T / D`` [rad/(N·m)].
        leak: Per-period leak factor ``e^(-T/τ_leak)`` [-].
    """
    for i in range(2):
        for j in range(2):
            hi = lim[j]
            d = damp[i, j] * leak
            s = (tau[i, j] - tau_des[i, j]) * gain
            if not loaded[i] or not math.isfinite(s):
                s = 0.0
            p = dp[i, j + 1]
            t = p + d
            if (t >= hi and s > 0.0) or (t <= -hi and s < 0.0):
                s = 0.0
            d = min(max(d + s, -hi), hi)
            damp[i, j] = d
            dp[i, j + 1] = min(max(p + d, -hi), hi)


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

    Run as plain Python or compiled (scalar operations only). ``R_wb`` the base
    orientation, ``R_bl``/``R_br`` the soles'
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
    """One period of :meth:`wbcomp.walking.leveling.SoleLeveler.level_positions` (in place).

    Run as plain Python or compiled (scalar operations only). ``R_plan`` (2, >=3, >=3)
    the planned sole orientations,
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
foot_damping_step = _compile(_foot_damping_step) or _foot_damping_step
stabilizer_step = _compile(_stabilizer_step) or _stabilizer_step
#: The plain-Python reference of :data:`stabilizer_step` (always available).
stabilizer_step_reference = _stabilizer_step
conformation_step = _compile(_conformation_step)
level_positions_step = _compile(_level_positions_step)
#: The plain-Python reference of :data:`conformation_step` (always available).
conformation_step_reference = _conformation_step
#: The plain-Python reference of :data:`level_positions_step` (always available).
level_positions_step_reference = _level_positions_step
