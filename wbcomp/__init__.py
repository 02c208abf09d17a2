"""wbcomp: whole-body compliance control for position-controlled humanoid robots.

Implements the viscoelastic-model compliance control of Li et al. (ankle compliance for
walking on uneven terrain, arm joint compliance for falling protection) on Pinocchio
kinematics, a PlaCo inverse-kinematics layer and a built-in contact simulator.

The top level holds what a control-stack user needs: the robot, the compliance core and
its gains, the inverse kinematics, the backends and the interfaces between plant and
controller, the controllers, :func:`run_task` and the configuration base. Everything
else is imported from its sub-package (``wbcomp.walking``, ``wbcomp.falling``,
``wbcomp.runner``, ...). The names are imported lazily: ``import wbcomp`` alone pulls in
neither Pinocchio, PlaCo nor the simulator.
"""

from __future__ import annotations

import importlib
from typing import Any

from ._version import __version__ as __version__
from .exceptions import ConfigError as ConfigError
from .exceptions import WbcompError as WbcompError

#: Public name -> ``"sub_module"`` or ``"sub_module:attribute"`` that defines it.
_EXPORTS: dict[str, str] = {
    # robot model and kinematics
    "Robot": "robot",
    "load_robot": "robot",
    # compliance core (paper Sec. II, Eqs. 1-17) and its gains
    "COMPLIANCE_PRESETS": "control:PRESETS",
    "ComplianceAxisConfig": "control",
    "ComplianceController": "control",
    "Gains": "control",
    "ViscoelasticModel": "control",
    "lqr_gains": "control",
    # inverse kinematics
    "IKConfig": "ik",
    "IKTargets": "ik",
    "WholeBodyIK": "ik",
    # plant <-> controller interfaces and the built-in backend
    "Backend": "interfaces",
    "Command": "interfaces",
    "Controller": "interfaces",
    "Observation": "interfaces",
    "ContactSimulator": "sim",
    "SimConfig": "sim",
    # controllers (paper Sec. III and IV)
    "FallProtectionController": "falling.controllers",
    "WalkingController": "walking.controller",
    "WalkingControllerConfig": "walking.controller",
    # tasks and configuration
    "ConfigBase": "config",
    "TaskConfig": "runner.task",
    "register_controller": "runner.controller",
    "run_task": "runner.run",
}

__all__ = sorted(["ConfigError", "WbcompError", "__version__", *_EXPORTS])


def __getattr__(name: str) -> Any:
    """Import the sub-module that defines ``name`` on first access (PEP 562)."""
    target = _EXPORTS.get(name)
    if target is None:
        raise AttributeError(f"module 'wbcomp' has no attribute {name!r}")
    module_name, _, attr = target.partition(":")
    value = getattr(importlib.import_module(f".{module_name}", __name__), attr or name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
