"""Compiled (numba) fast path of the safety layer's per-tick limits.

The same IEEE operations as :meth:`wbcomp.runner.safety.SafetyLayer._limit` (see
:mod:`wbcomp.control._kernels` for the rules). ``None`` without numba.
"""

from __future__ import annotations

import math
from typing import Any

from ..control._kernels import clear_stale_caches, fmax, fmin, njit

clear_stale_caches(__file__)  # they inline helpers of wbcomp.control._kernels

__all__ = ["limit_command"]


def _limit_command(
    q: Any,
    q_low: Any,
    q_high: Any,
    prev: Any,
    step_max: Any,
    enabled: bool,
    out: Any,
    pos_mask: Any,
    vel_mask: Any,
) -> int:
    """Finiteness test, position then velocity limits of a joint command.

    Returns -1, changing nothing, if an entry of ``q`` is not finite; else bit 0 = a
    position limit was hit (``pos_mask``), bit 1 = a velocity limit (``vel_mask``).
    ``out`` receives the command to send (``q`` itself when not ``enabled``).
    """
    n = q.shape[0]
    for i in range(n):
        if not math.isfinite(q[i]):
            return -1
    pos = False
    for i in range(n):
        o = fmin(fmax(q[i], q_low[i]), q_high[i])
        hit = o != q[i]
        pos_mask[i] = hit
        pos = pos or hit
        out[i] = o if enabled else q[i]
    vel = False
    for i in range(n):
        hit = abs(out[i] - prev[i]) > step_max[i]
        vel_mask[i] = hit
        vel = vel or hit
    if vel and enabled:  # every joint moved as prev + clip(delta), as the numpy path does
        for i in range(n):
            hi = step_max[i]
            out[i] = prev[i] + fmin(fmax(out[i] - prev[i], -hi), hi)
    return (1 if pos else 0) + (2 if vel else 0)


#: Compiled kernel (``None`` without numba).
limit_command = njit(_limit_command)
