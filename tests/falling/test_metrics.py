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


def test_sweep_summary_counts_checks_and_takes_medians():
    from experiments.falling import sweep_summary

    def row(hand_c, hand_r, chest_c, ok):
        modes = {
            "compliant": {
                "peak_hand_force_N": hand_c,
                "peak_hand_force_window_N": hand_c / 2,
                "peak_chest_force_N": chest_c,
            },
            "rigid": {"peak_hand_force_N": hand_r, "peak_hand_force_window_N": hand_r / 2},
        }
        return {"modes": modes, "checks": {"hand_cut_40pct": ok}}

    rows = [
        row(1000.0, 4000.0, 0.0, True),
        row(2000.0, 2500.0, 0.0, False),
        row(3000.0, 6000.0, 50.0, True),
    ]
    s = sweep_summary(rows)
    assert s["pushes"] == 3 and s["hand_cut_40pct_count"] == 2 and s["chest_zero_count"] == 2
    assert s["compliant_hand_N"] == 2000.0 and s["rigid_hand_N"] == 4000.0
    assert s["median_hand_cut"] == pytest.approx(0.5)
    assert s["median_hand_window_cut"] == pytest.approx(0.5)
