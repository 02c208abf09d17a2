"""Two runs of one study side by side: the success rates before and after a change.

Two output folders of the same study file (e.g. the default controller and one with a
``--set`` switch, or two versions of the code) hold the same cells: the same grid, the
same random draws, the same parts. :func:`compare_markdown` pairs their tables by cell
index and gives, for each, the success rate overall, per part (tuning or held out), per
backend, per value of every axis (a random axis in quartile bins) and the cells that one
of the two holds and the other loses.

Library use::

    before = pd.read_parquet("runs/before/results.parquet")
    after = pd.read_parquet("runs/after/results.parquet")
    print(compare_markdown(before, after, load_study("studies/robustness.yaml").config))
"""

from __future__ import annotations

from collections.abc import Sequence

import pandas as pd

from ..exceptions import ConfigError
from .cells import HELD_OUT, TUNING
from .config import StudyConfig
from .summary import BACKEND, groups, markdown_table, rate

__all__ = ["compare_markdown"]


def _paired(before: pd.DataFrame, after: pd.DataFrame) -> pd.DataFrame:
    """The cells of both tables, one row per cell: the axes and ``ok_0``, ``ok_1``."""
    if len(before) != len(after) or set(before["cell"]) != set(after["cell"]):
        raise ConfigError("baseline", f"its {len(before)} cells and these {len(after)} differ")
    merged = before.merge(after[["cell", "ok"]], on="cell", suffixes=("_0", "_1"))
    return merged.sort_values("cell").reset_index(drop=True)


def _rates(sel: pd.DataFrame, parts: bool) -> list[str]:
    row = [rate(sel["ok_0"]), rate(sel["ok_1"])]
    if parts:
        for p in (TUNING, HELD_OUT):
            part = sel[sel["part"] == p]
            row += [rate(part["ok_0"]), rate(part["ok_1"])]
    return row


def _header(first: str, labels: Sequence[str], parts: bool) -> list[str]:
    b, a = labels
    head = [first, b, a]
    split = [f"{b}, tuning", f"{a}, tuning", f"{b}, held out", f"{a}, held out"]
    return head + split if parts else head


def _by_axis(paired: pd.DataFrame, name: str, random: bool, labels: Sequence[str]) -> list[str]:
    parts = bool(paired["part"].notna().any())
    keys, order = groups(paired, name, random)
    rows = [[g, *_rates(paired[keys == g], parts)] for g in order if (keys == g).any()]
    return [f"### per {name}", "", *markdown_table(_header(name, labels, parts), rows)]


def compare_markdown(
    before: pd.DataFrame,
    after: pd.DataFrame,
    cfg: StudyConfig,
    labels: Sequence[str] = ("before", "after"),
) -> str:
    """Success rates of two tables of the study ``cfg`` side by side (module docstring).

    Args:
        before: Results table of the first run (:func:`~wbcomp.study.summary.build_table`).
        after: Results table of the second run, the same cells.
        cfg: The study both ran.
        labels: Column names of the two runs.

    Raises:
        ConfigError: The tables do not hold the same cells.
    """
    paired = _paired(before, after)
    parts = bool(paired["part"].notna().any())
    overall = [["all cells", *_rates(paired, parts)]]
    lines = ["## success rate", "", *markdown_table(_header("", labels, parts), overall)]
    axes = sorted(cfg.axes, key=lambda n: n != BACKEND)
    for name in axes:
        lines += _by_axis(paired, name, cfg.axes[name].random, labels)
    lost = int((paired["ok_0"] & ~paired["ok_1"]).sum())
    gained = int((~paired["ok_0"] & paired["ok_1"]).sum())
    lines += [f"Cells {labels[1]} holds and {labels[0]} loses: {gained}; the reverse: {lost}."]
    return "\n".join(lines)
