"""Full walking control tick: the walking controller's ``step`` on recorded observations.

The observations come from a closed-loop run of ``walk_flat`` in the built-in simulator
(:attr:`BenchContext.walk <wbcomp.bench.context.BenchContext.walk>`); a fresh controller
built like the recorded one steps through them in order, so each call is one real tick
(sensor filtering, state estimation, stabilizer, ankle compliance, IK) at the gait phase of
that tick. Only ``controller.step`` is timed. Past the end of the recording the
controller is rebuilt (untimed) and the replay starts over (only when more calls are
asked than recorded ticks).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..context import BenchContext
from ..recording import make_controller
from ..registry import BenchCase, Workload, register_case


def _walk_tick(ctx: BenchContext, n: int) -> Workload:
    rec = ctx.walk
    robot = ctx.robot
    obs = rec.observations
    state: dict[str, Any] = {"ctrl": make_controller(rec, robot), "restarts": 0}
    out: list[tuple[int, Any]] = []  # (tick, command), compared after timing

    def before(i: int) -> None:
        if i > 0 and i % rec.n_ticks == 0:
            state["ctrl"] = make_controller(rec, robot)
            state["restarts"] += 1

    def call(i: int) -> None:
        k = i % rec.n_ticks
        out.append((k, state["ctrl"].step(obs[k])))

    def summary() -> dict[str, Any]:
        err = max(float(np.abs(c.q - rec.commands[k]).max()) for k, c in out)
        return {"replay_max_command_difference_rad": err, "replay_restarts": state["restarts"]}

    cfg = rec.task.config
    return Workload(
        call,
        info={
            "task": rec.task.name,
            "controller": cfg.controller.name,
            "recorded_ticks": rec.n_ticks,
            "recorded_fallen": rec.fallen,
            **(
                {"warning": f"the recorded run fell (t={rec.metrics.get('fall_time_s')} s)"}
                if rec.fallen
                else {}
            ),
        },
        before=before,
        summary=summary,
    )


register_case(
    BenchCase(
        "control.walk_tick",
        "walking controller tick (filters, stabilizer, ankle compliance, IK)",
        _walk_tick,
        repeat=2000,
        warmup=250,
    )
)
