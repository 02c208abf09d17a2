"""The ``hold`` controller: keep a posture, optionally with a sinusoidal joint motion.

The trivial controller that makes the runner usable before any balance controller
exists: it commands the initial posture of the task (or ``robot.q_stand``) with optional
joint overrides and, for tests such as the ``drop`` task, a sine on chosen joints::

    controller:
      name: hold
      config:
        posture: initial            # or "stand"
        joints: {l_elbow_pitch: -0.5}
        oscillation: {joints: [l_shoulder_pitch, r_shoulder_pitch], amplitude: 0.2,
                      frequency: 1.0, phase_step: 3.14159}
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np

from ..config import ConfigBase, NonNegative, Positive
from ..exceptions import ConfigError, NameLookupError
from ..interfaces import Command, Observation
from .controller import ControllerContext

__all__ = ["HoldConfig", "HoldController", "OscillationConfig"]


@dataclass(frozen=True)
class OscillationConfig(ConfigBase):
    """Sinusoidal motion added to the held posture.

    Joint ``k`` of the list moves by ``amplitude·(sin(2π f (t − start) + k·phase_step) −
    sin(k·phase_step))``, which starts at zero.

    Attributes:
        joints: Joints (names or joint roles) that move (empty: all actuated joints).
        amplitude: [rad] amplitude of the sine.
        frequency: [Hz] frequency of the sine.
        phase_step: [rad] phase added from one listed joint to the next.
        start: [s] time the motion starts (the sine starts at zero).
    """

    joints: tuple[str, ...] = ()
    amplitude: Annotated[float, NonNegative] = 0.0
    frequency: Annotated[float, Positive] = 1.0
    phase_step: float = 0.0
    start: Annotated[float, NonNegative] = 0.0


@dataclass(frozen=True)
class HoldConfig(ConfigBase):
    """Configuration of the ``hold`` controller.

    Attributes:
        posture: ``"initial"`` (the task's initial joint angles) or ``"stand"``
            (``robot.q_stand``).
        joints: [rad] joint angles overriding the posture (joint names or joint roles).
        oscillation: Optional sine on some joints.
    """

    posture: Literal["initial", "stand"] = "initial"
    joints: dict[str, float] = field(default_factory=dict)
    oscillation: OscillationConfig = field(default_factory=OscillationConfig)


class HoldController:
    """Hold a posture (see :class:`HoldConfig`); a controller factory.

    Args:
        robot: The robot.
        dt: [s] control period.
        config: Configuration dict (:class:`HoldConfig` fields).
        context: Runner context (initial configuration, config path).
    """

    def __init__(
        self, robot: Any, dt: float, config: dict[str, Any], context: ControllerContext
    ) -> None:
        path = context.config_path
        cfg = HoldConfig.from_dict(config, path=path)
        self.config = cfg
        self.dt = dt
        if cfg.posture == "initial" and np.size(context.q_init) == robot.nq:
            posture = np.array(context.q_init[7:], dtype=float)
        else:
            posture = np.array(robot.q_stand[7:], dtype=float)
        names = list(robot.joint_names)

        def index(name: str, sub: str) -> int:
            try:
                return int(robot.joint_index(name))  # a joint or a joint role
            except NameLookupError as exc:
                raise ConfigError(sub, str(exc)) from None

        for name, value in cfg.joints.items():
            posture[index(name, f"{path}.joints.{name}")] = value
        self.posture = posture
        osc = cfg.oscillation
        chosen = osc.joints or tuple(names)
        self._idx = np.array([index(j, f"{path}.oscillation.joints") for j in chosen], dtype=int)
        self._phase = osc.phase_step * np.arange(self._idx.size)
        self._sin0 = np.sin(self._phase)
        self._omega = 2.0 * np.pi * osc.frequency
        self._amp = osc.amplitude
        self._start = osc.start

    def reset(self, obs: Observation) -> None:
        """Nothing to initialise."""

    def step(self, obs: Observation) -> Command:
        """The posture (plus the sine) at the end of the coming period."""
        q = self.posture.copy()
        t = obs.t + self.dt - self._start
        if self._amp > 0.0 and t > 0.0:
            q[self._idx] += self._amp * (np.sin(self._omega * t + self._phase) - self._sin0)
        return Command(q=q)

    def metrics(self) -> dict[str, Any]:
        """No metrics."""
        return {}
