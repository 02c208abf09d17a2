"""Benchmarks of the control stack and the simulator (``wbcomp bench``).

A small registry of cases (:mod:`~wbcomp.bench.registry`), each timed call by call with
:func:`time.perf_counter_ns` after a warm-up (:mod:`~wbcomp.bench.timing`), reported with
the machine it ran on (:mod:`~wbcomp.bench.machine`) as a table and JSON
(:mod:`~wbcomp.bench.report`), against its speed targets. The built-in cases live
in :mod:`wbcomp.bench.cases`; results and how to rerun them are in ``docs/benchmarks.md``.

Example::

    from wbcomp.bench import run_benchmarks, format_table

    report = run_benchmarks(only=["ik"], repeat=200)
    print(format_table(report))
    report.write_json("bench.json")
"""

from .context import BenchContext
from .machine import machine_info
from .profiling import profile_case
from .registry import (
    BenchCase,
    Unavailable,
    Workload,
    get_case,
    list_cases,
    register_case,
    select_cases,
)
from .report import (
    RATIOS,
    TARGETS,
    BenchReport,
    CaseResult,
    Ratio,
    Target,
    format_markdown,
    format_table,
)
from .runner import run_benchmarks, run_case
from .timing import Stats, summarize, time_calls

__all__ = [
    "RATIOS",
    "TARGETS",
    "BenchCase",
    "BenchContext",
    "BenchReport",
    "CaseResult",
    "Ratio",
    "Stats",
    "Target",
    "Unavailable",
    "Workload",
    "format_markdown",
    "format_table",
    "get_case",
    "list_cases",
    "machine_info",
    "profile_case",
    "register_case",
    "run_benchmarks",
    "run_case",
    "select_cases",
    "summarize",
    "time_calls",
]
