from __future__ import annotations

import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.study.cache import ResultCache
from wbcomp.study.config import load_study
from wbcomp.study.estimate import CostModel, makespan, model_from_records
from wbcomp.study.plan import plan_study
from wbcomp.study.summary import build_table, summary_markdown

STUDY = {
    "tasks": ["walk_flat"],
    "overrides": {"duration": 1.0},
    "grid": {"sim.command_delay": [0, 1]},
    "plants": {"sim.servo.bandwidth": [20.0, 30.0], "sim.contact.friction": {"uniform": [0.6, 1]}},
    "draws": 8,
    "split": {"tuning": {"draw": [0, 1, 2, 3]}},
    "metrics": ["max_torso_tilt_deg", "peak_contact_force_N.l_sole"],
    "description": "plan check",
}


def test_plan_keys_cache_and_where(tmp_path):
    cache = ResultCache(tmp_path)
    study = load_study(STUDY)
    plan = plan_study(study, cache)
    assert len(plan.cells) == 2 * 2 * 8 and len(set(plan.keys)) == 32 and not plan.cached
    assert len(plan.todo) == 32
    cache.put(plan.keys[0], {"metrics": {"fallen": False}})
    again = plan_study(study, cache)
    assert again.cached == {plan.keys[0]} and len(again.todo) == 31
    only = plan_study(study, cache, {"sim.command_delay": 1, "sim.servo.bandwidth": 30.0})
    assert len(only.cells) == 8
    assert all(t.sim.command_delay == 1 and t.sim.servo.bandwidth == 30.0 for t in only.tasks)
    with pytest.raises(ConfigError, match="--where nope"):
        plan_study(study, cache, {"nope": 1})


def test_duplicate_cells_share_one_key(tmp_path):
    study = load_study({"tasks": ["walk_flat"], "grid": {"sim.servo.bandwidth": [20.0, 20]}})
    plan = plan_study(study, ResultCache(tmp_path))
    assert len(plan.cells) == 2 and len(set(plan.keys)) == 1 and len(plan.todo) == 1


def test_table_and_summary_from_records(tmp_path):
    plan = plan_study(load_study(STUDY), ResultCache(tmp_path))
    records = {}
    for i, (cell, key) in enumerate(zip(plan.cells, plan.keys, strict=True)):
        fallen = cell.labels["sim.command_delay"] == 1 and cell.labels["draw"] % 2 == 0
        metrics = {"fallen": fallen, "max_torso_tilt_deg": float(i), "peak_contact_force_N": {}}
        records[key] = {"metrics": metrics, "error": None, "cell_time_s": 1.0}
    records[plan.keys[5]] = {"metrics": None, "error": {"type": "SimulationError", "message": "x"}}
    table = build_table(plan, records)
    assert table["ok"].sum() == 32 - 8 - 1
    assert table["part"].value_counts().to_dict() == {"tuning": 16, "held_out": 16}
    assert table["peak_contact_force_N.l_sole"].isna().all()
    assert table.loc[5, "error_type"] == "SimulationError" and table.loc[5, "fallen"] is pd_na()
    text = summary_markdown(table, plan.study.config, "check")
    assert "**23/32 (71.9 %)**" in text and "failing runs: 1" in text
    assert "- tuning part: 12/16" in text and "- held-out part: 11/16" in text
    assert "| 1 | 8/16 (50.0 %) |" in text  # per sim.command_delay, all cells
    assert text.count("### per sim.contact.friction") == 1 and "](" not in text
    assert "## worst 10 cells" in text


def test_ok_when_bounds_replace_not_fallen():
    from wbcomp.study.summary import verdict

    assert verdict({"fallen": False}, {}) and not verdict({"fallen": True}, {})
    bounds = {"peak_chest_force_N": 0.0, "a.b": 2.0}
    assert verdict({"fallen": True, "peak_chest_force_N": 0.0, "a": {"b": 1.5}}, bounds)
    assert not verdict({"fallen": False, "peak_chest_force_N": 12.0, "a": {"b": 1.5}}, bounds)
    assert not verdict({"peak_chest_force_N": 0.0}, bounds)  # a missing metric fails
    assert not verdict(None, bounds)
    upright = {"fallen": 0.0, "max_torso_tilt_deg": 10.0}  # a flag counts as 0 or 1
    assert verdict({"fallen": False, "max_torso_tilt_deg": 9.9}, upright)
    assert not verdict({"fallen": True, "max_torso_tilt_deg": 9.9}, upright)
    assert not verdict({"fallen": False, "max_torso_tilt_deg": 10.1}, upright)


def test_summary_names_the_ok_rule(tmp_path):
    study = load_study({"tasks": ["walk_flat"], "ok_when": {"peak_chest_force_N": 0.0}})
    plan = plan_study(study, ResultCache(tmp_path))
    records = {plan.keys[0]: {"metrics": {"fallen": True, "peak_chest_force_N": 0.0}}}
    table = build_table(plan, records)
    assert bool(table.loc[0, "ok"])
    assert "Success (peak_chest_force_N <= 0, no error): **1/1" in summary_markdown(
        table, study.config
    )


def pd_na():
    import pandas as pd

    return pd.NA


def test_cost_models_and_makespan():
    assert makespan([], 4) == 0.0
    assert makespan([3.0, 3.0, 2.0, 2.0, 2.0], 2) == 7.0  # longest first: 3+2+2, 3+2
    assert makespan([1.0] * 5, 16) == 1.0
    records = [
        {"cell_time_s": 5.0, "duration": 2.0, "first_in_worker": True},
        {"cell_time_s": 2.0, "cpu_time_s": 1.0, "duration": 2.0, "first_in_worker": False},
        {"cell_time_s": 4.0, "cpu_time_s": 1.0, "duration": 4.0, "first_in_worker": False},
        {"cell_time_s": None, "duration": 2.0, "error": {"type": "X"}},
    ]
    model = model_from_records(records)
    assert model is not None and model.source == "cache"
    assert model.rate == pytest.approx(1.0) and model.warmup_s == pytest.approx(3.0)
    assert model.cost(3.0) == pytest.approx(3.0)
    assert model.cost(3.0, cpu=True) == pytest.approx(1.0)  # 2 s of CPU for 6 s simulated
    assert model_from_records([]) is None
    assert CostModel(0.25, "calibration").cost(2.0) == pytest.approx(0.5)


def test_table_file_parquet_or_csv(tmp_path, monkeypatch):
    import sys

    import pandas as pd

    from wbcomp.study.summary import write_table

    table = pd.DataFrame({"cell": [0, 1], "ok": [True, False], "x": [0.5, None]})
    path = write_table(table, tmp_path / "results")
    assert path.suffix == ".parquet"
    pd.testing.assert_frame_equal(pd.read_parquet(path), table)
    monkeypatch.setitem(sys.modules, "pyarrow", None)  # as if it were not installed
    path = write_table(table, tmp_path / "fallback")
    assert path.suffix == ".csv"
    pd.testing.assert_frame_equal(pd.read_csv(path), table)
