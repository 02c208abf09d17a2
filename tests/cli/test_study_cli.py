"""``wbcomp study --set``: a task override in every cell; ``--tasks``: the cells as task files."""

from __future__ import annotations

import yaml
from click.testing import CliRunner

from wbcomp.cli import cli
from wbcomp.cli.study import _with_overrides
from wbcomp.exceptions import ConfigError
from wbcomp.runner.task import load_task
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


def test_tasks_writes_each_selected_cell_as_a_task_file_that_loads_to_its_task(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(STUDY))
    out = tmp_path / "tasks"
    args = ["study", str(path), "--where", "sim.servo.bandwidth=30.0", "--tasks", str(out)]
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 0, result.output
    files = sorted(out.glob("cell-*.yaml"))
    assert [f.name for f in files] == ["cell-0001.yaml"]
    assert "sim.servo.bandwidth=30.0" in files[0].read_text().splitlines()[0]
    plan = plan_study(load_study(path), ResultCache(tmp_path / "cache"))
    assert load_task(files[0]).config == plan.tasks[1]
    assert not (out / "cache").exists() and not (tmp_path / "runs").exists()
