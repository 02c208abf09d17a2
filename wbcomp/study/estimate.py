"""The wall time a study will take, from measured costs (``wbcomp study FILE --dry-run``).

The estimate adds, for the cells not yet in the cache:

* the time to start the cluster (or connect to it), measured;
* a worker's warm-up: its first cell also pays the imports, the robot's loading and the
  compiled kernels' loading (from the cache's first cells, or a calibration warm-up run);
* the makespan of the cells' costs on the workers (longest first, each to the least
  loaded worker), a cell costing ``rate * duration`` [s] per task: the rate from
  the cache (the wall time per simulated second of the task's stored cells) or, for a task
  with no stored cell, from a calibration: one of its cells run in full in this process
  after a 0.1 s warm-up run (a walking run's cost per second is not that of its first
  second, and a fall costs more than a walk: the more cells are cached, the better);
* the Dask overhead per cell (:func:`~wbcomp.study.execute.measure_overhead`), measured.

The calibration runs on this machine, with whatever else it is running at the time: on a
shared or busy machine the estimate is an upper bound of what a quiet one would take.
"""

from __future__ import annotations

import heapq
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..runner.task import TaskConfig
from .cache import ResultCache
from .execute import connect, measure_overhead, run_cell
from .plan import StudyPlan

__all__ = ["CostModel", "Estimate", "calibrate", "estimate_plan", "makespan", "model_from_records"]

#: [s] simulated duration of the calibration's warm-up run.
WARMUP = 0.1


@dataclass(frozen=True)
class CostModel:
    """Wall time of one cell of a task: ``rate * duration``.

    Attributes:
        rate: [s/s] wall time per simulated second.
        source: ``"cache"`` or ``"calibration"``.
        warmup_s: [s] extra time of a worker's first cell.
    """

    rate: float
    source: str
    warmup_s: float = 0.0

    def cost(self, duration: float) -> float:
        """[s] wall time of a cell simulating ``duration`` [s]."""
        return self.rate * duration


def model_from_records(records: Sequence[Mapping[str, Any]]) -> CostModel | None:
    """The cost of a task from its stored cells (``None`` without a timed one)."""
    timed = [r for r in records if r.get("cell_time_s") and r.get("duration")]
    warm = [r for r in timed if not r.get("first_in_worker")] or timed
    if not warm:
        return None
    rate = sum(r["cell_time_s"] for r in warm) / sum(r["duration"] for r in warm)
    first = [r["cell_time_s"] - rate * r["duration"] for r in timed if r.get("first_in_worker")]
    warmup = max(0.0, sum(first) / len(first)) if first and len(warm) < len(timed) else 0.0
    return CostModel(rate, "cache", warmup)


def calibrate(task: TaskConfig) -> CostModel:
    """The cost of ``task`` from one run of it in full in this process (module docstring).

    A short warm-up run first takes the imports and the loading out of the timing.
    """
    t0 = run_cell(task.replace(duration=min(task.duration, WARMUP)).to_dict())["cell_time_s"]
    t1 = run_cell(task.to_dict())["cell_time_s"]
    rate = t1 / task.duration
    return CostModel(rate, "calibration", max(t0 - rate * min(task.duration, WARMUP), 0.0))


def makespan(costs: Sequence[float], workers: int) -> float:
    """[s] finishing time of ``costs`` on ``workers``, longest first to the least loaded."""
    loads = [0.0] * max(1, min(workers, len(costs)))
    for c in sorted(costs, reverse=True):
        heapq.heapreplace(loads, loads[0] + c)
    return max(loads)


@dataclass(frozen=True)
class Estimate:
    """The expected wall time of a study.

    Attributes:
        cells: Cells of the study.
        cached: Cells whose result is in the cache.
        todo: Distinct cells not in the cache.
        workers: Workers of the cluster.
        start_s: [s] cluster start (or connection), measured.
        overhead_s: [s] Dask overhead per cell, measured.
        warmup_s: [s] extra time of a worker's first cell.
        makespan_s: [s] the cells' runs on the workers.
        run_s: [s] the cells' runs one after the other.
        sources: Task -> where its cost came from.
    """

    cells: int
    cached: int
    todo: int
    workers: int
    start_s: float
    overhead_s: float
    warmup_s: float
    makespan_s: float
    run_s: float
    sources: dict[str, str] = field(default_factory=dict)

    @property
    def total_s(self) -> float:
        """[s] the whole study (zero when every cell is cached)."""
        if not self.todo:
            return 0.0
        return self.start_s + self.warmup_s + self.makespan_s + self.todo * self.overhead_s

    def text(self) -> str:
        """The estimate in a few lines."""
        per = self.run_s / self.todo if self.todo else 0.0
        src = ", ".join(f"{t}: {s}" for t, s in self.sources.items()) or "-"
        return "\n".join(
            [
                f"{self.cells} cells: {self.cached} cached, {self.todo} distinct to run "
                f"on {self.workers} workers",
                f"estimated wall time: {self.total_s:.1f} s",
                f"  runs: {self.run_s:.1f} s in all ({per:.2f} s a cell; costs from {src}),"
                f" {self.makespan_s:.1f} s on {self.workers} workers",
                f"  cluster start {self.start_s:.2f} s, worker warm-up {self.warmup_s:.2f} s,"
                f" Dask overhead {1e3 * self.overhead_s:.1f} ms a cell",
            ]
        )


def _models(plan: StudyPlan, cache: ResultCache, todo: set[str]) -> dict[str, CostModel]:
    """Task -> cost model (from its cached cells, else calibrated on its first cell)."""
    models: dict[str, CostModel] = {}
    for task in plan.study.config.tasks:
        keys = [k for c, k in zip(plan.cells, plan.keys, strict=True) if c.task == task]
        stored = [r for r in (cache.get(k) for k in set(keys) - todo) if r is not None]
        model = model_from_records(stored)
        if model is None and set(keys) & todo:
            first = next(
                i for i, k in enumerate(plan.keys) if k in todo and plan.cells[i].task == task
            )
            model = calibrate(plan.tasks[first])
        if model is not None:
            models[task] = model
    return models


def estimate_plan(
    plan: StudyPlan, cache: ResultCache, scheduler: str | None = None, workers: int | None = None
) -> Estimate:
    """Measure the cluster and the runs' cost, and estimate ``plan``'s wall time."""
    todo_keys = {k for k, _ in plan.todo}
    models = _models(plan, cache, todo_keys)
    costs, seen = [], set()
    for cell, key, task in zip(plan.cells, plan.keys, plan.tasks, strict=True):
        if key in todo_keys and key not in seen:
            seen.add(key)
            costs.append(models[cell.task].cost(task.duration))
    start, overhead, n = 0.0, 0.0, workers or os.cpu_count() or 1
    if costs:  # a cluster is started only when something is left to run
        with connect(scheduler, workers) as conn:
            overhead = measure_overhead(conn.client)
            start, n = conn.start_s, conn.workers
    warmup = max((m.warmup_s for m in models.values()), default=0.0)
    return Estimate(
        cells=len(plan.cells),
        cached=sum(k in plan.cached for k in plan.keys),
        todo=len(todo_keys),
        workers=n,
        start_s=start,
        overhead_s=overhead,
        warmup_s=warmup,
        makespan_s=makespan(costs, n),
        run_s=sum(costs),
        sources={t: m.source for t, m in models.items()},
    )
