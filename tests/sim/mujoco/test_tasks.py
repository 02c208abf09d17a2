"""Every shipped task runs on the MuJoCo plant (shortened), and walk_flat in full."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wbcomp.runner import run_task
from wbcomp.runner.task import available_tasks

pytest.importorskip("mujoco")


@pytest.mark.parametrize("task", sorted(available_tasks()))
def test_every_shipped_task_runs_on_mujoco(bhr6p, task):
    result = run_task(task, overrides=["duration=0.5", "sim.backend=mujoco"], robot=bhr6p)
    m = result.metrics
    assert m["duration_s"] == pytest.approx(0.5)
    assert math.isfinite(m["max_torso_tilt_deg"]) and m["max_penetration_m"] < 0.05
    assert result.log["gt/com"].shape == (125, 3)
    assert result.task.sim.backend == "mujoco"


@pytest.mark.slow
def test_walk_flat_does_not_fall_on_mujoco(bhr6p):
    m = run_task("walk_flat", overrides=["sim.backend=mujoco"], robot=bhr6p).metrics
    assert not m["fallen"], m["fall_time_s"]
    assert m["final_base_position_m"][0] > 2.5  # 10 steps of 0.3 m


def test_same_seed_same_log_on_mujoco(bhr6p):
    overrides = [
        "duration=0.3",
        "sim.backend=mujoco",
        "sensors.imu.angular_velocity.noise_std=0.01",
    ]
    a = run_task("drop", overrides=overrides, robot=bhr6p).log
    b = run_task("drop", overrides=overrides, robot=bhr6p).log
    for key in ("gt/q", "obs/imu/angular_velocity", "cmd/q"):
        np.testing.assert_allclose(a[key], b[key], rtol=0, atol=1e-12)
