"""Every shipped task runs on Talos (``--set robot=talos``), shortened to 1 s."""

from __future__ import annotations

import pytest

from wbcomp.runner import run_task
from wbcomp.runner.task import available_tasks


@pytest.mark.slow
@pytest.mark.parametrize("task", available_tasks())
def test_shipped_task_runs_on_talos(task):
    result = run_task(task, overrides=["robot=talos", "duration=1"])
    assert result.task.robot == "talos"
    assert str(result.log["meta/joint_names"][0]) == "leg_left_1_joint"
    assert result.log["cmd/q"].shape == (250, 32)
    clamped = result.metrics["safety"]["clamped_joints"]
    assert not [j for j in clamped if "gripper" in j], clamped  # q_stand off the limits
