"""How a study's wall time scales with workers, measured here and projected to more cores.

A study cell is one closed-loop run in a single-threaded worker process, so a cluster of N
cores runs a study in about

    T(N) = start + warm-up + makespan(cell costs, N) + cells · overhead,

the cluster's start (or connection), a worker's first-cell warm-up (imports, the robot,
the compiled kernels), the cells' CPU costs spread over N cores (longest first, each to
the least loaded core), and the Dask overhead per cell (submission, scheduling, the small
result sent back; measured with a burst of empty tasks, which is an upper bound of the
overhead on a cluster whose scheduler is not also running cells). This module runs a
study from scratch at each given worker count on this machine (fresh output folders),
measures each of those terms and the wall time, and states what N cores would take from
the measured terms, not from a guess.

Command line::

    python -m experiments.study_scaling studies/scaling.yaml --workers 1 2 \
        --project 16 64 --out DIR

The speed-up at w workers is T(1) / T(w) on the cells' run time (``run_s``, the cluster
start excluded); the efficiency is speed-up / w. On a machine shared with other jobs both
are lower bounds; the CPU costs, measured per process, are not affected.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from wbcomp.study import load_study, run_study
from wbcomp.study.cache import ResultCache
from wbcomp.study.estimate import makespan
from wbcomp.study.execute import connect, measure_overhead

__all__ = ["Measurement", "measure", "project", "to_markdown"]


@dataclass(frozen=True)
class Measurement:
    """One run of a study from scratch on a local cluster.

    Attributes:
        workers: Worker processes.
        cells: Cells run.
        start_s: [s] cluster start.
        run_s: [s] wall time of the cells on the cluster.
        cpu_s: [s] CPU time of the cells (their processes), summed.
        warmup_s: [s] mean extra wall time of a worker's first cell over the others'.
        costs: [s] CPU time of each cell.
    """

    workers: int
    cells: int
    start_s: float
    run_s: float
    cpu_s: float
    warmup_s: float
    costs: tuple[float, ...]


def _records(folder: Path) -> list[dict]:
    """Every cell record stored in ``folder``'s cache."""
    cache = ResultCache(folder / "cache")
    return [r for r in (cache.get(k) for k in cache.keys()) if r is not None]


def measure(study_file: str | Path, workers: int, out: Path) -> Measurement:
    """Run ``study_file`` from scratch with ``workers`` local workers into ``out``."""
    if (out / "cache").exists() and any((out / "cache").iterdir()):
        raise FileExistsError(f"out: {out} already holds a cache (a measurement needs a fresh one)")
    outcome = run_study(load_study(study_file), out, workers=workers)
    records = [r for r in _records(out) if r.get("cpu_time_s") is not None]
    warm = [r["cell_time_s"] for r in records if not r["first_in_worker"]]
    first = [r["cell_time_s"] for r in records if r["first_in_worker"]]
    mean_warm = sum(warm) / len(warm) if warm else 0.0
    warmup = max(0.0, sum(first) / len(first) - mean_warm) if first and warm else 0.0
    return Measurement(
        workers=workers,
        cells=outcome.submitted,
        start_s=float(outcome.timing.get("cluster_start_s", 0.0)),
        run_s=float(outcome.timing.get("run_s", 0.0)),
        cpu_s=sum(r["cpu_time_s"] for r in records),
        warmup_s=warmup,
        costs=tuple(r["cpu_time_s"] for r in records),
    )


def project(m: Measurement, cores: int, overhead_s: float) -> float:
    """[s] the study's wall time on ``cores`` cores like this machine's (module docstring)."""
    return m.start_s + m.warmup_s + makespan(m.costs, cores) + m.cells * overhead_s


def to_markdown(ms: Sequence[Measurement], overhead_s: float, cores: Sequence[int]) -> str:
    """The measured table, the cost terms and the projection."""
    base = ms[0].run_s * ms[0].workers
    rows = [
        "| workers | cells | cluster start [s] | run [s] | speed-up | efficiency | CPU [s] |",
        "|---|---|---|---|---|---|---|",
    ]
    for m in ms:
        speed = base / m.run_s if m.run_s else float("nan")
        rows.append(
            f"| {m.workers} | {m.cells} | {m.start_s:.1f} | {m.run_s:.1f} | {speed:.2f} "
            f"| {speed / m.workers:.0%} | {m.cpu_s:.1f} |"
        )
    ref = ms[-1]
    per = ref.cpu_s / ref.cells if ref.cells else 0.0
    lines = [
        *rows,
        "",
        f"Per cell: {per:.2f} s of CPU; worker warm-up {ref.warmup_s:.2f} s; "
        f"Dask overhead {1e3 * overhead_s:.1f} ms.",
        "",
        "| cores | projected wall time [s] |",
        "|---|---|",
        *(f"| {n} | {project(ref, n, overhead_s):.1f} |" for n in cores),
    ]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    """Command line (module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study", help="study file, run from scratch at each worker count")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--project", type=int, nargs="*", default=[16, 64], help="cores")
    parser.add_argument("--out", type=Path, required=True, help="a folder for the runs")
    args = parser.parse_args(argv)
    ms = [measure(args.study, w, args.out / f"w{w}") for w in args.workers]
    with connect(None, max(args.workers)) as conn:
        overhead = measure_overhead(conn.client)
    text = to_markdown(ms, overhead, args.project)
    (args.out / "scaling.md").write_text(text + "\n")
    (args.out / "scaling.json").write_text(
        json.dumps({"overhead_s": overhead, "runs": [m.__dict__ for m in ms]}, indent=2) + "\n"
    )
    print(text)


if __name__ == "__main__":
    main()
