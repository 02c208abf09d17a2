"""Every shipped task runs on Talos (``--set robot=talos``), shortened to 1 s."""

from __future__ import annotations

import numpy as np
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
    """The protective motion plays on Talos: knees, then hands, then the chest, at rest.

    The torso pitches head-down for a moment after the chest lands (up to 122° on the
    built-in plant) and rests face down (94°); turning over its head would take it past
    ~150°.
    """
    result = run_task("fall_forward", overrides=["robot=talos"])
    m = result.metrics
    assert m["detection_time_s"] is not None and m["max_arm_offset_rad"] > 0.0
    assert m["knee_contact_time_s"] < m["hand_contact_time_s"] <= m["chest_contact_time_s"]
    assert m["max_torso_tilt_deg"] < 135.0 and m["came_to_rest"]
    final_tilt = np.degrees(np.arccos(np.clip(result.log["gt/torso_orientation"][-1, 2, 2], -1, 1)))
    assert final_tilt < 100.0
