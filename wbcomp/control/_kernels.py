"""The per-axis laws of the compliance core, written once as loops over the axes.

A control tick runs these laws on 2 to 12 axes, where a numpy call costs its dispatch
(~1 µs), not its arithmetic. Each function here is the one implementation: plain Python
over the axes, compiled by numba when it is installed (``numba.njit``: no fast-math,
numpy's error model, cached on disk) and run as it is otherwise (or under
``NUMBA_DISABLE_JIT``). The functions call no helper of another file, so numba's cache,
keyed on this file, cannot go stale.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

try:
    import numba
except ImportError:  # pragma: no cover - numba is optional
    numba = None  # type: ignore[assignment]

__all__ = ["compile_kernel", "compliance_step", "forward_difference_step"]


def compile_kernel(fn: Callable[..., Any]) -> Any:
    """``fn`` compiled by numba (cached on disk), or ``fn`` itself without numba."""
    if numba is None or getattr(numba.config, "DISABLE_JIT", False):
        return fn
    return numba.njit(cache=True, error_model="numpy", nogil=True)(fn)


def _forward_difference_step(x: Any, state: Any, params: Any, dt: float, ok: Any) -> None:
    """One sample of the forward difference with limiting filters (paper Sec. III-A).

    Per axis ``i``: reject a non-finite sample (``ok[i] = False``, state held), clamp it
    to ``±amplitude_limit``, start an axis at its first sample (derivative 0), rate-limit
    it to ``x_{k-1} ± max_step``, difference it, low-pass the difference with ``α`` and
    clamp the derivative to ``±derivative_limit``.

    Args:
        x: Samples (n,) [signal units].
        state: (3, n) rows ``x_{k-1}``, derivative ``y`` [units/s], started (0 or 1);
            updated in place.
        params: (4, n) rows amplitude limit, ``max_step = rate_limit T``, ``α`` [-],
            derivative limit [units/s].
        dt: Sampling period T [s] (> 0).
        ok: (n,) bool, receives which samples were accepted.
    """
    for i in range(x.shape[0]):
        xi = x[i]
        ok[i] = math.isfinite(xi)
        if not ok[i]:
            continue
        amp = params[0, i]
        raw = min(max(xi, -amp), amp)
        if state[2, i] == 0.0:
            state[0, i] = raw
            state[2, i] = 1.0
        prev, step_max = state[0, i], params[1, i]
        raw = min(max(raw, prev - step_max), prev + step_max)
        state[0, i] = raw
        y = state[1, i]
        y = y + params[2, i] * ((raw - prev) / dt - y)
        lim = params[3, i]
        state[1, i] = min(max(y, -lim), lim)


def _compliance_step(sample: Any, held: Any, state: Any, params: Any, dt: float, bad: Any) -> None:
    """Eq. (17) integrated by Eq. (16), with the clamps and the anti-windup, per axis.

    The finite entries of ``sample`` replace the held ones; a non-finite entry is
    rejected (the held value is used) and flags its axis in ``bad``. Then
    ``Δp̈ = -κ1 (f - f^d) - κ2 (ḟ - ḟ^d) - κ3 Δp - κ4 Δṗ``; ``Δṗ += T Δp̈`` clamped to
    ``±Δṗ_max``; ``Δp += T Δṗ`` clamped to ``[lower, upper]``, where ``Δṗ`` pointing out
    of a reached bound is zeroed. A NaN held sample (none valid yet) is a zero error; a
    non-finite ``Δp̈`` (overflowing finite inputs) pushes nothing and sets ``bad[i]``.

    Args:
        sample: (4, n) this period's f, f^d, ḟ, ḟ^d [N, N, N/s, N/s] (or torques).
        held: (4, n) the last valid samples, same rows (NaN: none yet), updated.
        state: (3, n) rows Δp, Δṗ, Δp̈ [m, m/s, m/s²] (or angles), updated in place.
        params: (7, n) rows κ1, κ2, κ3, κ4, Δṗ_max, lower, upper.
        dt: Control period T [s].
        bad: (n,) bool, set where a sample was rejected or Δp̈ was not finite.
    """
    for i in range(held.shape[1]):
        bad[i] = False
        for r in range(4):
            x = sample[r, i]
            if math.isfinite(x):
                held[r, i] = x
            else:
                bad[i] = True
        e1 = held[0, i] - held[1, i]
        e2 = held[2, i] - held[3, i]
        e1 = 0.0 if math.isnan(e1) else e1
        e2 = 0.0 if math.isnan(e2) else e2
        dp, dp_dot = state[0, i], state[1, i]
        acc = -(params[0, i] * e1 + params[1, i] * e2 + params[2, i] * dp + params[3, i] * dp_dot)
        if not math.isfinite(acc):
            acc = 0.0
            bad[i] = True
        lim = params[4, i]
        dp_dot = min(max(dp_dot + acc * dt, -lim), lim)
        dp = dp + dp_dot * dt
        lower, upper = params[5, i], params[6, i]
        if dp >= upper:
            dp, dp_dot = upper, min(dp_dot, 0.0)
        if dp <= lower:
            dp, dp_dot = lower, max(dp_dot, 0.0)
        state[0, i], state[1, i], state[2, i] = dp, dp_dot, acc


#: The kernels (compiled with numba when it is installed).
forward_difference_step = compile_kernel(_forward_difference_step)
compliance_step = compile_kernel(_compliance_step)
#: The plain-Python functions (the same code, for tests of the compiled ones).
forward_difference_reference = _forward_difference_step
compliance_reference = _compliance_step
