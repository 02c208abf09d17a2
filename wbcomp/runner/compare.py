"""One task on both plants: the headline metrics of the built-in simulator and of MuJoCo.

:func:`headline` picks from a run's metrics what tells two plants apart: the verdict
(fallen, and when), the maximum torso tilt, the peak contact forces of the soles, hands
and chest (per tick, and their largest means over 20 ms), the maximum DCM error (walking
controllers) and the final base position.
:func:`compare_plants` runs a task once per plant (``sim.backend``), everything else
equal.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

__all__ = ["HEADLINE_BODIES", "PLANTS", "compare_plants", "headline"]

#: The plants, in the order of the columns.
PLANTS = ("builtin", "mujoco")

#: Contact bodies whose peak force is a headline metric.
HEADLINE_BODIES = ("l_sole", "r_sole", "l_hand", "r_hand", "chest")


def headline(metrics: Mapping[str, Any]) -> dict[str, Any]:
    """The headline metrics of one run (``metrics.json`` content).

    Returns:
        ``fallen``, ``fall_time_s``, ``max_torso_tilt_deg``, ``peak_<body>_N`` [N] for
        :data:`HEADLINE_BODIES` (0 for a body the robot has not), ``peak_<body>_20ms_N``
        [N] (their largest means over 20 ms, step-independent), ``max_dcm_error_m``
        (``None`` without a walking controller), ``final_base_position_m`` and
        ``realtime_factor``.
    """
    peaks = metrics.get("peak_contact_force_N") or {}
    out: dict[str, Any] = {
        "fallen": bool(metrics["fallen"]),
        "fall_time_s": metrics.get("fall_time_s"),
        "max_torso_tilt_deg": float(metrics["max_torso_tilt_deg"]),
    }
    windowed = metrics.get("peak_contact_force_20ms_N") or {}
    for body in HEADLINE_BODIES:
        out[f"peak_{body}_N"] = float(peaks.get(body, 0.0))
    for body in HEADLINE_BODIES:
        out[f"peak_{body}_20ms_N"] = float(windowed.get(body, 0.0))
    dcm = metrics.get("max_dcm_error_m")
    out["max_dcm_error_m"] = None if dcm is None else float(dcm)
    out["final_base_position_m"] = [float(x) for x in metrics["final_base_position_m"]]
    out["realtime_factor"] = float(metrics["realtime_factor"])
    return out


def compare_plants(
    task: Any,
    overrides: Sequence[str] = (),
    seed: int | None = None,
    plants: Sequence[str] = PLANTS,
) -> dict[str, Any]:
    """Run ``task`` on every plant of ``plants`` and collect the headline metrics.

    Args:
        task: Task file, shipped task name or mapping (see :func:`~wbcomp.runner.run_task`).
        overrides: ``"dotted.key=value"`` strings applied to the task on every plant
            (a ``sim.backend`` among them is replaced by each plant's).
        seed: Replaces the task seed.
        plants: ``sim.backend`` values to run.

    Returns:
        ``{"task": name, "overrides": [...], "plants": {plant: headline(metrics)}}``.
    """
    from ..robot import load_robot
    from .run import run_task
    from .task import load_task

    kept = [o for o in overrides if not o.replace(" ", "").startswith("sim.backend=")]
    loaded = load_task(task, kept, seed)
    robot = load_robot(loaded.config.robot)
    out: dict[str, Any] = {"task": loaded.name, "overrides": kept, "plants": {}}
    for plant in plants:
        result = run_task(task, overrides=[*kept, f"sim.backend={plant}"], seed=seed, robot=robot)
        out["plants"][plant] = headline(result.metrics)
    return out
