"""The MuJoCo plant: the robot written as an MJCF model and simulated by MuJoCo.

:class:`MujocoBackend` is a :class:`~wbcomp.interfaces.Backend` beside the built-in
:class:`~wbcomp.sim.ContactSimulator` (a task chooses it with ``sim.backend: mujoco``);
:func:`mjcf_from_robot` writes the model. Importing this package imports neither MuJoCo
nor the backend module (the simulator's configuration imports :class:`MujocoConfig`
from here); constructing a backend imports MuJoCo.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .config import MujocoConfig

if TYPE_CHECKING:
    from .backend import MujocoBackend
    from .model import joint_inertia, mjcf_from_robot, servo_gains

__all__ = ["MujocoBackend", "MujocoConfig", "joint_inertia", "mjcf_from_robot", "servo_gains"]

_LAZY = {
    "MujocoBackend": "backend",
    "joint_inertia": "model",
    "mjcf_from_robot": "model",
    "servo_gains": "model",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
