"""README.md's results block is what docs/results.json renders (no simulation)."""

import json
from pathlib import Path

from wbcomp.runner.report import BEGIN, END, EXPERIMENTS, render_results

ROOT = Path(__file__).resolve().parents[2]


def _results():
    return json.loads((ROOT / "docs" / "results.json").read_text(encoding="utf-8"))


def test_readme_results_block_is_the_rendered_results_file():
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start, stop = text.index(BEGIN) + len(BEGIN), text.index(END)
    assert text[start:stop].strip("\n") == render_results(_results()), (
        "README.md's results block is stale: run `wbcomp report --from docs/results.json "
        "--write-readme` (or `wbcomp report --write-readme` for fresh numbers)"
    )


def test_results_file_covers_every_experiment_on_the_builtin_plant():
    results = _results()
    assert [e["task"] for e in results["experiments"]] == [e.task for e in EXPERIMENTS]
    for entry in results["experiments"]:
        assert "builtin" in entry["runs"], entry["task"]
        expected = "paper" if entry["figure"] else ("paper", "not an experiment")
        assert entry["paper"]["source"].startswith(expected), entry["task"]
    assert results["example"]["command"].startswith("wbcomp run ")
