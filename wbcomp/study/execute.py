"""Running cells on Dask: a ``LocalCluster`` by default, or an existing scheduler.

Each cell is one :func:`~wbcomp.runner.run.run_task` on a worker (:func:`run_cell`),
which sends back only the run's metrics (a few kB), never its log. Results are stored in
the :class:`~wbcomp.study.cache.ResultCache` by the client as they arrive, in completion
order, so an interrupted study keeps what it finished. A cell whose run raised is
recorded with the error's type and message and stored like any result (a rerun gives the
same error); a cell the cluster could not run (a worker lost, a cancelled task) is
recorded but not stored, so a rerun tries it again.

The local cluster runs one single-threaded worker process per core (``processes=True,
threads_per_worker=1``): a closed-loop run is pure Python and NumPy on small arrays, and
the GIL would serialise threads.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

from .._version import __version__
from ..exceptions import ParameterError
from .cache import ResultCache

__all__ = ["Connection", "connect", "execute", "measure_overhead", "run_cell"]

#: Robots already loaded in this (worker) process, by name.
_ROBOTS: dict[str, Any] = {}
#: Whether this process has run no cell yet.
_FRESH = [True]

#: ``progress(done, total, record)`` after each finished cell.
Progress = Callable[[int, int, Mapping[str, Any]], None]


def _robot(name: str) -> Any:
    """The robot ``name``, loaded once per process (runs never modify it)."""
    if name not in _ROBOTS:
        from ..robot import load_robot

        _ROBOTS[name] = load_robot(name)
    return _ROBOTS[name]


def run_cell(task: Mapping[str, Any]) -> dict[str, Any]:
    """Run one resolved task (a ``TaskConfig.to_dict()``) and return its record.

    Never raises for a failing run: the record then holds ``error`` (type and message)
    instead of ``metrics``.

    Returns:
        ``{"metrics", "error", "cell_time_s" [s] (wall), "cpu_time_s" [s] (this
        process's CPU time: on a shared machine, what the cell costs a core of its own),
        "duration" [s], "first_in_worker", "wbcomp"}`` (plain JSON data).
    """
    import json

    from ..runner.run import _clean, _json_default, run_task

    first, _FRESH[0] = _FRESH[0], False
    start, cpu = time.perf_counter(), time.process_time()
    metrics: dict[str, Any] | None = None
    error: dict[str, str] | None = None
    try:
        result = run_task(dict(task), robot=_robot(str(task.get("robot", "bhr6p"))))
        metrics = _clean(json.loads(json.dumps(result.metrics, default=_json_default)))
    except Exception as exc:  # a failing cell is a result, not a crash of the study
        error = {"type": type(exc).__name__, "message": str(exc)}
    return {
        "metrics": metrics,
        "error": error,
        "cell_time_s": time.perf_counter() - start,
        "cpu_time_s": time.process_time() - cpu,
        "duration": float(task.get("duration", 0.0)),
        "first_in_worker": first,
        "wbcomp": __version__,
    }


@dataclass(frozen=True)
class Connection:
    """A Dask client and what it took to get it.

    Attributes:
        client: The ``dask.distributed.Client``.
        workers: Number of workers the cluster has.
        start_s: [s] wall time to start the cluster (or connect) until its workers are up.
    """

    client: Any
    workers: int
    start_s: float


@contextmanager
def connect(scheduler: str | None = None, workers: int | None = None) -> Iterator[Connection]:
    """A client of a new ``LocalCluster`` (``workers`` processes) or of ``scheduler``.

    Args:
        scheduler: Address of a running scheduler (``tcp://host:8786``); ``None`` starts a
            local cluster, closed on exit.
        workers: Worker processes of the local cluster (default: this machine's cores).

    Raises:
        ParameterError: ``workers`` < 1, or given together with ``scheduler``.
    """
    from dask.distributed import Client, LocalCluster

    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise ParameterError("workers", workers, "must be an integer >= 1")
    if workers is not None and scheduler is not None:
        raise ParameterError("workers", workers, "an existing cluster has its own workers")
    start = time.perf_counter()
    cluster = None
    if scheduler is None:
        n = workers or os.cpu_count() or 1
        cluster = LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
        client = Client(cluster)
        client.wait_for_workers(n)
    else:
        client = Client(scheduler)
    try:
        count = len(client.scheduler_info(n_workers=-1)["workers"])
        yield Connection(client, count, time.perf_counter() - start)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _noop(i: int) -> int:
    return i


def measure_overhead(client: Any, n: int = 40) -> float:
    """[s] mean wall time per task of a burst of ``n`` empty tasks (after one warm-up).

    This is the scheduling cost a cell adds on top of its run (submission, scheduling,
    transfer of a small result), with the cluster's workers sharing the burst.
    """
    client.submit(_noop, -1, pure=False).result()
    start = time.perf_counter()
    client.gather(client.map(_noop, range(n), pure=False))
    return (time.perf_counter() - start) / n


def execute(
    client: Any,
    jobs: Sequence[tuple[str, Mapping[str, Any]]],
    cache: ResultCache,
    progress: Progress | None = None,
) -> dict[str, dict[str, Any]]:
    """Run ``(key, resolved task)`` jobs on the cluster, storing each result as it comes.

    Returns:
        Key -> record of every job run (see :func:`run_cell`).
    """
    from dask.distributed import as_completed

    futures = {
        client.submit(run_cell, dict(task), key=f"wbcomp-cell-{key}", pure=False): key
        for key, task in jobs
    }
    records: dict[str, dict[str, Any]] = {}
    for done, future in enumerate(as_completed(futures), start=1):
        key = futures[future]
        try:
            record = future.result()
            cache.put(key, record)
        except Exception as exc:  # the cluster could not run it: recorded, not stored
            record = {
                "metrics": None,
                "error": {"type": type(exc).__name__, "message": str(exc)},
                "cell_time_s": None,
                "cpu_time_s": None,
                "first_in_worker": False,
                "wbcomp": __version__,
            }
        future.release()
        records[key] = record
        if progress is not None:
            progress(done, len(futures), record)
    return records
