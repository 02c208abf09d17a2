"""Studies: a task over a grid of overrides and a plant ensemble, run on Dask.

* :mod:`wbcomp.study.config`: the study file (:class:`StudyConfig`, :func:`load_study`);
* :mod:`wbcomp.study.cells`: its cells (:func:`expand`), deterministic per seed;
* :mod:`wbcomp.study.cache`: the on-disk store of cell results, keyed by resolved task;
* :mod:`wbcomp.study.plan`: cells, resolved tasks, keys, what is left to run;
* :mod:`wbcomp.study.execute`: the cells on a Dask cluster (``LocalCluster`` or a scheduler);
* :mod:`wbcomp.study.estimate`: the expected wall time, from measured costs;
* :mod:`wbcomp.study.summary`: the results table and its markdown summary;
* :mod:`wbcomp.study.plots`: success heat maps;
* :mod:`wbcomp.study.run`: all of it (:func:`run_study`, CLI ``wbcomp study FILE``).
"""

from __future__ import annotations

from .config import AxisConfig, LoadedStudy, StudyConfig, load_study
from .run import StudyOutcome, run_study

__all__ = ["AxisConfig", "LoadedStudy", "StudyConfig", "StudyOutcome", "load_study", "run_study"]
