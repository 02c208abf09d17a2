"""The plant a task runs on: the one factory from a task's ``sim.backend`` to a Backend."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..interfaces import Backend

__all__ = ["build_backend", "make_backend"]


def build_backend(
    robot: Any, sim: Any, terrain: Any, actions: Sequence[Any], sensors: Any, seed: int
) -> Backend:
    """The plant ``sim.backend`` names, built with this terrain, actions and sensors.

    Args:
        robot: The loaded robot.
        sim: The plant settings (:class:`~wbcomp.sim.simulator.SimConfig`).
        terrain: The terrain (:class:`~wbcomp.sim.terrain.TerrainConfig`).
        actions: Pushes and hoists.
        sensors: Sensor faults (:class:`~wbcomp.sim.sensors.SensorsConfig`).
        seed: Seed of the sensor noise.

    Returns:
        A :class:`~wbcomp.sim.ContactSimulator` (``builtin``) or a
        :class:`~wbcomp.sim.mujoco.MujocoBackend` (``mujoco``, imports MuJoCo).
    """
    args = (robot, sim, terrain, actions, sensors, seed)
    if sim.backend == "mujoco":
        from ..sim.mujoco.backend import MujocoBackend

        return MujocoBackend(*args)
    from ..sim.simulator import ContactSimulator

    return ContactSimulator(*args)


def make_backend(robot: Any, cfg: Any) -> Backend:
    """The plant of a task: ``cfg.sim.backend`` built with the task's terrain, actions, sensors.

    Args:
        robot: The loaded robot.
        cfg: The task (:class:`~wbcomp.runner.task.TaskConfig`: ``sim``, ``terrain``,
            ``actions``, ``sensors``, ``seed``).

    Returns:
        The plant (:func:`build_backend`).
    """
    return build_backend(robot, cfg.sim, cfg.terrain, cfg.actions, cfg.sensors, cfg.seed)
