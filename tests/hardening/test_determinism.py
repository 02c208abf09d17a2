"""Same task and seed -> bit-identical log.npz (with every sensor fault on, and walking).

That ``run_task(out_dir=...)`` writes exactly ``save_npz(result.log)`` is checked in
tests/runner/test_run.py (file written twice, bytes compared).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from wbcomp.runner import run_task, save_npz
from wbcomp.runner.faults import run_fault_campaign

NOISY = [
    "sensors.l_ft.force.noise_std=10.0",
    "sensors.r_ft.torque.noise_std=1.0",
    "sensors.l_ft.force.spike_magnitude=1000.0",
    "sensors.l_ft.force.spike_rate=5.0",
    "sensors.r_ft.force.bias=20.0",
    "sensors.imu.orientation.noise_std=0.01",
    "sensors.imu.angular_velocity.noise_std=0.05",
    "sensors.imu.linear_acceleration.bias=0.1",
    "sensors.encoders.position.noise_std=0.0005",
    "sensors.encoders.velocity.noise_std=0.01",
    "sensors.imu.dropout=[{start: 0.2, duration: 0.05, mode: stale}]",
    "sensors.r_ft.dropout=[{start: 0.3, duration: 0.05, mode: nan}]",
    "sim.command_delay=1",
]


def _logs(tmp_path, task, overrides, seeds, bhr6p):
    """log.npz bytes (as run_task's output folder would hold them) and metrics per seed."""
    out = []
    for i, seed in enumerate(seeds):
        result = run_task(task, overrides=overrides, seed=seed, robot=bhr6p)
        path = tmp_path / f"{task}{i}.npz"
        save_npz(path, result.log)
        out.append((path.read_bytes(), json.loads(json.dumps(result.metrics))))
    return out


def _same_metrics(a, b):
    keep = {k: v for k, v in a.items() if k not in ("wall_time_s", "realtime_factor")}
    assert keep == {k: v for k, v in b.items() if k not in ("wall_time_s", "realtime_factor")}


def test_noisy_stand_is_bit_identical(tmp_path, bhr6p):
    (a, ma), (b, mb), (c, _) = _logs(
        tmp_path, "stand_flat", [*NOISY, "duration=0.5"], (3, 3, 4), bhr6p
    )
    assert a == b and a != c
    _same_metrics(ma, mb)


@pytest.mark.slow
def test_noisy_walk_is_bit_identical(tmp_path, bhr6p):
    (a, ma), (b, mb), (c, _) = _logs(
        tmp_path, "walk_flat", [*NOISY, "duration=1.2"], (5, 5, 6), bhr6p
    )
    assert a == b and a != c
    _same_metrics(ma, mb)
    with np.load(tmp_path / "walk_flat0.npz") as log:
        assert np.isnan(log["obs/ft/r_ft/force"]).any()  # the faults were really on
        assert np.isfinite(log["cmd/q"]).all()


@pytest.mark.slow
def test_fault_campaign_is_reproducible(tmp_path, bhr6p):
    runs = []
    for i in range(2):
        run_fault_campaign(
            "drop", tmp_path / f"c{i}", quick=True, only=["ft_spikes", "imu_noise"], robot=bhr6p
        )
        data = json.loads((tmp_path / f"c{i}" / "faults.json").read_text())
        for row in data["results"]:
            for key in ("wall_time_s", "realtime_factor"):
                row["metrics"].pop(key)
        runs.append(data)
    assert runs[0] == runs[1]
