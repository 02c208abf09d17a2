"""The compiled laws of the compliance core compute what their plain-Python code does."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbcomp.control import _kernels as k

needs_numba = pytest.mark.skipif(
    k.compliance_step is k.compliance_reference, reason="numba not installed"
)


def _samples(rng: np.random.Generator, n: int) -> np.ndarray:
    x = rng.normal(0.0, 100.0, n)
    x[rng.random(n) < 0.1] = math.nan
    x[rng.random(n) < 0.05] = math.inf
    return x


@needs_numba
def test_compiled_forward_difference_matches_the_reference() -> None:
    rng = np.random.default_rng(1)
    n = 12
    params = np.array([np.full(n, 300.0), np.full(n, 2.0), np.full(n, 0.4), np.full(n, 1e3)])
    states = [np.zeros((3, n)), np.zeros((3, n))]
    oks = [np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)]
    for _ in range(300):
        x = _samples(rng, n)
        for fn, state, ok in zip(
            (k.forward_difference_step, k.forward_difference_reference), states, oks, strict=True
        ):
            fn(x, state, params, 0.004, ok)
        np.testing.assert_allclose(states[0], states[1], rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(oks[0], oks[1])


@needs_numba
def test_compiled_compliance_step_matches_the_reference() -> None:
    rng = np.random.default_rng(2)
    n = 6
    kappa = np.tile([-2.0e-1, -1.0e-3, 1.2e3, 70.0], (n, 1))
    params = np.vstack((kappa.T, np.full(n, 0.2), np.full(n, -0.02), np.full(n, 0.02)))
    states = [np.zeros((3, n)), np.zeros((3, n))]
    helds = [np.full((4, n), math.nan), np.full((4, n), math.nan)]
    bads = [np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)]
    for _ in range(300):
        sample = rng.normal(0.0, 100.0, (4, n))
        sample[rng.random((4, n)) < 0.05] = math.nan
        sample[0, rng.random(n) < 0.02] = 1e308
        fns = (k.compliance_step, k.compliance_reference)
        for fn, held, state, bad in zip(fns, helds, states, bads, strict=True):
            fn(sample, held, state, params, 0.004, bad)
        np.testing.assert_allclose(states[0], states[1], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(helds[0], helds[1], rtol=0.0, atol=0.0)
        np.testing.assert_array_equal(bads[0], bads[1])
    assert np.all(np.abs(states[0][0]) <= 0.02)
