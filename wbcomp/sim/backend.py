"""The simulator interface controllers and the runner are written against.

Upkie-style: :meth:`Backend.reset` puts the robot in a configuration and returns the
first :class:`~wbcomp.sim.observation.Observation`; :meth:`Backend.step` applies one joint
position command for one control period and returns the next observation. Ground truth
is asked for separately with :meth:`Backend.ground_truth`, so a controller handed only
observations cannot cheat. The built-in implementation is
:class:`wbcomp.sim.ContactSimulator`, :class:`wbcomp.sim.mujoco.MujocoBackend` runs
MuJoCo; another physics engine plugs in by subclassing.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from .observation import GroundTruth, Observation


class Backend(ABC):
    """A position-controlled humanoid that can be reset and stepped.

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
