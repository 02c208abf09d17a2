"""Smoke test of ``wbcomp bench`` (what CI runs): it runs, writes valid JSON, names every case.

No timing assertions: benchmarks are not timed tests.
"""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from wbcomp.bench import list_cases
from wbcomp.cli import cli


@pytest.mark.slow
def test_bench_repeat_3_writes_json_with_every_case(tmp_path):
    out = tmp_path / "bench.json"
    result = CliRunner().invoke(
        cli, ["bench", "--repeat", "3", "--quick", "--json", str(out)], catch_exceptions=False
    )
    assert result.exit_code == 0, result.output
    data = json.loads(out.read_text())  # strict JSON (no NaN)
    names = [c["name"] for c in data["cases"]]
    assert names == [c.name for c in list_cases()]
    for case in data["cases"]:
        assert case["status"] in ("ok", "unavailable"), case
        if case["status"] == "ok":
            assert case["stats"]["n"] >= 1
            assert 0 < case["stats"]["median_s"] <= case["stats"]["p99_s"]
        else:
            assert case["reason"]
    machine = data["machine"]
    for key in ("platform", "cpu_model", "cpu_count", "python", "packages"):
        assert machine[key]
    for dist in ("numpy", "pin", "placo"):
        assert machine["packages"][dist]
    assert {t["name"] for t in data["targets"]} == {
        "walk_tick",
        "ik_speedup",
        "walk_uneven_rtf",
        "walk_flat_rtf",
        "sim_vs_mujoco",
    }
    # the printed table lists every case
    for name in names:
        assert name in result.output


@pytest.mark.slow
def test_bench_only_selects_cases_and_rejects_unknown_names(tmp_path):
    out = tmp_path / "b.json"
    runner = CliRunner()
    result = runner.invoke(cli, ["bench", "--only", "walking", "--repeat", "2", "--json", str(out)])
    assert result.exit_code == 0, result.output
    names = [c["name"] for c in json.loads(out.read_text())["cases"]]
    assert names == ["walking.stabilizer", "walking.replan"]

    result = runner.invoke(cli, ["bench", "--only", "no_such_case"])
    assert result.exit_code != 0
    assert "no_such_case" in str(result.exception or result.output)


def test_bench_list_names_every_case():
    result = CliRunner().invoke(cli, ["bench", "--list"])
    assert result.exit_code == 0
    for case in list_cases():
        assert case.name in result.output
