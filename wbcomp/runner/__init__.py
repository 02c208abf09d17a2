"""Scenario runner: task files, controllers by name, metrics and logs.

* :func:`run_task` runs a task (file, shipped name, dict) and returns a :class:`RunResult`;
* controllers plug in by name: :func:`register_controller`, :class:`Controller`,
  :class:`Command`, :class:`ControllerContext` (see :mod:`wbcomp.runner.controller` for
  how to add and compose controllers);
* :mod:`wbcomp.config` is the shared dict -> dataclass validator used by every
  configuration of wbcomp;
* :mod:`wbcomp.runner.task` holds the task file schema (:class:`TaskConfig`);
* :mod:`wbcomp.runner.safety`: the safety layer every command passes through
  (:class:`SafetyConfig`, the task file's ``safety`` section);
* :mod:`wbcomp.runner.faults`: the sensor-fault campaign (:func:`run_fault_campaign`,
  ``wbcomp faults``).

The names are imported lazily, so that ``wbcomp.config`` can be imported by the
simulator's configuration modules without pulling in the simulator itself.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover
    from .controller import (
        BUILTIN_CONTROLLERS,
        ControllerContext,
        ControllerFactory,
        available_controllers,
        make_controller,
        register_controller,
    )
    from .faults import FaultCampaign, FaultCase, FaultResult, run_fault_campaign, standard_faults
    from .hold import HoldConfig, HoldController
    from .hooks import register_metrics_hook, register_output_writer
    from .log import RunLog, save_npz
    from .run import (
        RunObserver,
        RunResult,
        run_task,
        write_outputs,
    )
    from .safety import FAULT_KINDS, SafetyConfig, SafetyLayer
    from .task import (
        ControllerSpec,
        InitialState,
        MetricsConfig,
        TaskConfig,
        apply_overrides,
        available_tasks,
        load_task,
    )

_EXPORTS = {
    "BUILTIN_CONTROLLERS": "controller",
    "ControllerContext": "controller",
    "ControllerFactory": "controller",
    "available_controllers": "controller",
    "make_controller": "controller",
    "register_controller": "controller",
    "FaultCampaign": "faults",
    "FaultCase": "faults",
    "FaultResult": "faults",
    "run_fault_campaign": "faults",
    "standard_faults": "faults",
    "FAULT_KINDS": "safety",
    "SafetyConfig": "safety",
    "SafetyLayer": "safety",
    "HoldConfig": "hold",
    "HoldController": "hold",
    "RunLog": "log",
    "save_npz": "log",
    "RunObserver": "run",
    "RunResult": "run",
    "register_metrics_hook": "hooks",
    "register_output_writer": "hooks",
    "run_task": "run",
    "write_outputs": "run",
    "ControllerSpec": "task",
    "InitialState": "task",
    "MetricsConfig": "task",
    "TaskConfig": "task",
    "apply_overrides": "task",
    "available_tasks": "task",
    "load_task": "task",
}

__all__ = [
    "BUILTIN_CONTROLLERS",
    "FAULT_KINDS",
    "ControllerContext",
    "ControllerFactory",
    "ControllerSpec",
    "FaultCampaign",
    "FaultCase",
    "FaultResult",
    "HoldConfig",
    "HoldController",
    "InitialState",
    "MetricsConfig",
    "RunLog",
    "RunObserver",
    "RunResult",
    "SafetyConfig",
    "SafetyLayer",
    "TaskConfig",
    "apply_overrides",
    "available_controllers",
    "available_tasks",
    "load_task",
    "make_controller",
    "register_controller",
    "register_metrics_hook",
    "register_output_writer",
    "run_fault_campaign",
    "run_task",
    "save_npz",
    "standard_faults",
    "write_outputs",
]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'wbcomp.runner' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
