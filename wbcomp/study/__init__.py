"""Studies: a task over a grid of overrides and a plant ensemble, run on Dask.

* :mod:`wbcomp.study.config`: the study file (:class:`StudyConfig`, :func:`load_study`);
* :mod:`wbcomp.study.cells`: its cells (:func:`~wbcomp.study.cells.expand`), deterministic
  per seed;
* :mod:`wbcomp.study.cache`: the on-disk store of cell results, keyed by resolved task;
* :mod:`wbcomp.study.plan`: cells, resolved tasks, keys, what is left to run;
* :mod:`wbcomp.study.execute`: the cells on a Dask cluster (``LocalCluster`` or a scheduler);
* :mod:`wbcomp.study.estimate`: the expected wall time, from measured costs;
* :mod:`wbcomp.study.summary`: the results table and its markdown summary;
* :mod:`wbcomp.study.plots`: success heat maps;
* :mod:`wbcomp.study.run`: all of it (:func:`run_study`, CLI ``wbcomp study FILE``).

The names are imported lazily, so that a Dask worker unpickling
:func:`~wbcomp.study.execute.run_cell` does not import pandas or the plotting.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from .config import AxisConfig, LoadedStudy, StudyConfig, load_study
    from .run import StudyOutcome, run_study

_EXPORTS = {
    "AxisConfig": "config",
    "LoadedStudy": "config",
    "StudyConfig": "config",
    "load_study": "config",
    "StudyOutcome": "run",
    "run_study": "run",
}

__all__ = ["AxisConfig", "LoadedStudy", "StudyConfig", "StudyOutcome", "load_study", "run_study"]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'wbcomp.study' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
