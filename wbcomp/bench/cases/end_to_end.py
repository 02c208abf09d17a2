"""End to end through :func:`wbcomp.runner.run_task`: wall time and real-time factor.

One call is a whole run: task loading, simulator and controller construction (pattern
generation, multi-body correction, IK set-up), the closed loop, metrics and the in-memory
log (no files are written). The real-time factor is the task's simulated duration over
that wall time; the runner's own ``realtime_factor`` metric (closed loop only) is reported
beside it. The robot is the session's, already loaded. ``--quick`` shortens the task to
``BenchContext.quick_duration``.

``e2e.walk_uneven`` is the case of the issue's target (``e2e.walk_uneven_mujoco``: the
same run on the MuJoCo plant, its real-time factor beside the built-in simulator's);
``e2e.walk_flat`` walks the same plan on flat ground without falling (a fallen run spends
its time in other code paths, so while ``walk_uneven`` falls ``walk_flat`` is the measure
of a walk).
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from typing import Any

from ..context import BenchContext
from ..recording import _require_task
from ..registry import BenchCase, Unavailable, Workload, register_case


def _end_to_end(task: str, backend: str | None = None) -> Callable[[BenchContext, int], Workload]:
    """The setup of the end-to-end case of ``task`` (a ``sim.backend`` override)."""

    def setup(ctx: BenchContext, n: int) -> Workload:
        _require_task(task)
        from ...exceptions import ConfigError, NameLookupError
        from ...runner import load_task, run_task

        overrides = [f"duration={ctx.quick_duration!r}"] if ctx.quick else []
        if backend is not None:
            if backend == "mujoco" and importlib.util.find_spec("mujoco") is None:
                raise Unavailable("needs the 'mujoco' extra")
            overrides.append(f"sim.backend={backend}")
        try:
            duration = float(load_task(task, overrides).config.duration)
        except (NameLookupError, ConfigError) as exc:
            raise Unavailable(f"task {task!r} cannot be loaded: {exc}") from exc
        robot = ctx.robot
        last: dict[str, Any] = {}

        def call(i: int) -> None:
            last["metrics"] = run_task(task, overrides=overrides, robot=robot).metrics

        def summary() -> dict[str, Any]:
            m = last.get("metrics", {})
            keys = ("fallen", "fall_time_s", "realtime_factor", "wall_time_s", "controller")
            out: dict[str, Any] = {f"run_{k}": m[k] for k in keys if k in m}
            if m.get("fallen"):
                out["warning"] = f"the robot fell (t={m.get('fall_time_s')} s)"
            return out

        return Workload(
            call,
            sim_time=duration,
            info={
                "task": task,
                "duration_s": duration,
                "quick": ctx.quick,
                "sim_backend": backend if backend is not None else "task default",
            },
            summary=summary,
        )

    return setup


for _task in ("walk_uneven", "walk_flat"):
    register_case(
        BenchCase(
            f"e2e.{_task}",
            f"{_task} through run_task, wall time (real-time factor)",
            _end_to_end(_task),
            repeat=1,
            warmup=0,
            max_repeat=1,
        )
    )
register_case(
    BenchCase(
        "e2e.walk_uneven_mujoco",
        "walk_uneven on the MuJoCo plant (sim.backend: mujoco), same controller",
        _end_to_end("walk_uneven", backend="mujoco"),
        repeat=1,
        warmup=0,
        max_repeat=1,
    )
)
