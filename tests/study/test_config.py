from __future__ import annotations

import math
from pathlib import Path

import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.study.config import load_study

STUDIES = Path(__file__).resolve().parents[2] / "studies"


def _error(data: dict) -> str:
    with pytest.raises(ConfigError) as info:
        load_study(data)
    text = str(info.value)
    assert "\n" not in text
    return text


def test_shorthand_list_axis_and_defaults():
    study = load_study({"tasks": ["walk_flat"], "grid": {"duration": [1.0, 2.0]}})
    axis = study.config.grid["duration"]
    assert axis.kind == "values" and axis.values == (1.0, 2.0) and not axis.random
    assert study.config.draws == 0 and study.name == "study"


def _a(**fields) -> dict:
    return {"tasks": ["a"], **fields}


@pytest.mark.parametrize(
    ("data", "path", "words"),
    [
        ({"tasks": ["walk_flat"], "grids": {}}, "grids", "unknown key"),
        ({"grid": {}}, "tasks", "required field missing"),
        ({"tasks": []}, "tasks", "at least one task"),
        (_a(grid={"x": {"values": [1], "uniform": [0, 1]}}), "grid.x", "exactly one"),
        (_a(grid={"x": {"keys": ["y"]}}), "grid.x", "exactly one"),
        (_a(grid={"x": {"values": []}}), "grid.x.values", "not be empty"),
        (_a(plants={"x": {"uniform": [2, 1]}}, draws=3), "plants.x.uniform", "lo <= hi"),
        (_a(plants={"x": {"log_uniform": [0, 1]}}, draws=3), "log_uniform", "lo > 0"),
        (_a(plants={"x": {"uniform": [0, 1]}}), "draws", "need draws"),
        (_a(plants={"x": [1]}, draws=2), "draws", "without a random axis"),
        (_a(grid={"x": [1]}, plants={"x": [2]}), "plants.x", "also in grid"),
        (_a(grid={"x": {"values": [1], "when": {"z": 1}}}), "grid.x.when.z", "list axis"),
        (_a(grid={"x": [1], "y": {"values": [1], "when": {"x": 3}}}), "when.x", "not one of"),
        (_a(grid={"x": [1]}, split={"tuning": {"z": [1]}}), "split.tuning.z", "unknown axis"),
        (_a(grid={"x": [1]}, heatmaps=[{"x": "x", "y": "q"}]), "heatmaps.0.y", "list axis"),
        (_a(draws=-1), "draws", ">= 0"),
        (_a(plants={"x": {"choice": []}}, draws=1), "plants.x.choice", "not be empty"),
        (_a(grid={"x": {"cases": {"c": {}}, "keys": ["k"]}}), "grid.x.keys", "each case"),
    ],
)
def test_invalid_fields_name_their_path(data, path, words):
    text = _error(data)
    assert path in text and words in text


def test_file_errors_name_the_file(tmp_path: Path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("tasks: [walk_flat\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml.*invalid YAML"):
        load_study(bad)
    with pytest.raises(ConfigError, match="cannot read"):
        load_study(tmp_path / "missing.yaml")
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text("tasks: [walk_flat]\nmetrics: 3\n")
    with pytest.raises(ConfigError, match=r"wrong.yaml: metrics: expected a list"):
        load_study(wrong)


def test_task_files_are_relative_to_the_study(tmp_path: Path):
    (tmp_path / "mine.yaml").write_text("duration: 1.0\n")
    path = tmp_path / "s.yaml"
    path.write_text("tasks: [mine.yaml, walk_flat]\n")
    study = load_study(path)
    assert study.task_ref("mine.yaml") == str(tmp_path / "mine.yaml")
    assert study.task_ref("walk_flat") == "walk_flat"


@pytest.mark.parametrize("name", ["smoke", "faults", "robustness", "falling"])
def test_shipped_studies_validate(name):
    study = load_study(STUDIES / f"{name}.yaml")
    assert study.config.tasks and study.config.description


def test_robustness_study_covers_the_required_ranges():
    cfg = load_study(STUDIES / "robustness.yaml").config
    heights = cfg.grid["terrain.boxes.0.height"].values
    assert heights is not None and min(heights) <= 0.005 and max(heights) >= 0.04
    positions = cfg.grid["terrain.boxes.0.center.0"].offset
    assert positions is not None and len(positions) >= 5
    assert cfg.grid["terrain.boxes.0.yaw"].uniform == pytest.approx(
        (0.0, math.radians(15.0)), abs=1e-4
    )
    assert cfg.split.tuning  # a tuning part and a held-out part


def test_faults_study_is_the_fault_campaign():
    from wbcomp.runner.faults import standard_faults

    cases = load_study(STUDIES / "faults.yaml").config.grid["fault"].cases
    assert cases is not None
    expected = {c.name: dict(c.overrides) for c in standard_faults(4.6)}
    assert list(cases) == list(expected) and len(cases) == 20
    for name, overrides in expected.items():
        got = cases[name]
        assert set(got) == set(overrides), name
        for key, value in overrides.items():
            assert got[key] == (list(value) if isinstance(value, tuple) else value), (name, key)


@pytest.mark.parametrize(
    ("name", "cells"),
    [
        ("smoke", 8),
        ("faults", 80),
        ("falling", 96),
        pytest.param("robustness", 1152, marks=pytest.mark.slow),
    ],
)
def test_shipped_studies_resolve(tmp_path, name, cells):
    from wbcomp.study.cache import ResultCache
    from wbcomp.study.plan import plan_study

    plan = plan_study(load_study(STUDIES / f"{name}.yaml"), ResultCache(tmp_path))
    assert len(plan.cells) == cells
