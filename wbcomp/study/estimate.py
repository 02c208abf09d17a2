"""The wall time a study will take, from measured costs (``wbcomp study FILE --dry-run``).

The estimate adds, for the cells not yet in the cache:

* the time to start the cluster (or connect to it), measured;
* a worker's warm-up: its first cell also pays the imports, the robot's loading and the
  compiled kernels' loading (from the cache's first cells, or a calibration warm-up run);
* the makespan of the cells' costs on the workers (longest first, each to the least
  loaded worker), a cell costing ``rate * duration`` [s] per task and plant
  (``sim.backend``, where the task has one): the rate from the cache (the wall time per
  simulated second of the stored cells of that task and plant) or, for one with no stored
  cell, from a calibration: one of its cells run in full in this process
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
        cpu_rate: [s/s] CPU time per simulated second: the wall time on a core of its own
            (on a shared machine the wall time is longer).
    """

    rate: float
    source: str
    warmup_s: float = 0.0
    cpu_rate: float | None = None

    def cost(self, duration: float, cpu: bool = False) -> float:
        """[s] wall (or, with ``cpu``, CPU) time of a cell simulating ``duration`` [s]."""
        rate = self.cpu_rate if cpu and self.cpu_rate is not None else self.rate
        return rate * duration


def model_from_records(records: Sequence[Mapping[str, Any]]) -> CostModel | None:
    """The cost of a task from its stored cells (``None`` without a timed one)."""
    timed = [r for r in records if r.get("cell_time_s") and r.get("duration")]
    warm = [r for r in timed if not r.get("first_in_worker")] or timed
    if not warm:
        return None
    rate = sum(r["cell_time_s"] for r in warm) / sum(r["duration"] for r in warm)
    first = [r["cell_time_s"] - rate * r["duration"] for r in timed if r.get("first_in_worker")]
    warmup = max(0.0, sum(first) / len(first)) if first and len(warm) < len(timed) else 0.0
    cpu = [r for r in warm if r.get("cpu_time_s")]
    cpu_rate = sum(r["cpu_time_s"] for r in cpu) / sum(r["duration"] for r in cpu) if cpu else None
    return CostModel(rate, "cache", warmup, cpu_rate)


def calibrate(task: TaskConfig) -> CostModel:
    """The cost of ``task`` from one run of it in full in this process (module docstring).

    A short warm-up run first takes the imports and the loading out of the timing.
    """
    t0 = run_cell(task.replace(duration=min(task.duration, WARMUP)).to_dict())["cell_time_s"]
    run = run_cell(task.to_dict())
    rate = run["cell_time_s"] / task.duration
    warmup = max(t0 - rate * min(task.duration, WARMUP), 0.0)
    return CostModel(rate, "calibration", warmup, run["cpu_time_s"] / task.duration)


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
        cpu_s: [s] the cells' CPU time.
        cpu_makespan_s: [s] the cells' runs on as many cores of their own.
        sources: Task (and plant) -> where its cost came from.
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
    cpu_s: float = 0.0
    cpu_makespan_s: float = 0.0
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
                f"  CPU time {self.cpu_s:.1f} s in all: {self.cpu_makespan_s:.1f} s on"
                f" {self.workers} cores of their own (the runs' wall time on a quiet machine)",
            ]
        )


def _group(cell_task: str, task: TaskConfig) -> str:
    """Cost group of a cell: its task, and its plant where the task names one."""
    plant = getattr(task.sim, "backend", None)
    return f"{cell_task}/{plant}" if plant else cell_task


def _models(plan: StudyPlan, cache: ResultCache, todo: set[str]) -> dict[str, CostModel]:
    """Cost group -> cost model (from its cached cells, else calibrated on its first)."""
    groups: dict[str, list[int]] = {}
    for i, (cell, task) in enumerate(zip(plan.cells, plan.tasks, strict=True)):
        groups.setdefault(_group(cell.task, task), []).append(i)
    models: dict[str, CostModel] = {}
    for name, members in groups.items():
        keys = {plan.keys[i] for i in members}
        stored = [r for r in (cache.get(k) for k in keys - todo) if r is not None]
        model = model_from_records(stored)
        if model is None and keys & todo:
            model = calibrate(plan.tasks[next(i for i in members if plan.keys[i] in todo)])
        if model is not None:
            models[name] = model
    return models


def estimate_plan(
    plan: StudyPlan, cache: ResultCache, scheduler: str | None = None, workers: int | None = None
) -> Estimate:
    """Measure the cluster and the runs' cost, and estimate ``plan``'s wall time.

    Args:
        plan: The study's plan.
        cache: Its result store (the costs of stored cells).
        scheduler: Address of the Dask scheduler the study would use (its workers).
        workers: Workers of the local cluster (default: this machine's cores). More
            workers than cores estimate a machine with that many cores like these: the
            cluster measured then has as many workers as this machine has cores.
    """
    todo_keys = {k for k, _ in plan.todo}
    models = _models(plan, cache, todo_keys)
    costs, cpu, seen = [], [], set()
    for cell, key, task in zip(plan.cells, plan.keys, plan.tasks, strict=True):
        if key in todo_keys and key not in seen:
            seen.add(key)
            model = models[_group(cell.task, task)]
            costs.append(model.cost(task.duration))
            cpu.append(model.cost(task.duration, cpu=True))
    cores = os.cpu_count() or 1
    start, overhead, n = 0.0, 0.0, workers or cores
    if costs:  # a cluster is started only when something is left to run
        probe = None if scheduler is not None else min(n, cores)
        with connect(scheduler, probe) as conn:
            overhead = measure_overhead(conn.client)
            start = conn.start_s
            n = conn.workers if scheduler is not None else n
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
        cpu_s=sum(cpu),
        cpu_makespan_s=makespan(cpu, n),
        sources={t: m.source for t, m in models.items()},
    )
