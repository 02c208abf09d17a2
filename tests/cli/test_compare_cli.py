from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from wbcomp.cli import cli

pytest.importorskip("mujoco")


def test_compare_prints_both_plants_and_writes_json(tmp_path):
    out = tmp_path / "compare.json"
    args = ["compare", "stand_flat", "--set", "duration=0.4", "--set", "sim.backend=mujoco"]
    result = CliRunner().invoke(cli, [*args, "--json", str(out)])
    assert result.exit_code == 0, result.output
    assert "builtin" in result.output and "mujoco" in result.output
    assert "max torso tilt" in result.output and "holds" in result.output
    (data,) = json.loads(out.read_text())
    assert data["task"] == "stand_flat"
    assert data["overrides"] == ["duration=0.4"]  # the plant is each column's own
    assert set(data["plants"]) == {"builtin", "mujoco"}
    for plant in data["plants"].values():
        assert plant["fallen"] is False
        assert plant["peak_l_sole_N"] > 100.0 and plant["peak_chest_N"] == 0.0
        assert len(plant["final_base_position_m"]) == 3
        assert plant["max_dcm_error_m"] is None  # the hold controller has no DCM


def test_run_backend_option_selects_the_plant(tmp_path):
    out = tmp_path / "run"
    args = ["run", "stand_flat", "--set", "duration=0.2", "--backend", "mujoco", "-q"]
    result = CliRunner().invoke(cli, [*args, "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert "backend: mujoco" in (out / "task.yaml").read_text()


def test_compare_reports_a_task_that_cannot_run_and_goes_on(tmp_path):
    out = tmp_path / "c.json"
    args = ["compare", "no_such_task", "stand_flat", "--set", "duration=0.1", "--json", str(out)]
    result = CliRunner().invoke(cli, args)
    assert result.exit_code != 0
    assert "no_such_task: error" in result.output and "stand_flat" in result.output
    bad, good = json.loads(out.read_text())
    assert "error" in bad and set(good["plants"]) == {"builtin", "mujoco"}


def test_compare_markdown_has_a_row_per_task_and_plant():
    args = ["compare", "stand_flat", "no_such_task", "--set", "duration=0.2", "--markdown"]
    result = CliRunner().invoke(cli, args)
    assert result.exit_code != 0  # the unknown task is reported
    lines = [line for line in result.output.splitlines() if line.startswith("| `")]
    assert len(lines) == 3
    assert lines[0].startswith("| `stand_flat` | builtin | holds |")
    assert lines[1].startswith("| `stand_flat` | mujoco | holds |")
    assert lines[2].startswith("| `no_such_task` | both | cannot run:")
    assert all(line.count("|") == 11 for line in lines)
