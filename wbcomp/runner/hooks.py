"""What a run calls besides its controller: extra metrics and extra output files.

Both registries live apart from :mod:`wbcomp.runner.run` so that a controller family can
register its metrics (the falling metrics of :mod:`wbcomp.falling.metrics`) without
importing the simulator the runner drives.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from .run import RunResult

__all__ = [
    "METRICS_HOOKS",
    "OUTPUT_WRITERS",
    "MetricsHook",
    "OutputWriter",
    "register_metrics_hook",
    "register_output_writer",
]

#: ``writer(folder, result)`` writes extra files into the (temporary) output folder.
OutputWriter = Callable[[Path, "RunResult"], None]

#: ``hook(result) -> dict`` computes extra metrics after the run (it may read the ground
#: truth in ``result.log``: metrics judge a run, controllers never see them).
MetricsHook = Callable[["RunResult"], dict[str, Any]]

#: Writers every run with an output folder calls, by name.
OUTPUT_WRITERS: dict[str, OutputWriter] = {}

#: Hooks every run merges into its metrics, by name.
METRICS_HOOKS: dict[str, MetricsHook] = {}


def register_output_writer(name: str, writer: OutputWriter) -> None:
    """Have every run with an output folder also call ``writer(folder, result)``."""
    OUTPUT_WRITERS[name] = writer


def register_metrics_hook(name: str, hook: MetricsHook) -> None:
    """Have every run merge ``hook(result)`` into its metrics (before outputs are written).

    A hook returns an empty dict for runs it does not apply to. Used by controller
    families whose metrics need the ground truth, e.g. the falling metrics of
    :mod:`wbcomp.falling.metrics`.
    """
    METRICS_HOOKS[name] = hook
