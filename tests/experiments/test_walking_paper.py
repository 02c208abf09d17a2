"""The paper-preset ablation: its overrides reach the configurations they name."""

import pytest

from experiments import walking_paper as ex
from wbcomp.runner.task import load_task
from wbcomp.walking.controller_config import WalkingControllerConfig


def _config(task: str, overrides: dict) -> WalkingControllerConfig:
    return WalkingControllerConfig.from_dict(load_task(task, overrides).config.controller.config)


@pytest.mark.parametrize("task", ["walk_uneven", "stand_on_obstacle"])
def test_table_i_preset_with_every_addition_is_the_default(task):
    full = _config(task, ex.overrides("paper_table_i", list(ex.ADDITIONS)))
    assert full.preset == "paper_table_i"
    assert full.replace(preset="wbcomp") == _config(task, {})


def test_stages_a_task_switches_on_stay_off_unless_added():
    """``walk_uneven`` says ``conformation: on``; the preset's run has it off."""
    bare = _config("walk_uneven", ex.overrides("paper", []))
    assert not bare.conformation.enabled and not bare.landing.enabled
    assert bare.landing.rise_end is None  # the plain swing
    one = _config("walk_uneven", ex.overrides("paper", ["landing adapter"]))
    assert one.landing.enabled and one.landing.rise_end is None
    assert one.ankle_compliance.rate_deadband == (0.0, 0.0, 0.0)
    assert "swing profile" not in ex._additions("stand_on_obstacle")


@pytest.mark.parametrize("preset", ex.PRESET_VARIANTS)
def test_each_preset_variant_is_its_preset_without_additions(preset):
    cfg = _config("walk_uneven", ex.overrides(preset, []))
    assert cfg.preset == preset
    assert not cfg.conformation.enabled and cfg.ankle_compliance.rate_deadband == (0.0, 0.0, 0.0)
