"""The compiled walking laws compute what their plain-Python code does."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbcomp.walking import _kernels as k

needs_numba = pytest.mark.skipif(
    k.stabilizer_step is k.stabilizer_step_reference, reason="numba not installed"
)


@needs_numba
def test_compiled_stabilizer_step_matches_the_reference() -> None:
    rng = np.random.default_rng(4)
    M = np.eye(3) + 0.004 * rng.normal(size=(3, 3))
    N = rng.normal(size=(3, 2))
    lim = np.array([0.05, 0.5, 5.0])
    runs = [(np.zeros((2, 2)), np.zeros((3, 2)), np.zeros(2, dtype=np.int64)) for _ in range(2)]
    fns = (k.stabilizer_step, k.stabilizer_step_reference)
    for _ in range(300):
        e = rng.normal(0.0, 0.05, (2, 2))
        e[rng.random((2, 2)) < 0.05] = math.nan
        codes = []
        for fn, (last, x, faults) in zip(fns, runs, strict=True):
            new = np.empty_like(x)
            codes.append(fn(e, last, M, N, x, lim, new, faults))
            x[:] = new
        assert codes[0] == codes[1]
        np.testing.assert_allclose(runs[0][1], runs[1][1], rtol=1e-12, atol=1e-15)
        np.testing.assert_array_equal(runs[0][2], runs[1][2])
    assert np.all(np.abs(runs[0][1][0]) <= lim[0])


@needs_numba
def test_compiled_foot_damping_matches_the_reference() -> None:
    rng = np.random.default_rng(5)
    lim = np.radians([5.0, 5.0])
    runs = [(np.zeros((2, 3)), np.zeros((2, 2))) for _ in range(2)]
    fns = (k.foot_damping_step, k._foot_damping_step)
    for _ in range(300):
        tau, tau_des = rng.normal(0.0, 20.0, (2, 2)), rng.normal(0.0, 20.0, (2, 2))
        loaded = rng.random(2) < 0.7
        eq18 = rng.normal(0.0, 0.03, (2, 3))
        for fn, (dp, damp) in zip(fns, runs, strict=True):
            dp[:] = eq18
            fn(tau, tau_des, loaded, dp, damp, lim, 0.004 / 400.0, math.exp(-0.004))
        np.testing.assert_allclose(runs[0][0], runs[1][0], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(runs[0][1], runs[1][1], rtol=1e-12, atol=1e-15)
    assert np.all(np.abs(runs[0][0][:, 1:]) <= lim)
