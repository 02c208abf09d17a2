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


@pytest.mark.slow
def test_talos_falls_forward_on_its_knees_and_hands_without_turning_over():
    """The protective motion plays on Talos: knees, then hands, then the chest, at rest."""
    m = run_task("fall_forward", overrides=["robot=talos"]).metrics
    assert m["detection_time_s"] is not None and m["max_arm_offset_rad"] > 0.0
    assert m["knee_contact_time_s"] < m["hand_contact_time_s"] <= m["chest_contact_time_s"]
    assert m["max_torso_tilt_deg"] < 120.0 and m["came_to_rest"]
