"""What a controller and a plant exchange: the interfaces a real robot can implement too.

This module imports numpy only (no simulator, no numba, no Pinocchio), so a controller
written against it runs on hardware as well as in simulation.

* :class:`Observation` is everything the robot's sensors give at one control tick: time,
  joint encoders, the two ankle force/torque sensors and the torso IMU. A controller
  receives it and nothing else.
* :class:`GroundTruth` (base pose and twist, centre of mass, contact forces by body,
  penetration, joint torques) is what only a simulator knows, kept separate for metrics,
  logs and plots.
* :class:`Command` is what a controller sends back: actuated joint positions.
* :class:`Controller` is the protocol a controller implements (``reset``, ``step``,
  ``metrics``).
* :class:`Backend` is the plant a runner steps: the built-in simulator, MuJoCo, a robot.

All arrays inside observations and ground truth are read-only copies: holding on to an
observation is safe, the plant never changes it afterwards.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = [
    "Backend",
    "Command",
    "Controller",
    "GroundTruth",
    "ImuReading",
    "Observation",
    "Wrench",
    "frozen_array",
]


def frozen_array(x: np.ndarray) -> np.ndarray:
    """Read-only float copy of ``x``."""
    out = np.array(x, dtype=float)
    out.flags.writeable = False
    return out


@dataclass(frozen=True, slots=True)
class Wrench:
    """A force and a torque, expressed in a named frame.

    Attributes:
        force: (3,) [N].
        torque: (3,) [N·m], about the frame origin.
    """

    force: np.ndarray
    torque: np.ndarray


@dataclass(frozen=True, slots=True)
class ImuReading:
    """One IMU sample (the ``imu`` frame at the torso centre).

    Attributes:
        orientation: (3, 3) rotation ``R_world_imu`` (columns: imu axes in world).
        angular_velocity: (3,) [rad/s] of the imu frame, expressed in the imu frame.
        linear_acceleration: (3,) [m/s²] specific force in the imu frame: the proper
            acceleration minus gravity, so a robot at rest reads +9.81 along world up.
    """

    orientation: np.ndarray
    angular_velocity: np.ndarray
    linear_acceleration: np.ndarray


@dataclass(frozen=True, slots=True)
class Observation:
    """Everything the robot's sensors give at one control tick.

    Attributes:
        t: Time [s].
        q_joints: (n_joints,) [rad] encoder positions, in ``robot.joint_names`` order.
        v_joints: (n_joints,) [rad/s] encoder velocities.
        ft: ``{"l_ft": Wrench, "r_ft": Wrench}``: the wrench the foot (and the ground
            below it) exerts on the robot above the sensor, in the sensor's own frame
            (standing: ``force[2]`` ≈ +m·g/2 on each foot).
        imu: The torso IMU reading.
    """

    t: float
    q_joints: np.ndarray
    v_joints: np.ndarray
    ft: Mapping[str, Wrench]
    imu: ImuReading


@dataclass(frozen=True, slots=True)
class GroundTruth:
    """The simulator's true state at one control tick (never shown to controllers).

    Attributes:
        t: Time [s].
        q: (nq,) configuration ``[xyz, quat(x, y, z, w), joints]``.
        v: (nv,) velocity (base twist in the base frame, then joint rates).
        base_position: (3,) [m] world position of the floating base.
        base_orientation: (3, 3) ``R_world_base``.
        base_linear_velocity: (3,) [m/s] of the base origin, world frame.
        base_angular_velocity: (3,) [rad/s] world frame.
        com: (3,) [m] centre of mass, world frame.
        com_velocity: (3,) [m/s].
        momentum: (6,) centroidal momentum ``[linear [kg·m/s], angular about the CoM
            [kg·m²/s]]``, world axes.
        torso_orientation: (3, 3) ``R_world_torso``.
        contact_forces: Contact body name -> (3,) [N] total contact force on it, world:
            the mean over the last control period (its impulse / dt), so that a peak does
            not depend on the plant's integration step.
        contact_cops: Contact body name -> (3,) [m] normal-force-weighted mean contact
            point (NaN when the body carries no force).
        penetration: Largest penetration into the terrain [m]: of any contact point, and
            of the terrain through any sole plate (its rectangle's face).
        penetration_by_body: Contact body name -> largest penetration [m] (for a sole,
            also the deepest terrain corner or edge through its plate).
        joint_torques: (n_joints,) [N·m] actuator torques of the last substep (inverse
            dynamics of the motion actually simulated).
        frames: Frame role (``l_sole``, ``l_hand``, ``torso``...) -> (3,) [m] position.
        action_forces: Action name -> (3,) [N] force the push/hoist applies now, world.
    """

    t: float
    q: np.ndarray
    v: np.ndarray
    base_position: np.ndarray
    base_orientation: np.ndarray
    base_linear_velocity: np.ndarray
    base_angular_velocity: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    momentum: np.ndarray
    torso_orientation: np.ndarray
    contact_forces: Mapping[str, np.ndarray]
    contact_cops: Mapping[str, np.ndarray]
    penetration: float
    penetration_by_body: Mapping[str, float]
    joint_torques: np.ndarray
    frames: Mapping[str, np.ndarray]
    action_forces: Mapping[str, np.ndarray]


@dataclass(frozen=True)
class Command:
    """What a controller sends to the robot for the next control period.

    Attributes:
        q: (n_joints,) [rad] actuated joint position command, ``robot.joint_names`` order.
        info: Values to log each tick as ``ctrl/<key>`` (floats or fixed-shape arrays),
            e.g. desired forces, compliance offsets, estimator states.
    """

    q: np.ndarray
    info: Mapping[str, Any] = field(default_factory=dict)


@runtime_checkable
class Controller(Protocol):
    """A controller a runner can drive: one :class:`Command` per :class:`Observation`."""

    def reset(self, obs: Observation) -> None:
        """Start from the first observation (t = 0)."""

    def step(self, obs: Observation) -> Command:
        """Command for the period starting at ``obs.t``."""

    def metrics(self) -> dict[str, Any]:
        """Controller metrics merged into ``metrics.json`` (may be empty)."""


class Backend(ABC):
    """A position-controlled humanoid that can be reset and stepped (simulated or real).

    Upkie-style: :meth:`reset` puts the robot in a configuration and returns the first
    :class:`Observation`; :meth:`step` applies one joint position command for one control
    period and returns the next observation. Ground truth is asked for separately with
    :meth:`ground_truth`, so a controller handed only observations cannot cheat. The
    built-in implementation is :class:`wbcomp.sim.ContactSimulator`,
    :class:`wbcomp.sim.mujoco.MujocoBackend` runs MuJoCo; another physics engine plugs in
    by subclassing.

    Attributes:
        dt: Control period [s]: simulated time advanced by one :meth:`step`.
        robot: The robot (``wbcomp.Robot``) being simulated.
        terrain: The terrain (``wbcomp.sim.Terrain``), for viewers.
        sensors: The sensor and fault model (``wbcomp.sim.SensorModel``).
    """

    dt: float
    robot: Any
    terrain: Any
    sensors: Any

    @abstractmethod
    def reset(self, q: np.ndarray, v: np.ndarray | None = None) -> Observation:
        """Put the robot in configuration ``q`` (velocity ``v``, default zero) at t = 0.

        Args:
            q: (nq,) configuration ``[xyz, quat(x, y, z, w), joints]``.
            v: (nv,) velocity, or ``None`` for rest.

        Returns:
            The observation at t = 0.
        """

    @abstractmethod
    def step(self, q_cmd: np.ndarray) -> Observation:
        """Command actuated joint positions ``q_cmd`` (n_joints,) [rad] for one period.

        Returns:
            The observation at the end of the period.
        """

    @abstractmethod
    def ground_truth(self) -> GroundTruth:
        """The true state at the time of the last observation."""

    @property
    @abstractmethod
    def t(self) -> float:
        """Simulated time [s]."""

    @property
    @abstractmethod
    def body_names(self) -> tuple[str, ...]:
        """Contact body names, in the order of the per-body outputs of the ground truth."""

    @property
    @abstractmethod
    def saturated(self) -> np.ndarray:
        """(n_joints,) bool: joints whose torque limit was reached since the last reset."""

    @abstractmethod
    def contact_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-point contact data: ``(points (n, 3) [m], forces (n, 3) [N], depth (n,) [m])``.

        World frame, points stacked body after body (``robot.contact_bodies`` order).
        """
