"""External actions on the robot for the paper's tests: a push and a hoist.

An action applies a force (and possibly a torque) at a point of one robot frame (by
default the ``torso`` frame role), as a function of time and of that point's motion.

:class:`Push`
    A force profile fixed in the world (constant or half-sine), e.g. a shove on the back.
:class:`Hoist`
    A spring-damper suspension hooked to the frame. Its anchor moves along a scripted,
    piecewise-linear height profile (keyframes) — lifting the robot, lowering it onto
    the ground or an obstacle — and releases at a given time. Vertically it is a rope
    (it can only pull up, unless ``rope: false``); laterally a soft spring-damper keeps
    the hook under the anchor; an angular spring-damper holds the frame's initial
    orientation like a lifting frame (set ``angular_stiffness: 0`` for a bare rope, and
    the robot then swings until its CoM hangs under the hook).
"""

from __future__ import annotations

import itertools
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np

from ..config import ConfigBase, NonNegative, Positive, fail
from ..exceptions import ConfigError

__all__ = [
    "Action",
    "ActionConfig",
    "Hoist",
    "HoistConfig",
    "Push",
    "PushConfig",
    "make_action",
]

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class PushConfig(ConfigBase):
    """A push: a world-fixed force profile applied at a point of a frame.

    Attributes:
        type: ``"push"``.
        name: Label used in logs (``gt/action/<name>/force``).
        frame: Frame role (``torso``, ``chest``...) or model frame name.
        offset: (3,) [m] application point in that frame.
        start: [s] when the push begins.
        duration: [s] how long it lasts.
        force: (3,) [N] peak force, world frame (e.g. ``[60, 0, 0]`` pushes forwards).
        profile: ``"constant"`` or ``"half_sine"`` (smooth rise and fall, same peak).
    """

    type: Literal["push"] = "push"
    name: str = "push"
    frame: str = "torso"
    offset: Vec3 = (0.0, 0.0, 0.0)
    start: Annotated[float, NonNegative] = 1.0
    duration: Annotated[float, Positive] = 0.1
    force: Vec3 = (50.0, 0.0, 0.0)
    profile: Literal["constant", "half_sine"] = "constant"


@dataclass(frozen=True)
class HoistConfig(ConfigBase):
    """A suspension that lifts or lowers the robot along a scripted height, then lets go.

    Attributes:
        type: ``"hoist"``.
        name: Label used in logs.
        frame: Frame role or model frame name the hook is attached to.
        offset: (3,) [m] hook point in that frame.
        keyframes: ``[[t, z], ...]`` ([s], [m]) anchor height profile, linear between
            keyframes and held before the first and after the last; times increasing.
        relative: Heights are offsets from the hook's height at t = 0 (else world z).
        release: [s] time the hoist lets go for good (``None``: never).
        stiffness: [N/m] vertical spring.
        damping: [N·s/m] vertical damper (relative to the anchor's velocity).
        lateral_stiffness: [N/m] horizontal spring pulling the hook under the anchor.
        lateral_damping: [N·s/m] horizontal damper.
        angular_stiffness: [N·m/rad] spring holding the frame's initial orientation.
        angular_damping: [N·m·s/rad] damper on the frame's angular velocity.
        rope: The vertical force can only pull up.
    """

    type: Literal["hoist"] = "hoist"
    name: str = "hoist"
    frame: str = "torso"
    offset: Vec3 = (0.0, 0.0, 0.0)
    keyframes: tuple[tuple[float, float], ...] = ((0.0, 0.0),)
    relative: bool = True
    release: Annotated[float, NonNegative] | None = None
    stiffness: Annotated[float, Positive] = 5.0e4
    damping: Annotated[float, NonNegative] = 3.0e3
    lateral_stiffness: Annotated[float, NonNegative] = 5.0e3
    lateral_damping: Annotated[float, NonNegative] = 1.0e3
    angular_stiffness: Annotated[float, NonNegative] = 2.0e3
    angular_damping: Annotated[float, NonNegative] = 2.0e2
    rope: bool = True

    def _validate(self, path: str) -> None:
        if not self.keyframes:
            fail(f"{path}.keyframes" if path else "keyframes", "needs at least one [t, z]")
        times = [k[0] for k in self.keyframes]
        if any(b <= a for a, b in itertools.pairwise(times)):
            fail(f"{path}.keyframes" if path else "keyframes", "times must increase strictly")


ActionConfig = PushConfig | HoistConfig


class Action(ABC):
    """An external force on the robot.

    Attributes:
        name: Label for logs.
        frame: Model frame name the action is attached to.
        offset: (3,) [m] application point in that frame.
    """

    name: str
    frame: str
    offset: np.ndarray

    def reset(self, position: np.ndarray, rotation: np.ndarray) -> None:  # noqa: B027
        """Called at t = 0 with the application point and the frame orientation."""

    @abstractmethod
    def active(self, t: float) -> bool:
        """Whether the action may apply a force at time ``t`` [s]."""

    @abstractmethod
    def wrench(
        self,
        t: float,
        position: np.ndarray,
        rotation: np.ndarray,
        velocity: np.ndarray,
        angular_velocity: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Force at the application point and pure torque, both world frame.

        Args:
            t: Time [s].
            position: (3,) [m] application point, world.
            rotation: (3, 3) ``R_world_frame``.
            velocity: (3,) [m/s] of the application point, world.
            angular_velocity: (3,) [rad/s] of the frame, world.

        Returns:
            ``(force (3,) [N], torque (3,) [N·m])``.
        """


class Push(Action):
    """Force profile fixed in the world (see :class:`PushConfig`)."""

    def __init__(self, config: PushConfig, frame: str) -> None:
        self.config = config
        self.name = config.name
        self.frame = frame
        self.offset = np.array(config.offset, dtype=float)
        self._force = np.array(config.force, dtype=float)
        self._t0 = config.start
        self._t1 = config.start + config.duration
        self._zero = np.zeros(3)

    def active(self, t: float) -> bool:
        """Whether ``t`` lies in the push window."""
        return self._t0 <= t < self._t1

    def wrench(
        self,
        t: float,
        position: np.ndarray,
        rotation: np.ndarray,
        velocity: np.ndarray,
        angular_velocity: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """The push force at time ``t`` (zero torque)."""
        if not self.active(t):
            return self._zero, self._zero
        if self.config.profile == "half_sine":
            scale = np.sin(np.pi * (t - self._t0) / self.config.duration)
            return scale * self._force, self._zero
        return self._force, self._zero


class Hoist(Action):
    """Spring-damper suspension along a scripted height profile (see :class:`HoistConfig`)."""

    def __init__(self, config: HoistConfig, frame: str) -> None:
        self.config = config
        self.name = config.name
        self.frame = frame
        self.offset = np.array(config.offset, dtype=float)
        self._times = np.array([k[0] for k in config.keyframes], dtype=float)
        self._heights = np.array([k[1] for k in config.keyframes], dtype=float)
        self._z0 = 0.0
        self._anchor_xy = np.zeros(2)
        self._rotation0 = np.eye(3)
        self._release = np.inf if config.release is None else config.release
        self._zero = np.zeros(3)

    def reset(self, position: np.ndarray, rotation: np.ndarray) -> None:
        """Hang the anchor above the hook's initial position."""
        self._z0 = float(position[2]) if self.config.relative else 0.0
        self._anchor_xy = np.array(position[:2], dtype=float)
        self._rotation0 = np.array(rotation, dtype=float)

    def anchor(self, t: float) -> tuple[float, float]:
        """Anchor height [m] and vertical speed [m/s] at time ``t``."""
        times, heights = self._times, self._heights
        z = float(np.interp(t, times, heights)) + self._z0
        k = int(np.searchsorted(times, t, side="right"))
        if 0 < k < times.size:
            rate = (heights[k] - heights[k - 1]) / (times[k] - times[k - 1])
        else:
            rate = 0.0
        return z, float(rate)

    def active(self, t: float) -> bool:
        """Whether the hoist still holds the robot."""
        return t < self._release

    def wrench(
        self,
        t: float,
        position: np.ndarray,
        rotation: np.ndarray,
        velocity: np.ndarray,
        angular_velocity: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Suspension force at the hook and the optional orientation-holding torque."""
        if not self.active(t):
            return self._zero, self._zero
        c = self.config
        z_anchor, vz_anchor = self.anchor(t)
        fz = c.stiffness * (z_anchor - position[2]) - c.damping * (velocity[2] - vz_anchor)
        if c.rope and fz < 0.0:
            fz = 0.0
        fx = (
            c.lateral_stiffness * (self._anchor_xy[0] - position[0])
            - c.lateral_damping * velocity[0]
        )
        fy = (
            c.lateral_stiffness * (self._anchor_xy[1] - position[1])
            - c.lateral_damping * velocity[1]
        )
        force = np.array([fx, fy, fz])
        if c.angular_stiffness == 0.0 and c.angular_damping == 0.0:
            return force, self._zero
        # Rotation error R0 Rᵀ as a (small-angle) rotation vector, world frame.
        err = self._rotation0 @ rotation.T
        rotvec = 0.5 * np.array(
            [err[2, 1] - err[1, 2], err[0, 2] - err[2, 0], err[1, 0] - err[0, 1]]
        )
        torque = c.angular_stiffness * rotvec - c.angular_damping * angular_velocity
        return force, torque


def make_action(config: ActionConfig, frame: str) -> Action:
    """Build the runtime action for ``config`` attached to model frame ``frame``."""
    if isinstance(config, PushConfig):
        return Push(config, frame)
    if isinstance(config, HoistConfig):
        return Hoist(config, frame)
    raise ConfigError("actions", f"unknown action config {type(config).__name__}")
