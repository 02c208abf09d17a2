"""Run a task: robot + simulator + controller, tick by tick, then metrics and log.

Library use::

    from wbcomp.runner import run_task
    result = run_task("stand_flat", overrides=["duration=2"], seed=1)
    result.metrics["fallen"], result.log["gt/com"].shape

With ``out_dir`` the run writes ``metrics.json``, ``log.npz`` and ``task.yaml`` (the
resolved task) into that folder atomically: everything is written into a temporary
sibling folder which replaces ``out_dir`` only once complete, so a failed run leaves no
partial output behind. Extra artefacts join the same atomic write through the ``writers``
argument or :func:`register_output_writer` (the command line adds the replay and the
plots of :mod:`wbcomp.viz` this way; the runner itself imports no viewer).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import tempfile
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from ..exceptions import ConfigError, ParameterError
from ..interfaces import Backend, Command, Controller, GroundTruth, Observation
from .backend import make_backend
from .controller import ControllerContext, make_controller
from .hooks import METRICS_HOOKS, OUTPUT_WRITERS, OutputWriter
from .log import RunLog, save_npz
from .metrics import RUNNER_METRICS, MetricsTracker
from .safety import SafetyLayer
from .task import LoadedTask, TaskConfig, initial_state, load_task

__all__ = [
    "RunObserver",
    "RunResult",
    "run_task",
    "write_outputs",
]


@dataclass(frozen=True)
class RunResult:
    """Outcome of :func:`run_task`.

    Attributes:
        task: The validated task that ran.
        name: Task name.
        metrics: Everything written to ``metrics.json``.
        log: Everything written to ``log.npz`` (key -> array).
        out_dir: Folder the outputs were written to, if any.
    """

    task: TaskConfig
    name: str
    metrics: dict[str, Any]
    log: dict[str, np.ndarray]
    out_dir: Path | None = None


class RunObserver:
    """Hooks into a run (progress bars, live viewers); override what you need."""

    def start(self, sim: Backend, task: LoadedTask) -> None:
        """Called once after reset, before the first tick."""

    def tick(self, k: int, obs: Observation, gt: GroundTruth, command: Command) -> None:
        """Called every control tick after the controller answered."""

    def end(self, result: RunResult) -> None:
        """Called once with the result (before outputs are written)."""


def _json_default(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, Path):
        return str(x)
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def _clean(x: Any) -> Any:
    """NaN/inf -> None so that metrics.json is strict JSON."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    return x


def write_outputs(
    out_dir: str | Path, result: RunResult, writers: Sequence[OutputWriter] = ()
) -> Path:
    """Write ``metrics.json``, ``log.npz``, ``task.yaml`` (and writers') atomically.

    Raises:
        ConfigError: ``out_dir`` exists and is not a folder.
    """
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ConfigError("--out", f"{out} exists and is not a folder")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=out.parent))
    _make_public(tmp)
    try:
        metrics = json.loads(json.dumps(result.metrics, default=_json_default))
        (tmp / "metrics.json").write_text(
            json.dumps(_clean(metrics), indent=2, sort_keys=True, allow_nan=False) + "\n"
        )
        save_npz(tmp / "log.npz", result.log)
        (tmp / "task.yaml").write_text(yaml.safe_dump(result.task.to_dict(), sort_keys=False))
        final = RunResult(result.task, result.name, result.metrics, result.log, out)
        for writer in (*OUTPUT_WRITERS.values(), *writers):
            writer(tmp, final)
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".old", dir=out.parent))
            os.replace(out, old / out.name)
            os.replace(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


def _make_public(folder: Path) -> None:
    """Give a folder the usual permissions (``tempfile.mkdtemp`` makes it 0700)."""
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(folder, 0o777 & ~mask)


def _sequence_of(name: str, items: Any, kind: type | None) -> tuple[Any, ...]:
    if isinstance(items, str | bytes) or not isinstance(items, Sequence):
        raise ParameterError(name, items, "must be a list")
    for item in items:
        ok = isinstance(item, kind) if kind is not None else callable(item)
        if not ok:
            what = kind.__name__ if kind is not None else "callable writer(folder, result)"
            raise ParameterError(name, items, f"every item must be a {what}, got {item!r}")
    return tuple(items)


def run_task(
    task: str | Path | Mapping[str, Any] | TaskConfig,
    out_dir: str | Path | None = None,
    overrides: Sequence[str] | Mapping[str, Any] = (),
    seed: int | None = None,
    observers: Sequence[RunObserver] = (),
    writers: Sequence[OutputWriter] = (),
    robot: Any = None,
    backend: Backend | None = None,
) -> RunResult:
    """Simulate a task with its controller and collect metrics and log.

    Args:
        task: Task file, shipped task name, mapping or :class:`TaskConfig`.
        out_dir: If given, write the outputs there (atomically, see module docstring).
        overrides: ``"dotted.key=value"`` strings applied to the task.
        seed: Replaces the task seed.
        observers: Run hooks (progress, live view).
        writers: Extra output writers for this run.
        robot: An already loaded robot to use instead of loading ``task.robot``.
        backend: The plant to run on (any :class:`~wbcomp.interfaces.Backend`, its control
            period the task's ``sim.dt``; its robot is used when ``robot`` is ``None``),
            instead of the one the task's ``sim.backend`` names (built by
            :func:`~wbcomp.runner.backend.make_backend`).

    Returns:
        The :class:`RunResult`.

    Raises:
        ParameterError: An argument of the wrong kind (e.g. ``overrides`` a single
            string, ``robot`` not a loaded robot, ``backend`` not a Backend or with
            another control period).
        ConfigError, NameLookupError: Invalid task, override or controller config.
        ControlError: The controller returned an invalid command (not a ``Command`` of
            shape ``(n_joints,)``, or non-finite with ``safety.on_exception: raise``).
        Exception: What the controller raised, with ``safety.on_exception: raise``.
        SimulationError: The simulation diverged.
    """
    loaded, robot = _load(task, overrides, seed, robot, backend)
    observers = _sequence_of("observers", observers, RunObserver)
    writers = _sequence_of("writers", writers, None)
    sim, q0, obs = _start_plant(robot, loaded.config, backend)
    cfg = loaded.config
    controller = make_controller(
        cfg.controller.name, robot, cfg.sim.dt, cfg.controller.config, _context(robot, loaded, q0)
    )
    log = RunLog(cfg.n_steps, meta=_log_meta(robot, sim, cfg.sim.dt))
    gt = sim.ground_truth()
    tracker = MetricsTracker(cfg.metrics, sim.body_names, cfg.terrain.ground_height, gt.com)
    for observer in observers:
        observer.start(sim, loaded)
    safety = SafetyLayer(robot, cfg.sim.dt, cfg.safety, q0[7:], cfg.controller.name)
    safety.reset(controller, obs)
    wall = _tick_loop(sim, obs, gt, controller, safety, tracker, log, observers, cfg)
    metrics = _run_metrics(loaded, robot, sim, controller, safety, tracker, wall)
    result = RunResult(task=cfg, name=loaded.name, metrics=metrics, log=log.as_dict())
    return _finish(result, observers, out_dir, writers)


def _log_meta(robot: Any, sim: Backend, dt: float) -> dict[str, Any]:
    """The log's constant entries: joint and contact-body names, control period [s]."""
    return {
        "joint_names": np.array(robot.joint_names),
        "body_names": np.array(sim.body_names),
        "dt": dt,
    }


def _finish(
    result: RunResult,
    observers: Sequence[RunObserver],
    out_dir: str | Path | None,
    writers: Sequence[OutputWriter],
) -> RunResult:
    """Add the registered metrics hooks' metrics, tell the observers, write the outputs."""
    for hook in METRICS_HOOKS.values():
        result.metrics.update(hook(result))
    for observer in observers:
        observer.end(result)
    if out_dir is None:
        return result
    path = write_outputs(out_dir, result, writers)
    return RunResult(result.task, result.name, result.metrics, result.log, path)


def _load(
    task: str | Path | Mapping[str, Any] | TaskConfig,
    overrides: Sequence[str] | Mapping[str, Any],
    seed: int | None,
    robot: Any,
    backend: Backend | None,
) -> tuple[LoadedTask, Any]:
    """Check ``robot`` and ``backend``, load the task and the robot it runs.

    Raises:
        ParameterError: ``robot`` not a loaded robot, ``backend`` not a Backend or with
            another control period than the task's ``sim.dt`` [s].
    """
    from ..robot import load_robot

    if robot is not None and not all(
        hasattr(robot, a) for a in ("model", "q_stand", "joint_names", "v_max")
    ):
        raise ParameterError(
            "robot", robot, "must be a loaded wbcomp.Robot (or None to load task.robot)"
        )
    if backend is not None and not isinstance(backend, Backend):
        raise ParameterError("backend", backend, "must be a wbcomp.interfaces.Backend (or None)")
    if robot is None and backend is not None:
        robot = backend.robot
    loaded = load_task(task, overrides, seed, robot=robot)
    cfg = loaded.config
    if backend is not None and abs(backend.dt - cfg.sim.dt) > 1e-12:
        raise ParameterError("backend", backend.dt, f"its dt must be the task's {cfg.sim.dt:g} s")
    if robot is None:
        robot = load_robot(cfg.robot)
    return loaded, robot


def _start_plant(
    robot: Any, cfg: TaskConfig, backend: Backend | None
) -> tuple[Backend, np.ndarray, Observation]:
    """The plant (``backend`` or the task's own), reset to the task's initial state.

    Returns:
        ``(plant, q0, first observation)``; ``q0`` (the initial configuration) read-only.

    Raises:
        ConfigError: A ``metrics.support_bodies`` entry the plant has no contact body for.
    """
    q0, v0 = initial_state(robot, cfg.initial, cfg.terrain.ground_height)
    sim = backend if backend is not None else make_backend(robot, cfg)
    for i, body in enumerate(cfg.metrics.support_bodies):
        if body not in sim.body_names:
            raise ConfigError(
                f"metrics.support_bodies.{i}",
                f"unknown contact body {body!r}; valid: {', '.join(sim.body_names)}",
            )
    obs = sim.reset(q0, v0)
    q0.setflags(write=False)
    return sim, q0, obs


def _context(robot: Any, loaded: LoadedTask, q0: np.ndarray) -> ControllerContext:
    """What a controller factory is told about the run (its rng seeded by the task seed)."""
    cfg = loaded.config
    return ControllerContext(
        robot=robot,
        dt=cfg.sim.dt,
        task_name=loaded.name,
        duration=cfg.duration,
        seed=cfg.seed,
        q_init=q0,
        config_path="controller.config",
        rng=np.random.default_rng([cfg.seed, 1]),
    )


def _tick_loop(
    sim: Backend,
    obs: Observation,
    gt: GroundTruth,
    controller: Controller,
    safety: SafetyLayer,
    tracker: MetricsTracker,
    log: RunLog,
    observers: Sequence[RunObserver],
    cfg: TaskConfig,
) -> float:
    """Run the ``cfg.n_steps`` control ticks; returns the wall time they took [s]."""
    points = cfg.log.contact_points
    put = log.put
    start = time.perf_counter()
    for k in range(cfg.n_steps):
        safe = safety.step(controller, obs)
        command = safe.command
        q_cmd = command.q
        tracker.update(gt)
        log.record(k, obs, gt, q_cmd, command.info, sim.contact_state()[:2] if points else None)
        put(k, "safety/q_raw", safe.raw)
        put(k, "safety/events", safe.events)
        put(k, "safety/safe_mode", 1.0 if safe.safe_mode else 0.0)
        for observer in observers:
            observer.tick(k, obs, gt, command)
        obs = sim.step(q_cmd)
        gt = sim.ground_truth()
    tracker.update(gt)
    return time.perf_counter() - start


def _run_metrics(
    loaded: LoadedTask,
    robot: Any,
    sim: Backend,
    controller: Controller,
    safety: SafetyLayer,
    tracker: MetricsTracker,
    wall: float,
) -> dict[str, Any]:
    """The run's metrics: tracker, saturation, timing, safety layer, controller."""
    cfg = loaded.config
    metrics: dict[str, Any] = {
        "task": loaded.name,
        "controller": cfg.controller.name,
        "seed": cfg.seed,
    }
    metrics.update(tracker.result())
    metrics["saturated_joints"] = [
        j for j, s in zip(robot.joint_names, sim.saturated, strict=True) if s
    ]
    metrics["wall_time_s"] = wall
    metrics["realtime_factor"] = cfg.duration / wall if wall > 0 else math.inf
    metrics.update(safety.metrics())
    for key, value in safety.controller_metrics(controller).items():
        metrics[f"controller/{key}" if key in RUNNER_METRICS else key] = value
    return metrics
