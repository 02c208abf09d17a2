"""The plant a task runs on: the one factory from a task's ``sim.backend`` to a Backend."""

from __future__ import annotations

from typing import Any

from ..interfaces import Backend

__all__ = ["make_backend"]


def make_backend(robot: Any, cfg: Any) -> Backend:
    """The plant of a task: ``cfg.sim.backend`` built with the task's terrain, actions, sensors.

    Args:
        robot: The loaded robot.
        cfg: The task (:class:`~wbcomp.runner.task.TaskConfig`: ``sim``, ``terrain``,
            ``actions``, ``sensors``, ``seed``).

    Returns:
        A :class:`~wbcomp.sim.ContactSimulator` (``builtin``) or a
        :class:`~wbcomp.sim.mujoco.MujocoBackend` (``mujoco``, imports MuJoCo).
    """
    args = (robot, cfg.sim, cfg.terrain, cfg.actions, cfg.sensors, cfg.seed)
    if cfg.sim.backend == "mujoco":
        from ..sim.mujoco.backend import MujocoBackend

        return MujocoBackend(*args)
    from ..sim.simulator import ContactSimulator

    return ContactSimulator(*args)
