"""Heat maps of a study's success rate over two list axes, one panel per backend.

:func:`write_heatmap` draws, for each value of the ``by`` axis (e.g. ``sim.backend``), the
share of ``ok`` cells over ``y`` (e.g. the box height) by ``x`` (e.g. the box position),
pooled over every other axis; each square is labelled ``ok/n``.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

from .config import HeatmapConfig

__all__ = ["success_grid", "write_heatmap"]


def success_grid(table: pd.DataFrame, x: str, y: str) -> tuple[list, list, np.ndarray, np.ndarray]:
    """``(x values, y values, ok counts (ny, nx), cell counts (ny, nx))`` of ``table``."""
    xs = sorted(table[x].dropna().unique(), key=_key)
    ys = sorted(table[y].dropna().unique(), key=_key)
    ok = np.zeros((len(ys), len(xs)), dtype=int)
    n = np.zeros_like(ok)
    for (vy, vx), group in table.groupby([y, x], dropna=True):
        i, j = ys.index(vy), xs.index(vx)
        ok[i, j] = int(group["ok"].sum())
        n[i, j] = len(group)
    return xs, ys, ok, n


def _key(v: object) -> tuple[int, float | str]:
    return (0, float(v)) if isinstance(v, int | float | np.number) else (1, str(v))


def write_heatmap(
    table: pd.DataFrame,
    config: HeatmapConfig,
    path: str | Path,
    labels: Mapping[str, str] | None = None,
) -> Path:
    """Draw the heat map(s) of ``config`` into ``path`` (PNG) and return it.

    Args:
        table: The study's table (:func:`~wbcomp.study.summary.build_table`).
        config: Which axes.
        path: The PNG file.
        labels: Axis name -> its label on the plot (default: the name).
    """
    labels = dict(labels or {})
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = [(None, table)]
    if config.by is not None:
        panels = [(v, g) for v, g in table.groupby(config.by, dropna=True, sort=True)]
    fig, axes = plt.subplots(
        1, len(panels), figsize=(4.5 * len(panels) + 1, 4), squeeze=False, layout="constrained"
    )
    image = None
    for ax, (value, group) in zip(axes[0], panels, strict=True):
        xs, ys, ok, n = success_grid(group, config.x, config.y)
        rate = np.where(n > 0, ok / np.maximum(n, 1), np.nan)
        image = ax.imshow(rate, origin="lower", vmin=0, vmax=1, cmap="RdYlGn", aspect="auto")
        for i in range(len(ys)):
            for j in range(len(xs)):
                if n[i, j]:
                    ax.text(j, i, f"{ok[i, j]}/{n[i, j]}", ha="center", va="center", fontsize=8)
        ax.set_xticks(range(len(xs)), [f"{v:g}" if _key(v)[0] == 0 else v for v in xs])
        ax.set_yticks(range(len(ys)), [f"{v:g}" if _key(v)[0] == 0 else v for v in ys])
        ax.set_xlabel(labels.get(config.x, config.x))
        ax.set_ylabel(labels.get(config.y, config.y))
        ax.set_title("success" if value is None else f"{config.by} = {value}")
    if image is not None:
        fig.colorbar(image, ax=axes[0].tolist(), label="success rate")
    out = Path(path)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
