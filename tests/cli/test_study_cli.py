"""``wbcomp study --set``: a task override in every cell of a study."""

from __future__ import annotations

import yaml
from click.testing import CliRunner

from wbcomp.cli import cli
from wbcomp.cli.study import _with_overrides
from wbcomp.exceptions import ConfigError
from wbcomp.study import load_study
from wbcomp.study.cache import ResultCache
from wbcomp.study.plan import plan_study

STUDY = {
    "description": "override check",
    "tasks": ["walk_flat"],
    "overrides": {"duration": 0.5},
    "grid": {"sim.servo.bandwidth": [20.0, 30.0]},
}


def test_set_adds_to_the_overrides_of_every_cell(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(STUDY))
    loaded = load_study(path)
    sets = ("controller.config.step_adjustment.enabled=true",)
    changed = _with_overrides(loaded, sets)
    assert changed.config.overrides == {
        "duration": 0.5,
        "controller.config.step_adjustment.enabled": True,
    }
    assert _with_overrides(loaded, ()) is loaded
    cache = ResultCache(tmp_path / "cache")
    plain, moved = plan_study(loaded, cache), plan_study(changed, cache)
    assert len(moved.cells) == len(plain.cells) == 2
    assert set(moved.keys).isdisjoint(plain.keys)  # new tasks, new cache keys
    config = moved.tasks[0].controller.config
    assert config["step_adjustment"]["enabled"] is True


def test_a_bad_set_key_names_the_field(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(STUDY))
    args = ["study", str(path), "-o", str(tmp_path / "out"), "--dry-run"]
    result = CliRunner().invoke(cli, [*args, "--set", "sim.servo.bandwith=30"])
    assert isinstance(result.exception, ConfigError)
    assert "sim.servo.bandwith" in str(result.exception)
