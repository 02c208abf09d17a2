"""The ablation of experiments/falling_ablation.py: its rows compose the shipped settings."""

from __future__ import annotations

import pytest

from experiments.falling_ablation import (
    ADDITIONS,
    ARM_KEY,
    HOLD_KEY,
    TASK_ADDITIONS,
    _overrides,
)
from wbcomp.falling.arm_compliance import ARM_COMPLIANCE_PRESETS, ArmComplianceConfig
from wbcomp.runner import load_task


def test_every_addition_on_the_printed_laws_gives_the_paper_preset():
    """The cumulative arm_lowering row with every addition is the preset the task runs."""
    section = _overrides("arm_lowering", list(ADDITIONS), "printed")[ARM_KEY]
    assert ArmComplianceConfig.from_dict(section) == ARM_COMPLIANCE_PRESETS["paper"]
    assert ArmComplianceConfig.from_dict({"preset": "printed"}) != ARM_COMPLIANCE_PRESETS["paper"]


def test_every_fall_forward_addition_gives_the_task_as_written():
    names = [*ADDITIONS, *TASK_ADDITIONS["fall_forward"]]
    overrides = _overrides("fall_forward", names, "printed")
    assert HOLD_KEY not in overrides  # the task's own arm_hold section
    written = load_task("fall_forward").config.controller.config["arm_compliance"]
    assert ArmComplianceConfig.from_dict(overrides[ARM_KEY]) == ArmComplianceConfig.from_dict(
        written
    )


@pytest.mark.parametrize("name", list(ADDITIONS))
def test_each_addition_changes_the_printed_preset(name):
    section = _overrides("arm_lowering", [name], "printed")[ARM_KEY]
    assert ArmComplianceConfig.from_dict(section) != ARM_COMPLIANCE_PRESETS["printed"]
    # without arm_hold the fall_forward rows switch the stage off
    assert _overrides("fall_forward", [name], "printed")[HOLD_KEY] is False
