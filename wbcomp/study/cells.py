"""The cells of a study: every task times the crossed list axes times the random draws.

:func:`expand` lists the cells of a :class:`~wbcomp.study.config.LoadedStudy` (task, the
value of every axis, the task overrides they make, tuning or held-out part) in a fixed
order; :func:`resolve` turns a cell into the validated
:class:`~wbcomp.runner.task.TaskConfig` it runs. The random draws are deterministic per
study seed: each random axis has its own stream, seeded by the study seed and the axis
name, so adding an axis leaves the others' draws unchanged and raising ``draws`` keeps
the first draws (a grown study reuses the cells it already ran).
"""

from __future__ import annotations

import itertools
import math
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import ConfigError, WbcompError
from ..runner.task import TaskConfig, load_task
from .config import DRAW, AxisConfig, LoadedStudy, SplitConfig

__all__ = ["TUNING", "HELD_OUT", "Cell", "base_tasks", "draw_values", "expand", "resolve"]

TUNING = "tuning"
HELD_OUT = "held_out"


@dataclass(frozen=True)
class Cell:
    """One run of a study.

    Attributes:
        index: Position in the study's cell list.
        task: Task as named in the study file.
        labels: Axis name -> its value in this cell (the case name of a ``cases`` axis,
            the offset or factor of an ``offset``/``scale`` axis, ``None`` where ``when``
            leaves the axis out); ``draw`` -> the draw index when the study has draws.
        overrides: Dotted task key -> value the axes set (on top of the study's own
            ``overrides``).
        part: ``"tuning"`` or ``"held_out"`` with a ``split``, else ``""``.
    """

    index: int
    task: str
    labels: Mapping[str, Any]
    overrides: Mapping[str, Any]
    part: str = ""


def draw_values(axis: AxisConfig, name: str, n: int, seed: int) -> list[Any]:
    """The ``n`` random draws of a random axis (its own stream: ``seed`` and ``name``)."""
    u = np.random.default_rng([seed, zlib.crc32(name.encode())]).random(n)
    if axis.uniform is not None:
        lo, hi = axis.uniform
        return [float(lo + x * (hi - lo)) for x in u]
    if axis.log_uniform is not None:
        lo, hi = (math.log(b) for b in axis.log_uniform)
        return [float(math.exp(lo + x * (hi - lo))) for x in u]
    if axis.integers is not None:
        a, b = axis.integers
        return [min(b, a + math.floor(x * (b - a + 1))) for x in u]
    if axis.choice is not None:
        n_values = len(axis.choice)
        return [axis.choice[min(n_values - 1, math.floor(x * n_values))] for x in u]
    raise ValueError(f"axis {name!r} is not random")  # programming error


def _points(axis: AxisConfig) -> list[Any]:
    """The labels of a list axis."""
    if axis.cases is not None:
        return list(axis.cases)
    return list(getattr(axis, axis.kind))


def _lookup(data: Any, key: str) -> Any:
    node = data
    for part in key.split("."):
        if isinstance(node, Mapping) and part in node:
            node = node[part]
        elif (
            isinstance(node, list)
            and part.lstrip("-").isdigit()
            and -len(node) <= int(part) < len(node)
        ):
            node = node[int(part)]
        else:
            raise ConfigError(key, "the task has no value here to offset or scale")
    if isinstance(node, bool) or not isinstance(node, int | float):
        raise ConfigError(key, f"offset and scale need a number, the task has {node!r}")
    return node


def _tidy(x: float) -> float:
    """A float rounded to 12 digits (1.155 - 0.15 is 1.005, not 1.0050000000000001)."""
    return x if isinstance(x, int) else float(f"{x:.12g}")


def _axis_overrides(
    name: str, axis: AxisConfig, label: Any, base: Mapping[str, Any]
) -> dict[str, Any]:
    """Dotted task key -> value of one axis at one of its labels."""
    if axis.cases is not None:
        return dict(axis.cases[label])
    keys = axis.keys or (name,)
    if axis.offset is not None:
        return {k: _tidy(_lookup(base, k) + label) for k in keys}
    if axis.scale is not None:
        return {k: _tidy(_lookup(base, k) * label) for k in keys}
    return dict.fromkeys(keys, label)


def _part(split: SplitConfig, labels: Mapping[str, Any]) -> str:
    if not split.tuning:
        return ""
    inside = all(labels.get(name) in values for name, values in split.tuning.items())
    return TUNING if inside else HELD_OUT


def base_tasks(study: LoadedStudy) -> dict[str, dict[str, Any]]:
    """Task (as named in the study) -> its resolved dict with the study's ``overrides``.

    Raises:
        ConfigError, NameLookupError: A task or override that does not load.
    """
    out = {}
    for task in study.config.tasks:
        loaded = load_task(study.task_ref(task), study.config.overrides)
        out[task] = loaded.config.to_dict()
    return out


def expand(study: LoadedStudy, bases: Mapping[str, Mapping[str, Any]]) -> list[Cell]:
    """Every cell of ``study``: tasks x list axes (crossed) x random draws, in order.

    Args:
        study: The study.
        bases: :func:`base_tasks` of it (the values ``offset`` and ``scale`` act on).

    Raises:
        ConfigError: An ``offset``/``scale`` axis at a key where the task has no number.
    """
    cfg = study.config
    axes = cfg.axes
    listed = [name for name, axis in axes.items() if not axis.random]
    draws = {
        name: draw_values(axis, name, cfg.draws, cfg.seed)
        for name, axis in axes.items()
        if axis.random
    }
    indices: Sequence[int | None] = range(cfg.draws) if draws else [None]
    cells: list[Cell] = []
    for task in cfg.tasks:
        for combo in itertools.product(*(_points(axes[n]) for n in listed)):
            for d in indices:
                labels: dict[str, Any] = dict(zip(listed, combo, strict=True))
                if d is not None:
                    labels[DRAW] = d
                    labels.update({name: values[d] for name, values in draws.items()})
                overrides: dict[str, Any] = {}
                for name, axis in axes.items():
                    if all(labels.get(k) == v for k, v in axis.when.items()):
                        overrides.update(_axis_overrides(name, axis, labels[name], bases[task]))
                    else:
                        labels[name] = None
                part = _part(cfg.split, labels)
                cells.append(Cell(len(cells), task, labels, overrides, part))
    return cells


def resolve(cell: Cell, bases: Mapping[str, Mapping[str, Any]]) -> TaskConfig:
    """The validated task a cell runs.

    Raises:
        ConfigError: The cell's overrides give an invalid task (the message names the
            cell and the field).
    """
    try:
        return load_task(dict(bases[cell.task]), dict(cell.overrides)).config
    except WbcompError as exc:
        where = ", ".join(
            f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in cell.labels.items()
        )
        raise ConfigError(
            getattr(exc, "path", "<cell>"),
            getattr(exc, "rule", str(exc)),
            f"cell {cell.index} ({cell.task}: {where})",
        ) from None
