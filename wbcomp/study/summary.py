"""A study's results: one table (pandas) and its markdown summary.

:func:`build_table` gives one row per cell: the cell index, task, part (tuning or held
out), the value of every axis, the verdict ``ok`` (the run neither fell nor failed, or
met the study's ``ok_when`` bounds),
``fallen``, the error (type and message) of a failing cell, the study's metrics, the
cell's wall and CPU time and its cache key. :func:`write_table` writes it as Parquet
(pyarrow), or CSV where pyarrow is missing. :func:`summary_markdown` gives the success
rate overall, per part, per value of every axis (a random axis in quartile bins of its
draws), per backend, the metrics' spread and the worst cells.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from ..exceptions import ConfigError
from .cells import HELD_OUT, TUNING
from .config import DRAW, StudyConfig
from .plan import StudyPlan

__all__ = [
    "build_table",
    "format_cell",
    "groups",
    "markdown_table",
    "metric_value",
    "rate",
    "read_table",
    "summary_markdown",
    "verdict",
    "write_table",
]

#: Axis reported per backend first, when the study varies it.
BACKEND = "sim.backend"
#: Timing columns of the table (wall and CPU time of the cell [s]).
TIMES = ("cell_time_s", "cpu_time_s")
#: Number of worst cells listed.
WORST = 10


def metric_value(metrics: Mapping[str, Any] | None, name: str) -> Any:
    """The metric ``name`` (a dotted name reaches into mappings); ``None`` if absent."""
    if metrics is None:
        return None
    if name in metrics:
        return metrics[name]
    node: Any = metrics
    for part in name.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _scalar(x: Any) -> Any:
    """Lists and mappings as JSON text (a table cell holds one value)."""
    return json.dumps(x) if isinstance(x, list | tuple | dict) else x


def _column(values: list[Any]) -> pd.Series:
    """A column of one type: numbers as floats, anything else as text (``None`` kept)."""
    present = [v for v in values if v is not None]
    if all(isinstance(v, int | float) and not isinstance(v, bool) for v in present):
        return pd.Series([math.nan if v is None else float(v) for v in values], dtype=float)
    if all(isinstance(v, bool) for v in present):
        return pd.Series(values, dtype="boolean")
    return pd.Series([None if v is None else str(_scalar(v)) for v in values], dtype=object)


def verdict(metrics: Mapping[str, Any] | None, ok_when: Mapping[str, float]) -> bool:
    """A cell's ``ok`` from its metrics: not fallen, or every ``ok_when`` metric in bounds."""
    if not metrics:
        return False
    if not ok_when:
        return metric_value(metrics, "fallen") is False
    values = [metric_value(metrics, name) for name in ok_when]
    return all(
        isinstance(v, int | float) and v <= bound
        for v, bound in zip(values, ok_when.values(), strict=True)
    )


def build_table(plan: StudyPlan, records: Mapping[str, Mapping[str, Any] | None]) -> pd.DataFrame:
    """One row per cell of ``plan`` with the record stored under its key."""
    cfg = plan.study.config
    names = list(cfg.axes) + ([DRAW] if cfg.draws else [])
    cols: dict[str, list[Any]] = {"cell": [], "task": [], "part": []}
    cols.update({n: [] for n in names})
    extra = ("ok", "fallen", "error_type", "error", *cfg.metrics, *TIMES, "key")
    cols.update({n: [] for n in extra})
    for cell, key in zip(plan.cells, plan.keys, strict=True):
        record = records.get(key) or {}
        metrics = record.get("metrics")
        error = record.get("error") or (None if metrics else {"type": "Missing", "message": ""})
        fallen = bool(metric_value(metrics, "fallen")) if metrics else None
        row = {"cell": cell.index, "task": cell.task, "part": cell.part or None}
        row.update({n: cell.labels.get(n) for n in names})
        row.update(ok=error is None and verdict(metrics, cfg.ok_when), fallen=fallen)
        row.update(error_type=error and error["type"], error=error and error["message"])
        row.update({m: _scalar(metric_value(metrics, m)) for m in cfg.metrics})
        row.update({t: record.get(t) for t in TIMES}, key=key)
        for name, value in row.items():
            cols[name].append(value)
    table = pd.DataFrame({name: _column(values) for name, values in cols.items()})
    table["ok"] = table["ok"].astype(bool)
    table["cell"] = table["cell"].astype(int)
    return table


def write_table(table: pd.DataFrame, stem: str | Path) -> Path:
    """Write ``<stem>.parquet`` (pyarrow), or ``<stem>.csv`` without it; return the file."""
    stem = Path(stem)
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        path = stem.with_suffix(".csv")
        table.to_csv(path, index=False)
        return path
    path = stem.with_suffix(".parquet")
    table.to_parquet(path, index=False)
    return path


def read_table(folder: str | Path) -> pd.DataFrame:
    """The results table a study wrote into ``folder`` (Parquet, else CSV).

    Raises:
        ConfigError: ``folder`` holds no results table.
    """
    for name in ("results.parquet", "results.csv"):
        path = Path(folder) / name
        if path.is_file():
            return pd.read_parquet(path) if path.suffix == ".parquet" else pd.read_csv(path)
    raise ConfigError("baseline", f"no results.parquet or results.csv in {folder}")


def rate(ok: pd.Series) -> str:
    """The share of ``True`` in ``ok`` as ``k/n (p %)`` (``-`` when empty)."""
    n = len(ok)
    return f"{int(ok.sum())}/{n} ({100 * ok.mean():.1f} %)" if n else "-"


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> list[str]:
    """The lines of a markdown table, and a blank line after it."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return [*lines, ""]


def format_cell(x: Any) -> str:
    """A table cell: ``-`` for a missing value, a float to 4 significant digits."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.4g}" if isinstance(x, float) else str(x)


def groups(table: pd.DataFrame, name: str, random: bool) -> tuple[pd.Series, list[str]]:
    """Group labels of axis ``name`` and their order.

    The axis' values in the order of the cells, or the quartile bins of a random axis in
    ascending order.
    """
    column = table[name]
    if random and column.nunique() > 4:
        bins = pd.qcut(column, 4, duplicates="drop")
        labels = [str(b) for b in bins.cat.categories]
        return bins.astype(str).where(column.notna(), "-"), [*labels, "-"]
    keys = column.map(format_cell)
    return keys, list(pd.unique(keys))


def _by_axis(table: pd.DataFrame, name: str, random: bool, parts: bool) -> list[str]:
    keys, labels = groups(table, name, random)
    header = [name, "all"] + (["tuning", "held out"] if parts else [])
    rows = []
    for label in labels:
        sel = table[keys == label]
        if not len(sel):
            continue
        row = [label, rate(sel["ok"])]
        if parts:
            row += [rate(sel["ok"][sel["part"] == p]) for p in (TUNING, HELD_OUT)]
        rows.append(row)
    return [f"### per {name}", "", *markdown_table(header, rows)]


def _worst(table: pd.DataFrame, cfg: StudyConfig) -> list[str]:
    names = list(cfg.axes) + ([DRAW] if cfg.draws else [])
    tilt = "max_torso_tilt_deg" if "max_torso_tilt_deg" in table else None
    order = table.assign(_k=-table[tilt].fillna(math.inf) if tilt else 0)
    order = order.sort_values(["ok", "_k", "cell"]).head(WORST)
    header = ["cell", "task", *names, "ok", "error", *cfg.metrics]
    rows = [
        [
            r["cell"],
            r["task"],
            *(format_cell(r[n]) for n in names),
            "yes" if r["ok"] else "**no**",
            format_cell(r["error_type"]),
            *(format_cell(r[m]) for m in cfg.metrics),
        ]
        for _, r in order.iterrows()
    ]
    return [f"## worst {len(rows)} cells", "", *markdown_table(header, rows)]


def summary_markdown(table: pd.DataFrame, cfg: StudyConfig, name: str = "study") -> str:
    """The markdown summary of a study's table (module docstring)."""
    parts = table["part"].notna().any()
    errors = int(table["error_type"].notna().sum())
    lines = [f"# Study `{name}`", ""]
    lines += [cfg.description, ""] if cfg.description else []
    rule = ", ".join(f"{k} <= {v:g}" for k, v in cfg.ok_when.items()) or "not fallen"
    lines += [f"Success ({rule}, no error): **{rate(table['ok'])}**; failing runs: {errors}."]
    if parts:
        for p, text in ((TUNING, "tuning part"), (HELD_OUT, "held-out part")):
            lines.append(f"- {text}: {rate(table['ok'][table['part'] == p])}")
    lines += ["", "## success rate", ""]
    if len(cfg.tasks) > 1:
        lines += _by_axis(table, "task", False, parts)
    axes = cfg.axes
    order = sorted(axes, key=lambda n: n != BACKEND)
    for axis_name in order:
        lines += _by_axis(table, axis_name, axes[axis_name].random, parts)
    numeric = [m for m in cfg.metrics if pd.api.types.is_float_dtype(table[m])]
    if numeric:
        rows = [
            [
                m,
                format_cell(table[m].median()),
                format_cell(table[m].quantile(0.9)),
                format_cell(table[m].max()),
            ]
            for m in numeric
        ]
        lines += ["## metrics", "", *markdown_table(["metric", "median", "90 %", "max"], rows)]
    lines += _worst(table, cfg)
    return "\n".join(lines)
