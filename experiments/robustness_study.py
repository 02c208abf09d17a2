"""The walking requirement across plants, from the table of ``studies/robustness.yaml``.

``wbcomp study studies/robustness.yaml -o DIR`` writes ``DIR/results.parquet`` (one row per
cell: its box height and position, the backend, the plant draw, the verdict ``ok``). This
module tabulates the share of ok cells per backend and box height, over all cells, the
tuning part and the held-out part, against the requirement: ≥ 99 % at every height up to
2.5 cm, ≥ 95 % up to 4 cm. With ``--baseline DIR0`` (the same study run on another
controller) each rate is given as ``before → after`` over the cells both folders hold.
A second table counts the cells each plant draw loses, per backend, beside the draw's plant
(its random axes): the plants a controller does not hold, one row each.

Command line::

    python -m experiments.robustness_study DIR [--baseline DIR0]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from wbcomp.study.summary import format_cell, markdown_table, read_table

__all__ = [
    "HEIGHT",
    "draw_table",
    "draws_to_markdown",
    "height_table",
    "required_rate",
    "to_markdown",
]

#: The grid axis of the box height [m].
HEIGHT = "terrain.boxes.0.height"
#: The cell keys two runs of one study are paired by.
CELL = ["cell"]


def required_rate(height: float) -> float:
    """The share of ok cells the robustness requirement asks at a box ``height`` [m]."""
    return 0.99 if height <= 0.025 + 1e-9 else 0.95


def _rate(ok: pd.Series) -> float | None:
    return float(ok.mean()) if len(ok) else None


def _count(rate: float | None, cells: int) -> str:
    return "-" if rate is None or pd.isna(rate) else f"{round(rate * cells)}/{cells}"


def height_table(after: pd.DataFrame, before: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per (backend, height, part): cells, ok rate after (and before), required rate.

    Args:
        after: A study table (``read_table``).
        before: The same study's table on another controller; only the cells both hold are
            counted then.
    """
    if before is not None:
        after = after.merge(before[[*CELL, "ok"]], on=CELL, suffixes=("", "_before"))
    rows = []
    parts = {"all": after, **{str(p): g for p, g in after.groupby("part")}}
    for part, group in parts.items():
        for backend in ["all", *sorted(after["sim.backend"].unique())]:
            sel = group if backend == "all" else group[group["sim.backend"] == backend]
            for height, cells in sel.groupby(HEIGHT, sort=True):
                rows.append(
                    {
                        "backend": backend,
                        "part": part,
                        "height_m": float(height),
                        "cells": len(cells),
                        "ok": _rate(cells["ok"]),
                        "ok_before": _rate(cells["ok_before"]) if before is not None else None,
                        "required": required_rate(float(height)),
                    }
                )
    return pd.DataFrame(rows)


def to_markdown(table: pd.DataFrame) -> str:
    """The table of :func:`height_table` in Markdown: ok cells per height (one column each)."""
    heights = sorted(table["height_m"].unique())
    paired = table["ok_before"].notna().any()
    header = ["backend", "part", *(f"{100 * h:g} cm" for h in heights)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for (backend, part), rows in table.groupby(["backend", "part"], sort=False):
        by_height = rows.set_index("height_m")
        cells = []
        for h in heights:
            if h not in by_height.index:
                cells.append("-")
                continue
            r = by_height.loc[h]
            n = int(r["cells"])
            text = _count(r["ok"], n)
            if paired:
                text = f"{_count(r['ok_before'], n)} → {text}"
            if r["ok"] < r["required"]:
                text = f"**{text}**"
            cells.append(text)
        lines.append("| " + " | ".join([backend, part, *cells]) + " |")
    required = ", ".join(f"{100 * h:g} cm ≥ {100 * required_rate(h):.0f} %" for h in heights)
    return "\n".join([*lines, "", f"Required: {required}; bold: below it."])


def draw_table(table: pd.DataFrame, axes: list[str] | None = None) -> pd.DataFrame:
    """One row per (backend, draw): cells, lost cells, and the draw's value of each axis.

    Args:
        table: A study table (``read_table``) with a ``draw`` column.
        axes: Columns to show per draw (its plant); default: every column whose value is
            the same in all the draw's cells of a backend and differs between draws.
    """
    keys = ["sim.backend", "draw"]
    groups = table.groupby(keys, sort=True)
    if axes is None:
        skip = {*keys, "cell", "part", "ok", "key"}
        constant = groups.nunique(dropna=False).max() <= 1
        varies = table.groupby("sim.backend").nunique(dropna=False).max() > 1
        axes = [c for c in table.columns if c not in skip and constant.get(c) and varies.get(c)]
    out = groups.agg(cells=("ok", "size"), lost=("ok", lambda ok: int((~ok.astype(bool)).sum())))
    return out.join(groups[axes].first()).reset_index()


def draws_to_markdown(draws: pd.DataFrame) -> str:
    """The table of :func:`draw_table` in Markdown, most lost cells first."""
    rows = draws.sort_values(["lost", "sim.backend", "draw"], ascending=[False, True, True])
    cells = [[format_cell(v) for v in row] for row in rows.itertuples(index=False)]
    return "\n".join(markdown_table(list(rows.columns), cells)).rstrip("\n")


def main() -> None:  # pragma: no cover - command line
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="output folder of the study")
    parser.add_argument("--baseline", type=Path, help="the same study on another controller")
    args = parser.parse_args()
    before = read_table(args.baseline) if args.baseline else None
    table = read_table(args.folder)
    print(to_markdown(height_table(table, before)))
    print()
    print(draws_to_markdown(draw_table(table)))


if __name__ == "__main__":  # pragma: no cover
    main()
