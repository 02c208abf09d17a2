"""Run a study: plan it, run the cells not yet stored on Dask, write table, summary, plots.

Library use::

    from wbcomp.study import load_study, run_study
    outcome = run_study(load_study("studies/smoke.yaml"), "runs/study/smoke", workers=2)
    outcome.table.groupby("sim.backend")["ok"].mean(), outcome.submitted

The output folder holds ``cache/`` (one record per distinct cell, see
:mod:`wbcomp.study.cache`), ``results.parquet`` (or ``results.csv``), ``summary.md``,
``heatmap.png`` (``heatmap_2.png``... for further heat maps of the study) and
``timing.json`` (cells submitted, cluster start, wall time). A rerun, or a grown study
in the same folder, runs only the cells the cache lacks; when it lacks none, no cluster
is started.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from .cache import ResultCache
from .config import LoadedStudy
from .execute import Progress, connect, execute
from .plan import StudyPlan, plan_study
from .plots import write_heatmap
from .summary import build_table, summary_markdown, write_table

__all__ = ["StudyOutcome", "run_study"]


@dataclass(frozen=True)
class StudyOutcome:
    """What :func:`run_study` did and wrote.

    Attributes:
        plan: The planned cells.
        table: One row per cell (:func:`~wbcomp.study.summary.build_table`).
        summary: The markdown summary.
        submitted: Cells sent to the cluster (0 when every cell was cached).
        files: Files written (table, summary, heat map, timing).
        timing: Wall times [s]: ``cluster_start_s``, ``run_s`` (cells on the cluster),
            ``total_s``; and ``workers``.
    """

    plan: StudyPlan
    table: pd.DataFrame
    summary: str
    submitted: int
    files: tuple[Path, ...]
    timing: dict[str, Any]


def _axis_labels(study: LoadedStudy) -> dict[str, str]:
    """Axis name -> plot label (saying when values are relative to the task's)."""
    words = {"offset": "offset from the task's value", "scale": "times the task's value"}
    return {
        name: f"{name} ({words[axis.kind]})" if axis.kind in words else name
        for name, axis in study.config.axes.items()
    }


def run_study(
    study: LoadedStudy,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    where: Mapping[str, Any] | None = None,
    progress: Progress | None = None,
) -> StudyOutcome:
    """Run every cell of ``study`` not yet in ``out_dir``'s cache and write the results.

    Args:
        study: The study.
        out_dir: Output folder (module docstring).
        workers: Worker processes of the local cluster (default: the machine's cores).
        scheduler: Address of an existing Dask scheduler instead of a local cluster.
        where: Axis name -> value: run and report only the matching cells.
        progress: Called after each finished cell.

    Raises:
        ConfigError, NameLookupError: A task, override or cell that does not validate
            (checked before anything runs).
    """
    start = time.perf_counter()
    out = Path(out_dir)
    cache = ResultCache(out / "cache")
    plan = plan_study(study, cache, where)
    jobs = plan.todo
    timing: dict[str, Any] = {"cells": len(plan.cells), "submitted": len(jobs)}
    new: dict[str, dict[str, Any]] = {}
    if jobs:
        with connect(scheduler, workers) as conn:
            timing.update(workers=conn.workers, cluster_start_s=conn.start_s)
            t0 = time.perf_counter()
            new = execute(conn.client, jobs, cache, progress)
            timing["run_s"] = time.perf_counter() - t0
    records = {k: new.get(k) or cache.get(k) for k in set(plan.keys)}
    table = build_table(plan, records)
    out.mkdir(parents=True, exist_ok=True)
    files = [write_table(table, out / "results")]
    summary = summary_markdown(table, study.config, study.name)
    (out / "summary.md").write_text(summary + "\n")
    files.append(out / "summary.md")
    for i, heatmap in enumerate(study.config.heatmaps):
        name = "heatmap.png" if i == 0 else f"heatmap_{i + 1}.png"
        files.append(write_heatmap(table, heatmap, out / name, _axis_labels(study)))
    timing["total_s"] = time.perf_counter() - start
    (out / "timing.json").write_text(json.dumps(timing, indent=2) + "\n")
    files.append(out / "timing.json")
    return StudyOutcome(plan, table, summary, len(jobs), tuple(files), timing)
