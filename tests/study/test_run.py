"""A small study on a real LocalCluster: table, summary, heat map, resume, failing cells."""

from __future__ import annotations

import json
import re

import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from wbcomp.cli import cli
from wbcomp.study import load_study, run_study
from wbcomp.study import run as study_run

pytestmark = pytest.mark.slow

#: 4 cells of 0.5 s; the two with a tiny max_speed diverge at once (a SimulationError).
STUDY = {
    "description": "machinery check",
    "tasks": ["walk_flat"],
    "overrides": {"duration": 0.5},
    "grid": {"sim.max_speed": [50.0, 1.0e-6]},
    "plants": {"sim.backend": ["builtin", "mujoco"]},
    "metrics": ["max_torso_tilt_deg", "peak_contact_force_N.l_sole", "final_base_position_m"],
    "heatmaps": [{"x": "sim.max_speed", "y": "sim.max_speed", "by": "sim.backend"}],
}


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("study")
    path = folder / "check.yaml"
    path.write_text(yaml.safe_dump(STUDY))
    seen = []
    outcome = run_study(
        load_study(path), folder / "out", workers=2, progress=lambda *a: seen.append(a[:2])
    )
    return path, folder / "out", outcome, seen


def test_study_on_a_local_cluster(first_run):
    _, out, outcome, seen = first_run
    assert outcome.submitted == 4 and outcome.timing["workers"] == 2
    assert sorted(seen) == [(i, 4) for i in range(1, 5)]
    table = pd.read_parquet(out / "results.parquet")
    assert len(table) == 4 and list(table["cell"]) == [0, 1, 2, 3]
    good = table[table["sim.max_speed"] == 50.0]
    assert good["ok"].all() and good["error_type"].isna().all()
    assert (good["peak_contact_force_N.l_sole"] > 100.0).all()  # standing on it
    assert json.loads(good["final_base_position_m"].iloc[0])[2] > 0.5
    bad = table[table["sim.max_speed"] != 50.0]
    assert not bad["ok"].any() and (bad["error_type"] == "SimulationError").all()
    assert bad["error"].str.contains("diverged").all()
    summary = (out / "summary.md").read_text()
    assert "**2/4 (50.0 %)**" in summary and "failing runs: 2" in summary
    assert "mujoco" in summary and "builtin" in summary and "SimulationError" in summary
    assert (out / "heatmap.png").stat().st_size > 1000
    assert len(list((out / "cache").glob("??/*.json"))) == 4


def test_resume_runs_nothing(first_run, monkeypatch):
    path, out, outcome, _ = first_run

    def no_cluster(*args, **kwargs):
        raise AssertionError("a cluster was started")

    monkeypatch.setattr(study_run, "connect", no_cluster)
    again = run_study(load_study(path), out, workers=2)
    assert again.submitted == 0 and "cluster_start_s" not in again.timing
    pd.testing.assert_frame_equal(again.table, outcome.table)


def test_rerun_beside_a_baseline_writes_the_comparison(first_run, tmp_path):
    path, out, _, _ = first_run
    base = tmp_path / "base"
    base.mkdir()
    (base / "results.parquet").write_bytes((out / "results.parquet").read_bytes())
    args = ["study", str(path), "-o", str(out), "--baseline", str(base), "-q"]
    result = CliRunner().invoke(cli, args)
    assert result.exit_code == 0, result.output
    assert "ran 0 of 4 cells" in result.output
    text = (out / "comparison.md").read_text()
    assert "| all cells | 2/4 (50.0 %) | 2/4 (50.0 %) |" in text
    assert "Cells after holds and before loses: 0; the reverse: 0." in text


def test_dry_run_of_a_grown_study_on_a_running_scheduler(first_run):
    from dask.distributed import LocalCluster

    path, out, _, _ = first_run
    grown = dict(
        STUDY, plants={"sim.backend": ["builtin", "mujoco"], "sim.servo.bandwidth": [20.0, 30.0]}
    )
    path.write_text(yaml.safe_dump(grown))
    args = ["study", str(path), "-o", str(out), "--dry-run"]
    with LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address=None) as cluster:
        result = CliRunner().invoke(cli, [*args, "--scheduler", cluster.scheduler_address])
    assert result.exit_code == 0, result.output
    assert (
        "8 cells: 4 cached, 4 distinct to run on 1 workers" in result.output
    )  # bandwidth 20 is the default
    assert re.search(r"costs from walk_flat(/builtin)?: cache", result.output)
    assert "estimated wall time" in result.output
    assert not list(out.glob("cache/??/*.json"))[4:]  # nothing ran
