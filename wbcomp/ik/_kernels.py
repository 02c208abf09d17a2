"""Compiled (numba) fast path of :func:`wbcomp.ik.targets.offset_sole_poses`.

The same IEEE operations as the numpy code (see :mod:`wbcomp.control._kernels`): the
offset rotation from ``math.cos``/``math.sin`` (the same libm), the product with the
planned rotation as numpy's BLAS ``dgemm`` rounds it. ``None`` without numba.
"""

from __future__ import annotations

import math
from typing import Any

from ..control._kernels import clear_stale_caches, fma, njit

clear_stale_caches(__file__)  # they inline helpers of wbcomp.control._kernels

__all__ = ["offset_sole_poses"]


def _offset_sole_poses(T_in: Any, offsets: Any, T: Any) -> None:
    """``T[s] = T_in[s]`` with the rotation times ``R_x(roll) R_y(pitch)``, z + Δz."""
    for s in range(T_in.shape[0]):
        roll, pitch = offsets[s, 1], offsets[s, 2]
        cr, sr = math.cos(roll), math.sin(roll)
        cp, sp = math.cos(pitch), math.sin(pitch)
        # R_x(roll) @ R_y(pitch), written out as in the numpy code
        o00, o01, o02 = cp, 0.0, sp
        o10, o11, o12 = sr * sp, cr, -sr * cp
        o20, o21, o22 = -cr * sp, sr, cr * cp
        for i in range(4):
            for j in range(4):
                T[s, i, j] = T_in[s, i, j]
        for i in range(3):
            a0, a1, a2 = T_in[s, i, 0], T_in[s, i, 1], T_in[s, i, 2]
            T[s, i, 0] = fma(a2, o20, fma(a1, o10, a0 * o00))
            T[s, i, 1] = fma(a2, o21, fma(a1, o11, a0 * o01))
            T[s, i, 2] = fma(a2, o22, fma(a1, o12, a0 * o02))
        T[s, 2, 3] = T[s, 2, 3] + offsets[s, 0]


#: Compiled kernel (``None`` without numba).
offset_sole_poses = njit(_offset_sole_poses)
