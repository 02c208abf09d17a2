"""Benchmark results: per-case results, ratios between cases, targets, JSON and table.

A :class:`BenchReport` holds the :class:`CaseResult` of every case that ran, the
:class:`Ratio` between paired cases (PlaCo vs pink, the built-in simulator vs MuJoCo) and the
verdict of every speed :class:`Target`.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from .timing import Stats

__all__ = [
    "RATIOS",
    "TARGETS",
    "BenchReport",
    "CaseResult",
    "Ratio",
    "Target",
    "format_markdown",
    "format_table",
]

Status = Literal["ok", "unavailable", "error"]

#: Below this CPU/wall fraction the table flags a case as contended.
CPU_WARNING = 0.9


@dataclass(frozen=True)
class CaseResult:
    """Outcome of one case.

    Attributes:
        name: Case name.
        title: One-line description.
        status: ``"ok"``, ``"unavailable"`` (setup said why) or ``"error"`` (it raised).
        reason: Why it is unavailable or failed (empty when ok).
        repeat: Timed calls.
        warmup: Untimed calls before.
        stats: Wall-time statistics of one call (``None`` unless ok).
        sim_time: Simulated time of one call [s], for simulating cases.
        info: What was measured.
        cpu_fraction: CPU time over wall time of the timed loop (< 1: the process had
            to wait for a core, e.g. on a shared machine, and the times are inflated).
    """

    name: str
    title: str
    status: Status
    reason: str = ""
    repeat: int = 0
    warmup: int = 0
    stats: Stats | None = None
    sim_time: float | None = None
    info: Mapping[str, Any] = field(default_factory=dict)
    cpu_fraction: float | None = None

    @property
    def ok(self) -> bool:
        """Whether the case ran and was timed."""
        return self.status == "ok" and self.stats is not None

    @property
    def real_time_factor(self) -> float | None:
        """Simulated time over median wall time (> 1: faster than real time)."""
        if not self.ok or not self.sim_time or self.stats is None or self.stats.median <= 0:
            return None
        return self.sim_time / self.stats.median

    def as_dict(self) -> dict[str, Any]:
        """JSON-able dict."""
        return {
            "name": self.name,
            "title": self.title,
            "status": self.status,
            "reason": self.reason,
            "repeat": self.repeat,
            "warmup": self.warmup,
            "stats": None if self.stats is None else self.stats.as_dict(),
            "sim_time_s": self.sim_time,
            "real_time_factor": self.real_time_factor,
            "cpu_fraction": self.cpu_fraction,
            "info": _jsonable(self.info),
        }


@dataclass(frozen=True)
class Ratio:
    """Median of one case over the median of another.

    Attributes:
        name: Identifier.
        numerator: Case name on top.
        denominator: Case name below.
        meaning: What the ratio says, for the table.
    """

    name: str
    numerator: str
    denominator: str
    meaning: str

    def value(self, results: Mapping[str, CaseResult]) -> float | None:
        """The ratio of medians, ``None`` if either case did not run."""
        a, b = results.get(self.numerator), results.get(self.denominator)
        if a is None or b is None or a.stats is None or b.stats is None or b.stats.median <= 0:
            return None
        return a.stats.median / b.stats.median


@dataclass(frozen=True)
class Target:
    """A performance target and how to read it off the results.

    Attributes:
        name: Identifier.
        description: The target in words.
        metric: ``metric(results, ratios) -> value or None`` (None: not measured).
        op: ``"<="`` or ``">="``.
        threshold: The bound.
        unit: Unit of the value, for the table.
    """

    name: str
    description: str
    metric: Callable[[Mapping[str, CaseResult], Mapping[str, float | None]], float | None]
    op: Literal["<=", ">="]
    threshold: float
    unit: str = ""

    def check(
        self, results: Mapping[str, CaseResult], ratios: Mapping[str, float | None]
    ) -> tuple[float | None, bool | None]:
        """``(value, reached)``; ``(None, None)`` when not measured."""
        value = self.metric(results, ratios)
        if value is None or not math.isfinite(value):
            return None, None
        reached = value <= self.threshold if self.op == "<=" else value >= self.threshold
        return value, reached


def _median(name: str, scale: float = 1.0) -> Callable[..., float | None]:
    def metric(results: Mapping[str, CaseResult], ratios: Mapping[str, float | None]) -> Any:
        r = results.get(name)
        return None if r is None or r.stats is None else r.stats.median * scale

    return metric


def _rtf(name: str) -> Callable[..., float | None]:
    def metric(results: Mapping[str, CaseResult], ratios: Mapping[str, float | None]) -> Any:
        r = results.get(name)
        return None if r is None else r.real_time_factor

    return metric


def _ratio(name: str) -> Callable[..., float | None]:
    def metric(results: Mapping[str, CaseResult], ratios: Mapping[str, float | None]) -> Any:
        return ratios.get(name)

    return metric


#: Ratios between paired cases.
RATIOS: tuple[Ratio, ...] = (
    Ratio("ik.speedup", "ik.pink", "ik.placo", "pink+daqp time / PlaCo time (x faster)"),
    Ratio("sim.vs_mujoco", "sim.period", "sim.mujoco", "built-in / MuJoCo period (x slower)"),
    Ratio(
        "e2e.mujoco_vs_builtin",
        "e2e.walk_uneven_mujoco",
        "e2e.walk_uneven",
        "walk_uneven on the MuJoCo plant / on the built-in simulator, wall time (x slower)",
    ),
)

#: The speed targets.
TARGETS: tuple[Target, ...] = (
    Target(
        "walk_tick",
        "full walking control tick <= 100 us median",
        _median("control.walk_tick", 1e6),
        "<=",
        100.0,
        "us",
    ),
    Target("ik_speedup", "IK >= 4x faster than pink+daqp", _ratio("ik.speedup"), ">=", 4.0, "x"),
    Target(
        "walk_uneven_rtf",
        "walk_uneven >= 10x faster than real time",
        _rtf("e2e.walk_uneven"),
        ">=",
        10.0,
        "x",
    ),
    Target(
        "walk_flat_rtf",
        "walk_flat >= 10x faster than real time (a walk on flat ground)",
        _rtf("e2e.walk_flat"),
        ">=",
        10.0,
        "x",
    ),
    Target(
        "sim_vs_mujoco",
        "simulator period within 5x of MuJoCo (same sim time)",
        _ratio("sim.vs_mujoco"),
        "<=",
        5.0,
        "x",
    ),
)


@dataclass(frozen=True)
class BenchReport:
    """Everything one ``wbcomp bench`` session measured.

    Attributes:
        machine: :func:`~wbcomp.bench.machine.machine_info` at the start.
        results: One result per case, in report order.
        options: Session options (repeat, quick, only).
        load_after: Load average at the end (the machine may be shared).
    """

    machine: Mapping[str, Any]
    results: Sequence[CaseResult]
    options: Mapping[str, Any] = field(default_factory=dict)
    load_after: Sequence[float] | None = None

    @property
    def by_name(self) -> dict[str, CaseResult]:
        """Results keyed by case name."""
        return {r.name: r for r in self.results}

    def ratios(self) -> dict[str, float | None]:
        """Value of every :data:`RATIOS` entry (``None``: a side did not run)."""
        res = self.by_name
        return {r.name: r.value(res) for r in RATIOS}

    def targets(self) -> list[dict[str, Any]]:
        """Verdict of every :data:`TARGETS` entry."""
        res, rat = self.by_name, self.ratios()
        out = []
        for t in TARGETS:
            value, reached = t.check(res, rat)
            out.append(
                {
                    "name": t.name,
                    "description": t.description,
                    "value": value,
                    "unit": t.unit,
                    "op": t.op,
                    "threshold": t.threshold,
                    "reached": reached,
                }
            )
        return out

    @property
    def failed(self) -> list[str]:
        """Names of the cases that raised."""
        return [r.name for r in self.results if r.status == "error"]

    def as_dict(self) -> dict[str, Any]:
        """JSON-able dict (the ``--json`` file)."""
        ratios = self.ratios()
        return {
            "schema": "wbcomp.bench/1",
            "machine": _jsonable(self.machine),
            "load_average_after": None if self.load_after is None else list(self.load_after),
            "options": _jsonable(self.options),
            "cases": [r.as_dict() for r in self.results],
            "ratios": [
                {
                    "name": r.name,
                    "numerator": r.numerator,
                    "denominator": r.denominator,
                    "meaning": r.meaning,
                    "value": ratios[r.name],
                }
                for r in RATIOS
            ],
            "targets": self.targets(),
        }

    def write_json(self, path: str | Path) -> Path:
        """Write :meth:`as_dict` to ``path`` (parents created); returns the path."""
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(self.as_dict(), indent=2, allow_nan=False) + "\n")
        return p


def _jsonable(value: Any) -> Any:
    """Numpy scalars/arrays, tuples, paths and non-finite floats made JSON-safe."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if hasattr(value, "tolist"):
        return _jsonable(value.tolist())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, str | int | bool) or value is None:
        return value
    return str(value)


def _time(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


def format_table(report: BenchReport) -> str:
    """Plain-text table of the results, the ratios and the targets."""
    rows = [("case", "median", "p99", "n", "note")]
    for r in report.results:
        if r.ok and r.stats is not None:
            rtf = r.real_time_factor
            note = f"{rtf:.1f}x real time" if rtf is not None else ""
            if r.cpu_fraction is not None and r.cpu_fraction < CPU_WARNING:
                note = f"{note}  cpu {100 * r.cpu_fraction:.0f}% (contended)".strip()
            if r.info.get("warning"):
                note = f"{note}  WARNING: {r.info['warning']}".strip()
            rows.append((r.name, _time(r.stats.median), _time(r.stats.p99), str(r.repeat), note))
        else:
            rows.append((r.name, "-", "-", "0", f"{r.status}: {r.reason}"))
    widths = [max(len(row[i]) for row in rows) for i in range(4)]
    lines = []
    for k, row in enumerate(rows):
        cells = [row[0].ljust(widths[0])] + [row[i].rjust(widths[i]) for i in (1, 2, 3)]
        lines.append("  ".join([*cells, row[4]]).rstrip())
        if k == 0:
            lines.append("  ".join("-" * w for w in widths) + "  ----")
    lines.append("")
    ratios = report.ratios()
    for ratio in RATIOS:
        v = ratios[ratio.name]
        lines.append(f"{ratio.name}: {'n/a' if v is None else f'{v:.2f}'}  ({ratio.meaning})")
    lines.append("")
    for t in report.targets():
        verdict = {True: "REACHED", False: "MISSED", None: "not measured"}[t["reached"]]
        value = "-" if t["value"] is None else f"{t['value']:.3g} {t['unit']}".rstrip()
        lines.append(f"target {t['description']}: {value}  [{verdict}]")
    return "\n".join(lines)


def format_markdown(report: BenchReport) -> str:
    """The results as Markdown tables (cases, then targets), for ``docs/benchmarks.md``."""
    m = report.machine
    lines = [
        f"Machine: {m.get('cpu_model')}, {m.get('cpu_usable')} cores usable, "
        f"{m.get('platform')}, Python {m.get('python')}; load average "
        f"{m.get('load_average')} before, {report.load_after} after; {m.get('timestamp')}.",
        "",
        "| case | median | p99 | n | CPU/wall | note |",
        "|---|---:|---:|---:|---:|---|",
    ]
    for r in report.results:
        if r.ok and r.stats is not None:
            rtf = r.real_time_factor
            note = f"{rtf:.1f}x real time" if rtf is not None else ""
            if r.info.get("warning"):
                note = f"{note}; warning: {r.info['warning']}".lstrip("; ")
            cpu = "" if r.cpu_fraction is None else f"{100 * r.cpu_fraction:.0f}%"
            lines.append(
                f"| `{r.name}` | {_time(r.stats.median)} | {_time(r.stats.p99)} | {r.repeat} "
                f"| {cpu} | {note} |"
            )
        else:
            lines.append(f"| `{r.name}` | - | - | 0 | | {r.status}: {r.reason} |")
    lines += ["", "| target | measured | reached |", "|---|---:|---|"]
    for t in report.targets():
        value = "-" if t["value"] is None else f"{t['value']:.3g} {t['unit']}".rstrip()
        verdict = {True: "yes", False: "**no**", None: "not measured"}[t["reached"]]
        lines.append(f"| {t['description']} | {value} | {verdict} |")
    return "\n".join(lines)
