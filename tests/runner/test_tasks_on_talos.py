"""Every shipped task runs on Talos (``--set robot=talos``), shortened to 1 s."""

from __future__ import annotations

import pytest

from wbcomp.exceptions import RobotDescriptionError
from wbcomp.runner import run_task
from wbcomp.runner.task import available_tasks

# The protective motion of fall_protection models each arm by a shoulder pitch joint;
# Talos' first arm joint turns about the vertical axis (it has no shoulder pitch joint).
NEEDS_SHOULDER_PITCH = pytest.mark.xfail(
    raises=RobotDescriptionError, strict=True, reason="Talos has no shoulder pitch joint"
)


@pytest.mark.slow
@pytest.mark.parametrize(
    "task",
    [
        pytest.param(t, marks=NEEDS_SHOULDER_PITCH) if t == "fall_forward" else t
        for t in available_tasks()
    ],
)
def test_shipped_task_runs_on_talos(task):
    result = run_task(task, overrides=["robot=talos", "duration=1"])
    assert result.task.robot == "talos"
    assert str(result.log["meta/joint_names"][0]) == "leg_left_1_joint"
    assert result.log["cmd/q"].shape == (250, 32)
    clamped = result.metrics["safety"]["clamped_joints"]
    assert not [j for j in clamped if "gripper" in j], clamped  # q_stand off the limits
