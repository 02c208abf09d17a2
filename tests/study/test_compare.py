from __future__ import annotations

import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.study.cache import ResultCache
from wbcomp.study.compare import compare_markdown
from wbcomp.study.config import load_study
from wbcomp.study.plan import plan_study
from wbcomp.study.summary import build_table, read_table, write_table

STUDY = {
    "tasks": ["walk_flat"],
    "grid": {"sim.command_delay": [0, 1]},
    "plants": {"sim.contact.friction": {"uniform": [0.6, 1]}},
    "draws": 4,
    "split": {"tuning": {"draw": [0, 1]}},
    "metrics": ["max_torso_tilt_deg"],
}


def _table(plan, fallen):
    """The table of ``plan`` with the cells for which ``fallen(cell)`` holds fallen."""
    records = {
        key: {"metrics": {"fallen": fallen(cell), "max_torso_tilt_deg": 1.0}, "error": None}
        for cell, key in zip(plan.cells, plan.keys, strict=True)
    }
    return build_table(plan, records)


def test_rates_side_by_side_per_part_and_axis(tmp_path):
    plan = plan_study(load_study(STUDY), ResultCache(tmp_path))
    before = _table(plan, lambda c: c.labels["sim.command_delay"] == 1)
    after = _table(plan, lambda c: c.labels["sim.command_delay"] == 1 and c.labels["draw"] == 3)
    text = compare_markdown(before, after, plan.study.config, ("old", "new"))
    assert "| all cells | 4/8 (50.0 %) | 7/8 (87.5 %) | 2/4 (50.0 %) | 4/4 (100.0 %) |" in text
    assert "| 1 | 0/4 (0.0 %) | 3/4 (75.0 %) | 0/2 (0.0 %) | 2/2 (100.0 %) |" in text
    assert "### per sim.contact.friction" in text
    assert "Cells new holds and old loses: 3; the reverse: 0." in text


def test_tables_of_other_cells_are_refused(tmp_path):
    plan = plan_study(load_study(STUDY), ResultCache(tmp_path))
    table = _table(plan, lambda c: False)
    with pytest.raises(ConfigError, match="baseline: its 8 cells and these 3 differ"):
        compare_markdown(table, table.head(3), plan.study.config)


def test_read_table_round_trip_and_missing_folder(tmp_path):
    plan = plan_study(load_study(STUDY), ResultCache(tmp_path / "cache"))
    table = _table(plan, lambda c: c.index % 3 == 0)
    write_table(table, tmp_path / "results")
    assert read_table(tmp_path)["ok"].tolist() == table["ok"].tolist()
    with pytest.raises(ConfigError, match=r"baseline: no results\.parquet"):
        read_table(tmp_path / "nowhere")
