"""Compiled (numba) fast paths of the walking tick's small-array arithmetic.

The same IEEE operations as the numpy code they replace, in the same order (see
:mod:`wbcomp.control._kernels` for the rules: no fast-math, numpy's NaN and signed-zero
semantics of ``maximum``/``minimum``/``clip``). ``None`` without numba: the callers then
keep their numpy paths.
"""

from __future__ import annotations

import math
from typing import Any

from ..control._kernels import fmax, fmin, njit

__all__ = ["ankle_damping", "rate_error"]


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


#: Compiled kernels (``None`` without numba).
rate_error = njit(_rate_error)
ankle_damping = njit(_ankle_damping)
