"""Ground-truth falling metrics: the windowed peak force."""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.falling.metrics import FallingMetricsConfig, windowed_peak


def brute_force(force: np.ndarray, n: int) -> float:
    f = force.reshape(len(force), -1)
    return max(f[i : i + n, j].mean() for i in range(len(f) - n + 1) for j in range(f.shape[1]))


@pytest.mark.parametrize("n", [1, 2, 5])
def test_windowed_peak_is_the_largest_moving_mean(n):
    rng = np.random.default_rng(0)
    force = rng.uniform(0.0, 1000.0, size=(40, 2))
    assert windowed_peak(force, n) == pytest.approx(brute_force(force, n))
    assert windowed_peak(force[:, 0], n) == pytest.approx(brute_force(force[:, 0], n))


def test_a_one_sample_spike_is_averaged_out():
    force = np.zeros(50)
    force[10:30] = 300.0  # 80 ms of load
    force[20] = 3000.0  # one-sample spike
    assert windowed_peak(force, 1) == 3000.0
    assert windowed_peak(force, 5) == pytest.approx((4 * 300.0 + 3000.0) / 5)


def test_bad_window_is_rejected():
    with pytest.raises(ParameterError):
        windowed_peak(np.ones(5), 0)
    with pytest.raises(ParameterError):
        FallingMetricsConfig(force_window=0.0)
