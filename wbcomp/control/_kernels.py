"""Compiled (numba) fast paths of the per-tick control arithmetic, bit-identical to numpy.

On the 2- to 12-element arrays of a control tick a numpy call costs its dispatch
(0.4-1 µs), not its arithmetic; a tick made of a hundred of them costs a hundred
dispatches. The kernels here do the same IEEE operations, in the same order, on scalars
in one compiled call each:

* no fast-math: no reassociation and no contraction of ``a * b + c`` into a fused
  multiply-add (LLVM contracts only with the ``contract`` flag, which numba sets only
  with ``fastmath``), so every product and sum rounds as numpy's does;
* ``error_model="numpy"``: a division by zero gives ``inf``/``NaN`` as in numpy instead of
  raising;
* :func:`fmax` / :func:`fmin` are numpy's ``maximum`` / ``minimum`` (and the halves of
  ``clip``) for float64, NaN and signed zeros included: the first operand if it is NaN
  or strictly greater (smaller), else the second;
* :func:`fma` is the hardware fused multiply-add (LLVM's ``llvm.fma``), for code that
  must reproduce a BLAS kernel's rounding (OpenBLAS's 3x3 ``gemv`` on this machine).

Every kernel is optional: without numba (``NUMBA`` is False) the callers keep their
numpy paths, which compute the same bits. Compiled code is cached on disk
(``cache=True``), so only the first run on a machine pays the compilation.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

try:
    import numba
    from llvmlite import ir
    from numba.core import types
    from numba.extending import intrinsic
except ImportError:  # pragma: no cover - numba is optional
    numba = None  # type: ignore[assignment]

__all__ = ["NUMBA", "compliance_step", "fma", "fmax", "fmin", "forward_difference", "njit"]

#: Whether the compiled kernels are available.
NUMBA = numba is not None


def njit(fn: Callable[..., Any]) -> Any:
    """``numba.njit`` with the settings of this module (``None`` without numba)."""
    if numba is None:  # pragma: no cover - numba is optional
        return None
    return numba.njit(cache=True, error_model="numpy", nogil=True)(fn)


def _inline(fn: Callable[..., Any]) -> Any:
    if numba is None:  # pragma: no cover - numba is optional
        return fn
    return numba.njit(inline="always", error_model="numpy")(fn)


@_inline
def fmax(a: float, b: float) -> float:
    """``np.maximum(a, b)`` on float64 scalars (NaN in ``a`` or ``b`` propagates)."""
    return a if (a > b or a != a) else b


@_inline
def fmin(a: float, b: float) -> float:
    """``np.minimum(a, b)`` on float64 scalars (NaN in ``a`` or ``b`` propagates)."""
    return a if (a < b or a != a) else b


if numba is not None:

    @intrinsic
    def fma(typingctx: Any, a: Any, b: Any, c: Any) -> Any:
        """``a * b + c`` with one rounding (hardware fused multiply-add)."""
        sig = types.float64(types.float64, types.float64, types.float64)

        def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
            d = ir.DoubleType()
            fn = builder.module.declare_intrinsic("llvm.fma", [d], ir.FunctionType(d, [d, d, d]))
            return builder.call(fn, args)

        return sig, codegen

else:  # pragma: no cover - numba is optional
    fma = None


def _forward_difference(
    raw: Any,
    ok: Any,
    x_prev: Any,
    y: Any,
    amp_low: Any,
    amp_high: Any,
    max_step: Any,
    dt: float,
    alpha: Any,
    y_low: Any,
    y_high: Any,
) -> bool:
    """The fast path of ``ForwardDifference._update`` (every axis initialised).

    ``raw`` holds the sample. Returns False, changing nothing, if an entry is not finite
    (the caller then takes the masked numpy path).
    """
    n = raw.shape[0]
    for i in range(n):
        if not math.isfinite(raw[i]):
            return False
    for i in range(n):
        ok[i] = True
        r = fmin(fmax(raw[i], amp_low[i]), amp_high[i])
        xp = x_prev[i]
        r = fmin(fmax(r, xp - max_step[i]), xp + max_step[i])
        step = r - xp
        raw[i] = r
        x_prev[i] = r
        tmp = step / dt
        tmp = tmp - y[i]
        tmp = tmp * alpha[i]
        y[i] = fmin(fmax(y[i] + tmp, y_low[i]), y_high[i])
    return True


def _compliance_step(
    f: Any,
    f_des: Any,
    f_dot: Any,
    f_dot_des: Any,
    held: Any,
    ops: Any,
    gains: Any,
    acc: Any,
    dt: float,
    dp_dot_low: Any,
    dp_dot_high: Any,
    lower: Any,
    upper: Any,
    bad: Any,
    fault_count: Any,
) -> int:
    """The fast path of ``ComplianceController.step`` with all four inputs given.

    Eq. (17) summed in the numpy path's order, Eq. (16) with the velocity clamp, the
    position bounds with anti-windup. Returns -1, changing nothing, if an input is not
    finite; else 1 if a non-finite Δp̈ was zeroed (a fault, counted), 0 otherwise.
    """
    n = f.shape[0]
    for i in range(n):
        if not (
            math.isfinite(f[i])
            and math.isfinite(f_des[i])
            and math.isfinite(f_dot[i])
            and math.isfinite(f_dot_des[i])
        ):
            return -1
    faults = 0
    for i in range(n):
        held[0, i] = f[i]
        held[1, i] = f_des[i]
        held[2, i] = f_dot[i]
        held[3, i] = f_dot_des[i]
        e1 = f[i] - f_des[i]
        e2 = f_dot[i] - f_dot_des[i]
        ops[0, i] = e1
        ops[1, i] = e2
        dp = ops[2, i]
        dp_dot = ops[3, i]
        a = gains[0, i] * e1 + gains[1, i] * e2
        a = a + gains[2, i] * dp
        a = -(a + gains[3, i] * dp_dot)
        if not math.isfinite(a):
            a = 0.0
            bad[i] = True
            fault_count[i] += 1
            faults = 1
        acc[i] = a
        dp_dot = fmin(fmax(dp_dot + a * dt, dp_dot_low[i]), dp_dot_high[i])
        dp = dp + dp_dot * dt
        if dp >= upper[i]:
            dp = upper[i]
            dp_dot = fmin(dp_dot, 0.0)
        if dp <= lower[i]:
            dp = lower[i]
            dp_dot = fmax(dp_dot, 0.0)
        ops[2, i] = dp
        ops[3, i] = dp_dot
    return faults


#: Compiled kernels (``None`` without numba).
forward_difference = njit(_forward_difference)
compliance_step = njit(_compliance_step)
