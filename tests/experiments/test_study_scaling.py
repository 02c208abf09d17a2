"""The study scaling model: measured terms, speed-up and the projection to more cores."""

from __future__ import annotations

from pathlib import Path

import pytest

from experiments.study_scaling import Measurement, measure, project, to_markdown


def _m(workers: int, run_s: float) -> Measurement:
    return Measurement(workers, 4, 2.0, run_s, 8.0, 0.5, (3.0, 2.0, 2.0, 1.0))


def test_projection_adds_start_warmup_makespan_and_overhead():
    # makespan of 3, 2, 2, 1 on 2 cores: {3, 1} and {2, 2} -> 4; on 16 cores -> 3
    assert project(_m(2, 5.0), 2, 0.01) == pytest.approx(2.0 + 0.5 + 4.0 + 0.04)
    assert project(_m(2, 5.0), 16, 0.0) == pytest.approx(2.5 + 3.0)


def test_table_states_speed_up_and_efficiency_against_one_worker():
    text = to_markdown([_m(1, 8.0), _m(2, 5.0)], 0.002, [16])
    assert "| 2 | 4 | 2.0 | 5.0 | 1.60 | 80% | 8.0 |" in text
    assert "Dask overhead 2.0 ms" in text
    assert "| 16 | 5.5 |" in text


def test_a_measurement_needs_a_fresh_folder(tmp_path: Path):
    (tmp_path / "cache" / "ab").mkdir(parents=True)
    (tmp_path / "cache" / "ab" / "x.json").write_text("{}")
    with pytest.raises(FileExistsError, match="out:"):
        measure("studies/scaling.yaml", 1, tmp_path)
