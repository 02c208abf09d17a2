"""A study's plan: its cells, the task each resolves to, their keys and which are done.

:func:`plan_study` expands and validates every cell before anything runs (an invalid
cell is a one-line :class:`~wbcomp.exceptions.ConfigError` naming the cell and the
field), keys each resolved task (:func:`~wbcomp.study.cache.cell_key`) and looks the keys
up in the cache. Cells that resolve to the same task share one key and one run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..exceptions import ConfigError
from ..runner.task import TaskConfig
from .cache import ResultCache, cell_key
from .cells import Cell, base_tasks, expand, resolve
from .config import DRAW, LoadedStudy

__all__ = ["StudyPlan", "plan_study"]


@dataclass(frozen=True)
class StudyPlan:
    """The cells of a study and their state.

    Attributes:
        study: The study.
        cells: The cells (after ``where``).
        tasks: The resolved task of each cell.
        keys: The cache key of each cell.
        cached: Keys already in the cache when planned.
    """

    study: LoadedStudy
    cells: tuple[Cell, ...]
    tasks: tuple[TaskConfig, ...]
    keys: tuple[str, ...]
    cached: frozenset[str]

    @property
    def todo(self) -> list[tuple[str, dict[str, Any]]]:
        """``(key, resolved task dict)`` of every distinct cell not yet in the cache."""
        out: dict[str, dict[str, Any]] = {}
        for key, task in zip(self.keys, self.tasks, strict=True):
            if key not in self.cached and key not in out:
                out[key] = task.to_dict()
        return list(out.items())


def _check_where(study: LoadedStudy, where: Mapping[str, Any]) -> None:
    axes = study.config.axes
    for name in where:
        if name != DRAW and name not in axes:
            raise ConfigError(f"--where {name}", f"unknown axis; axes: {', '.join(axes)}")


def plan_study(
    study: LoadedStudy, cache: ResultCache, where: Mapping[str, Any] | None = None
) -> StudyPlan:
    """Expand, resolve and key every cell of ``study`` and look them up in ``cache``.

    Args:
        study: The study.
        cache: The result store.
        where: Axis name -> value: keep only the cells where every listed axis has it.

    Raises:
        ConfigError, NameLookupError: A task, an override or a cell that does not
            validate (nothing runs then), or an unknown axis in ``where``.
    """
    where = dict(where or {})
    _check_where(study, where)
    bases = base_tasks(study)
    cells = [c for c in expand(study, bases) if all(c.labels.get(k) == v for k, v in where.items())]
    tasks = tuple(resolve(c, bases) for c in cells)
    keys = tuple(cell_key(t) for t in tasks)
    cached = frozenset(k for k in set(keys) if k in cache)
    return StudyPlan(study, tuple(cells), tasks, keys, cached)
