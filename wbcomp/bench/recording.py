"""A recorded closed-loop run (observations and commands) to replay in benchmarks.

The walking-tick case times the controller alone and the simulator cases time the
simulator alone; both need realistic inputs, so :func:`record_task` first runs a task
(``walk_flat``) through :func:`wbcomp.runner.run_task` and keeps what crossed the
controller/simulator boundary at every tick. Replaying is exact: the controller (rebuilt
with :func:`make_controller`) gets the same observations and so returns the same commands,
and the simulator (rebuilt with :func:`make_simulator`, same initial state) gets the same
commands and so goes through the same states; the cases check it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .registry import Unavailable

__all__ = ["Recording", "make_controller", "make_simulator", "record_task"]


@dataclass(frozen=True, eq=False)
class Recording:
    """What crossed the controller/simulator boundary during a run.

    Attributes:
        task: The :class:`~wbcomp.runner.task.LoadedTask` that ran (after overrides).
        q0: (nq,) initial configuration.
        v0: (nv,) initial velocity.
        observations: Observation handed to ``controller.step`` at tick k, k = 0..n-1.
        commands: (n, n_joints) [rad] command returned at tick k.
        q: (n, nq) true configuration at tick k (when observation k was taken).
        v: (n, nv) true velocity at tick k.
        contacts: (n,) number of contact points touching the terrain at tick k.
        metrics: The run's metrics (``fallen``, wall time...).
    """

    task: Any
    q0: np.ndarray
    v0: np.ndarray
    observations: tuple[Any, ...]
    commands: np.ndarray
    q: np.ndarray
    v: np.ndarray
    contacts: np.ndarray
    metrics: dict[str, Any]

    @property
    def n_ticks(self) -> int:
        """Number of recorded control ticks."""
        return len(self.observations)

    @property
    def fallen(self) -> bool:
        """Whether the recorded run ended fallen (runner metric ``fallen``)."""
        return bool(self.metrics.get("fallen", False))

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return float(self.task.config.sim.dt)


def _require_task(name: str) -> None:
    try:
        from ..runner import available_tasks
    except ImportError as exc:
        raise Unavailable(f"wbcomp.runner is not available: {exc}") from exc
    if name not in available_tasks():
        raise Unavailable(f"task {name!r} is not shipped yet (tasks/{name}.yaml)")


def record_task(
    robot: Any,
    task: str = "walk_flat",
    duration: float | None = None,
    overrides: Sequence[str] = (),
) -> Recording:
    """Run ``task`` once and record observations, commands and contact counts.

    Args:
        robot: The loaded robot (shared with the caller).
        task: Shipped task name.
        duration: Simulated time [s] (``None``: the task's own).
        overrides: Extra ``dotted.key=value`` task overrides.

    Raises:
        Unavailable: The runner or the task (or its controller) is not available.
    """
    _require_task(task)
    from ..exceptions import ConfigError, NameLookupError
    from ..runner import RunObserver, run_task

    obs_list: list[Any] = []
    cmds: list[np.ndarray] = []
    qs: list[np.ndarray] = []
    vs: list[np.ndarray] = []
    contacts: list[int] = []
    start: dict[str, Any] = {}

    class _Recorder(RunObserver):
        def start(self, sim: Any, loaded: Any) -> None:
            start["sim"], start["task"] = sim, loaded
            start["q0"], start["v0"] = sim.q, sim.v

        def tick(self, k: int, obs: Any, gt: Any, command: Any) -> None:
            obs_list.append(obs)
            cmds.append(np.array(command.q, dtype=float))
            qs.append(np.array(gt.q))
            vs.append(np.array(gt.v))
            depth = start["sim"].contact_state()[2]
            contacts.append(int(np.count_nonzero(depth > 0.0)))

    extra = list(overrides)
    if duration is not None:
        extra.append(f"duration={duration!r}")
    try:
        result = run_task(task, overrides=extra, observers=[_Recorder()], robot=robot)
    except (NameLookupError, ConfigError) as exc:
        raise Unavailable(f"task {task!r} cannot run yet: {exc}") from exc
    return Recording(
        task=start["task"],
        q0=start["q0"],
        v0=start["v0"],
        observations=tuple(obs_list),
        commands=np.array(cmds),
        q=np.array(qs),
        v=np.array(vs),
        contacts=np.array(contacts),
        metrics=dict(result.metrics),
    )


def make_controller(recording: Recording, robot: Any) -> Any:
    """A fresh controller built like :func:`~wbcomp.runner.run_task` built the recorded one."""
    from ..runner.controller import ControllerContext
    from ..runner.controller import make_controller as build

    cfg = recording.task.config
    q_init = recording.q0.copy()
    q_init.setflags(write=False)
    context = ControllerContext(
        robot=robot,
        dt=cfg.sim.dt,
        task_name=recording.task.name,
        duration=cfg.duration,
        seed=cfg.seed,
        q_init=q_init,
        config_path="controller.config",
        rng=np.random.default_rng([cfg.seed, 1]),
    )
    controller = build(cfg.controller.name, robot, cfg.sim.dt, cfg.controller.config, context)
    controller.reset(recording.observations[0])
    return controller


def make_simulator(recording: Recording, robot: Any) -> Any:
    """A fresh :class:`~wbcomp.sim.ContactSimulator` of the recorded task, reset to its start.

    Args:
        recording: The recorded run.
        robot: The loaded robot.
    """
    from ..sim import ContactSimulator

    cfg = recording.task.config
    sim = ContactSimulator(robot, cfg.sim, cfg.terrain, cfg.actions, cfg.sensors, cfg.seed)
    sim.reset(recording.q0, recording.v0)
    return sim
