"""The compiled :func:`wbcomp.ik.targets.offset_sole_poses` gives the numpy path's bits."""

from __future__ import annotations

import numpy as np
import pytest

from tests.utils import random_rotation
from wbcomp.control import _kernels as control_kernels
from wbcomp.ik import targets

pytestmark = pytest.mark.skipif(not control_kernels.NUMBA, reason="numba not installed")


def _poses(compiled: bool, monkeypatch: pytest.MonkeyPatch) -> bytes:
    if not compiled:
        monkeypatch.setattr(targets, "_offset_kernel", None)
    rng = np.random.default_rng(7)
    out = []
    for k in range(500):
        T = np.zeros((2, 4, 4))
        for s in range(2):
            T[s, :3, :3] = random_rotation(rng)
            T[s, :3, 3] = rng.standard_normal(3)
            T[s, 3, 3] = 1.0
        off = rng.standard_normal((2, 3)) * [0.02, 0.1, 0.1]
        off[k % 2, k % 3] = 0.0 if k % 4 else -0.0
        out.append(targets.offset_sole_poses(T, off))
        out.append(targets.offset_sole_poses(T, off, out=np.empty((2, 4, 4))))
    monkeypatch.undo()
    return np.array(out).tobytes()


def test_offset_sole_poses_kernel_is_bit_identical(monkeypatch: pytest.MonkeyPatch) -> None:
    assert _poses(True, monkeypatch) == _poses(False, monkeypatch)
