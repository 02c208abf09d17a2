"""Controllers for the runner: the context a factory gets and the registry by name.

A controller (:class:`~wbcomp.interfaces.Controller`) turns each
:class:`~wbcomp.interfaces.Observation` into a :class:`~wbcomp.interfaces.Command`
(actuated joint positions, ``robot.joint_names`` order, plus optional info to log). It
never sees ground truth. Task files name the controller and give it a configuration dict::

    controller:
      name: hold
      config: {oscillation: {joints: [l_elbow_pitch], amplitude: 0.2, frequency: 1.0}}

**Adding a controller.** Write a factory ``factory(robot, dt, config, context)`` returning
an object with ``reset(obs)``, ``step(obs) -> Command`` and ``metrics() -> dict`` (a class
whose ``__init__`` has that signature is a factory). Validate ``config`` with your
configuration dataclass (``MyConfig.from_dict(config, path=context.config_path)``, see
:mod:`wbcomp.config`) so a bad field names its dotted path in the task file. Then
make the name known, one of three ways:

1. ``register_controller("walking", WalkingController)`` in code that runs before the
   task (e.g. a demo script, or a test);
2. a line ``"walking": "wbcomp.walking.controller:WalkingController"`` in
   :data:`BUILTIN_CONTROLLERS` (imported lazily, only when a task asks for it);
3. no registration: ``name: "my_package.my_module:MyController"`` in the task file.

**Composing controllers.** A controller can own others: build them with
``context.make_controller(name, config)`` (same robot, period and context, with the
configuration path extended for error messages), call their ``reset``/``step`` and
combine the commands, e.g. a fall-protection controller that runs ``walking`` until it
detects a fall, or that adds arm compliance offsets to the inner command. Prefix the
inner controller's info keys (``"walking/dcm"``) to keep them apart in the log.
"""

from __future__ import annotations

import importlib
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..exceptions import ConfigError, NameLookupError
from ..interfaces import Controller

__all__ = [
    "BUILTIN_CONTROLLERS",
    "ControllerContext",
    "ControllerFactory",
    "available_controllers",
    "controller_factory",
    "make_controller",
    "register_controller",
]


@dataclass(frozen=True)
class ControllerContext:
    """What a controller factory may know besides the robot and the control period.

    Attributes:
        robot: The robot model (kinematics only; the simulator has its own data).
        dt: [s] control period.
        task_name: Name of the task being run.
        duration: [s] simulated duration of the task.
        seed: Task seed.
        q_init: (nq,) configuration the task starts the robot in (what an operator
            knows at start-up: the posture and where the robot stands; never updated).
        config_path: Dotted path of the controller's configuration in the task file,
            for error messages (``controller.config``).
        rng: Random generator seeded from the task seed, for controllers that need one.
    """

    robot: Any
    dt: float
    task_name: str = ""
    duration: float = 0.0
    seed: int = 0
    q_init: np.ndarray = field(default_factory=lambda: np.zeros(0))
    config_path: str = "controller.config"
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))

    def make_controller(
        self, name: str, config: Mapping[str, Any] | None = None, path: str | None = None
    ) -> Controller:
        """Build another (inner) controller with the same robot, period and context.

        Args:
            name: Registered name or ``"module:attribute"``.
            config: Its configuration dict.
            path: Dotted path of ``config`` for messages (default: ``<config_path>.<name>``).
        """
        sub = replace(self, config_path=path or f"{self.config_path}.{name}")
        return make_controller(name, self.robot, self.dt, dict(config or {}), sub)


#: ``factory(robot, dt, config, context) -> Controller``.
ControllerFactory = Callable[[Any, float, dict[str, Any], ControllerContext], Controller]

#: Controllers importable by name without registering them first: name -> "module:attr".
BUILTIN_CONTROLLERS: dict[str, str] = {
    "arm_compliance": "wbcomp.falling.controllers:ArmComplianceController",
    "fall_protection": "wbcomp.falling.controllers:FallProtectionController",
    "hold": "wbcomp.runner.hold:HoldController",
    "walking": "wbcomp.walking.controller:WalkingController",
}

_REGISTRY: dict[str, ControllerFactory] = {}


def register_controller(name: str, factory: ControllerFactory, *, replace: bool = False) -> None:
    """Make ``factory`` available to task files as controller ``name``.

    Args:
        name: Controller name used in task files.
        factory: ``factory(robot, dt, config, context) -> Controller``.
        replace: Allow replacing an already registered factory.

    Raises:
        ConfigError: ``name`` is already registered (and ``replace`` is false).
    """
    if not name or ":" in name:
        raise ConfigError("controller.name", f"invalid controller name {name!r}")
    if name in _REGISTRY and not replace and _REGISTRY[name] is not factory:
        raise ConfigError("controller.name", f"controller {name!r} is already registered")
    _REGISTRY[name] = factory


def available_controllers() -> tuple[str, ...]:
    """Names of the registered and built-in controllers."""
    return tuple(sorted(set(_REGISTRY) | set(BUILTIN_CONTROLLERS)))


def _import(target: str, name: str) -> ControllerFactory:
    module_name, _, attr = target.partition(":")
    try:
        module = importlib.import_module(module_name)
        factory = getattr(module, attr)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(
            "controller.name", f"cannot import {target!r} for {name!r}: {exc}"
        ) from None
    if not callable(factory):
        raise ConfigError("controller.name", f"{target!r} is not callable")
    return typing.cast(ControllerFactory, factory)


def controller_factory(name: str) -> ControllerFactory:
    """The factory of controller ``name`` (registered, built-in or ``module:attr``).

    Raises:
        NameLookupError: Unknown name.
        ConfigError: A ``module:attr`` that cannot be imported.
    """
    if name in _REGISTRY:
        return _REGISTRY[name]
    if name in BUILTIN_CONTROLLERS:
        factory = _import(BUILTIN_CONTROLLERS[name], name)
        _REGISTRY[name] = factory
        return factory
    if ":" in name:
        return _import(name, name)
    raise NameLookupError("controller", name, available_controllers())


def make_controller(
    name: str,
    robot: Any,
    dt: float,
    config: Mapping[str, Any] | None = None,
    context: ControllerContext | None = None,
) -> Controller:
    """Build controller ``name`` for ``robot`` at control period ``dt`` [s].

    Raises:
        NameLookupError: Unknown controller name.
        ConfigError: Invalid configuration, or the factory did not return a controller.
    """
    factory = controller_factory(name)
    ctx = context if context is not None else ControllerContext(robot=robot, dt=dt)
    controller = factory(robot, dt, dict(config or {}), ctx)
    for method in ("reset", "step", "metrics"):
        if not callable(getattr(controller, method, None)):
            raise ConfigError(
                "controller.name", f"{name!r} built an object without a {method}() method"
            )
    return controller
