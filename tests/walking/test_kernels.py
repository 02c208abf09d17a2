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


def test_compiled_state_estimate_matches_the_reference() -> None:
    from wbcomp.walking import _estimation as est

    if est.estimate_state is est.estimate_state_reference:
        pytest.skip("numba not installed")
    rng = np.random.default_rng(6)
    params = np.array([30.0, 150.0, 0.28, 0.78, 0.03, 0.03])
    lever = rng.normal(0.0, 0.02, (2, 3))
    for _ in range(200):
        frames = rng.normal(0.0, 0.3, (21, 3))
        for r in (9, 12, 15, 18):  # rotations: orthonormal blocks
            frames[r : r + 3] = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        sensors = rng.normal(0.0, 1.0, (8, 3))
        sensors[0:3] = np.linalg.qr(rng.normal(size=(3, 3)))[0]
        sensors[4:6, 2] = rng.choice([0.0, 10.0, 300.0], 2)
        feet, planned = rng.normal(0.0, 0.3, (2, 3)), rng.integers(0, 2, 2).astype(float)
        results = []
        for fn in (est.estimate_state, est.estimate_state_reference):
            out, loaded = np.zeros((est.OUT_ROWS, 3)), np.zeros(2, dtype=bool)
            total = fn(frames, sensors, feet, planned, lever, params, out, loaded)
            results.append((total, out, loaded))
        assert results[0][0] == pytest.approx(results[1][0], rel=1e-12)
        np.testing.assert_allclose(results[0][1], results[1][1], rtol=1e-10, atol=1e-12)
        np.testing.assert_array_equal(results[0][2], results[1][2])
