"""The falling experiments of ``docs/falling.md``: mode comparisons and the push sweep.

Every run goes through :func:`wbcomp.runner.run_task` and :func:`add_falling_metrics`, so
the numbers are the ones ``wbcomp run <task> -o out`` writes. Library use::

    from experiments.falling import compare_modes, minimal_falling_push, push_sweep
    rows = compare_modes("fall_forward")              # compliant / rigid / none
    f_min = minimal_falling_push()                    # [N] peak of the half-sine push
    sweep = push_sweep(f_min, factors=(1.0, 1.5, 2.0))

Command line (prints the Markdown tables of ``docs/falling.md``)::

    python -m experiments.falling [--quick]

Modes (overrides of the task's controller configuration):

``compliant``
    The task as written (``fall_forward``: fall_protection with the ``paper`` arm preset,
    a 5.5 rad/s offset rate and a 30 ms lead; ``arm_lowering``: arm_compliance with the
    ``paper`` preset).
``paper``
    The ``paper`` preset as it is (Eq. (32) values and the Table I axis, 5 rad/s), in
    place of the task's ``arm_compliance`` section.
``rigid``
    Same motion, arm compliance off (preset ``rigid``).
``no_hold``
    ``fall_forward`` only: compliant arms without the ``arm_hold`` stage (the arms yield
    until the end, the paper's behaviour).
``no_latch``
    ``fall_forward`` only: ``arm_hold`` without its latch (the core's bounded offsets may
    move back before the freeze).
``windup``
    ``fall_forward`` only: an earlier stroke, clipped outside the compliance core
    (``limit_mode: clip``, no latch); the core winds up past the limit.
``none``
    ``fall_forward`` only: detection off, the robot keeps standing control while it falls.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from wbcomp.falling.metrics import add_falling_metrics
from wbcomp.runner.run import RunResult, run_task

__all__ = [
    "MODES",
    "compare_modes",
    "format_table",
    "minimal_falling_push",
    "push_sweep",
    "run_falling_task",
    "sweep_summary",
]

#: Mode name → task overrides.
MODES: Mapping[str, Mapping[str, Any]] = {
    "compliant": {},
    "paper": {"controller.config.arm_compliance": {"preset": "paper"}},
    "rigid": {"controller.config.arm_compliance": {"preset": "rigid"}},
    "no_hold": {"controller.config.arm_hold": False},
    "no_latch": {"controller.config.arm_hold.latch": False},
    "windup": {
        "controller.config.arm_hold.limit_mode": "clip",
        "controller.config.arm_hold.latch": False,
    },
    "none": {"controller.config.detection": False},
}

#: Columns of the comparison tables: metric key → header.
COLUMNS: Mapping[str, str] = {
    "peak_hand_force_N": "hand [N]",
    "peak_hand_force_window_N": "hand, 20 ms mean [N]",
    "peak_chest_force_N": "chest [N]",
    "peak_knee_force_N": "knee [N]",
    "peak_foot_force_N": "feet [N]",
    "peak_arm_joint_torque_Nm": "arm torque [N·m]",
    "torso_speed_at_hand_contact_mps": "torso speed at hand contact [m/s]",
    "torso_speed_at_chest_contact_mps": "torso speed at chest contact [m/s]",
    "hand_impulse_Ns": "hand impulse [N·s]",
    "detection_delay_s": "detection delay [s]",
    "came_to_rest": "at rest",
}


def _robot(robot: Any) -> Any:
    if robot is None:
        from wbcomp.robot import load_robot

        return load_robot("bhr6p")
    return robot


def run_falling_task(
    task: str | Mapping[str, Any] = "fall_forward",
    overrides: Mapping[str, Any] | None = None,
    robot: Any = None,
) -> RunResult:
    """Run a task and merge the ground-truth falling metrics into its metrics.

    Args:
        task: Task name, file or mapping.
        overrides: Dotted-key overrides (``{"actions.0.force": [250, 0, 0]}``).
        robot: Robot to reuse (loaded once by the caller saves time).
    """
    robot = _robot(robot)
    result = run_task(task, overrides=dict(overrides or {}), robot=robot)
    add_falling_metrics(result, robot)
    return result


def _push_override(force: float | None) -> dict[str, Any]:
    return {} if force is None else {"actions.0.force": [float(force), 0.0, 0.0]}


def compare_modes(
    task: str = "fall_forward",
    modes: Sequence[str] = ("compliant", "rigid", "none"),
    push: float | None = None,
    overrides: Mapping[str, Any] | None = None,
    robot: Any = None,
) -> dict[str, dict[str, Any]]:
    """Metrics of ``task`` in each mode of :data:`MODES`.

    Args:
        task: ``fall_forward`` or ``arm_lowering`` (or a compatible task).
        modes: Mode names.
        push: [N] peak push force replacing the task's first action's (``fall_forward``).
        overrides: Extra overrides applied in every mode.
        robot: Robot to reuse.

    Returns:
        Mode → metrics.
    """
    robot = _robot(robot)
    out = {}
    for mode in modes:
        if mode not in MODES:
            raise KeyError(f"unknown mode {mode!r}; valid: {', '.join(MODES)}")
        ov = {**dict(overrides or {}), **_push_override(push), **MODES[mode]}
        out[mode] = run_falling_task(task, ov, robot).metrics
    return out


def minimal_falling_push(
    low: float = 100.0,
    high: float = 400.0,
    tolerance: float = 2.0,
    task: str = "fall_forward",
    robot: Any = None,
) -> float:
    """Smallest peak push [N] that makes the standing robot fall (bisection).

    The robot keeps its normal (standing) control: detection off. ``fallen`` is the
    runner's criterion (torso tilt, CoM height, or a contact on a non-support body).

    Args:
        low: [N] a push the robot survives.
        high: [N] a push that topples it.
        tolerance: [N] width of the final bracket.
        task: Task whose first action is the push.
        robot: Robot to reuse.

    Returns:
        The upper end of the final bracket [N].

    Raises:
        ValueError: If ``low`` topples the robot or ``high`` does not.
    """
    robot = _robot(robot)

    def falls(force: float) -> bool:
        ov = {**MODES["none"], **_push_override(force)}
        return bool(run_task(task, overrides=ov, robot=robot).metrics["fallen"])

    if falls(low) or not falls(high):
        raise ValueError(f"[{low}, {high}] N does not bracket the smallest falling push")
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        if falls(mid):
            high = mid
        else:
            low = mid
    return high


def push_sweep(
    minimal_push: float,
    factors: Sequence[float] = (1.0, 1.25, 1.5, 1.75, 2.0),
    modes: Sequence[str] = ("compliant", "rigid", "none"),
    task: str = "fall_forward",
    robot: Any = None,
) -> list[dict[str, Any]]:
    """Run :func:`compare_modes` for pushes ``factor · minimal_push``.

    Returns:
        One row per push: ``{"factor", "push_N", "modes": {mode: metrics}, "checks"}``,
        with ``checks`` (for the compliant mode): ``detected``, ``hand_cut_40pct``
        (compliant peak hand force ≤ 60 % of rigid), ``hand_cut_40pct_window`` (the
        same with the 20 ms mean peaks, ``peak_hand_force_window_N``),
        ``chest_le_hands`` and ``chest_below_unprotected``.
    """
    robot = _robot(robot)
    rows = []
    for factor in factors:
        push = factor * minimal_push
        res = compare_modes(task, modes, push, robot=robot)
        checks: dict[str, bool] = {}
        c = res.get("compliant")
        if c is not None:
            checks["detected"] = c.get("detection_time_s") is not None
            checks["chest_le_hands"] = c["peak_chest_force_N"] <= c["peak_hand_force_N"]
            if "rigid" in res:
                rigid = res["rigid"]
                checks["hand_cut_40pct"] = (
                    c["peak_hand_force_N"] <= 0.6 * rigid["peak_hand_force_N"]
                )
                checks["hand_cut_40pct_window"] = (
                    c["peak_hand_force_window_N"] <= 0.6 * rigid["peak_hand_force_window_N"]
                )
            if "none" in res:
                checks["chest_below_unprotected"] = (
                    c["peak_chest_force_N"] < res["none"]["peak_chest_force_N"]
                )
        rows.append({"factor": factor, "push_N": push, "modes": res, "checks": checks})
    return rows


def sweep_summary(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Counts and medians of a :func:`push_sweep` (with ``compliant`` and ``rigid`` modes).

    Single pushes are a poor basis for the hand-force comparison: the rigid arms' peak
    changes by several kN between pushes 1 % apart (whether the robot bounces on them).
    The medians over the sweep compare the designs.

    Returns:
        ``pushes``; per check of the rows, the number of pushes that pass it
        (``"<check>_count"``); ``chest_zero_count``; the medians ``compliant_hand_N``,
        ``rigid_hand_N``, their ``median_hand_cut`` (1 − ratio of the medians) and the same
        for the 20 ms windowed peaks (``*_window_*``).
    """
    out: dict[str, Any] = {"pushes": len(rows)}
    for row in rows:
        for name, ok in row["checks"].items():
            out[f"{name}_count"] = out.get(f"{name}_count", 0) + int(bool(ok))
    modes = [row["modes"] for row in rows]
    if modes and all("compliant" in m for m in modes):
        out["chest_zero_count"] = sum(m["compliant"]["peak_chest_force_N"] == 0.0 for m in modes)
    if modes and all("compliant" in m and "rigid" in m for m in modes):
        for key, tag in (("peak_hand_force_N", ""), ("peak_hand_force_window_N", "_window")):
            c = float(np.median([m["compliant"][key] for m in modes]))
            r = float(np.median([m["rigid"][key] for m in modes]))
            out[f"compliant_hand{tag}_N"] = c
            out[f"rigid_hand{tag}_N"] = r
            out[f"median_hand{tag}_cut"] = 1.0 - c / r if r > 0.0 else math.nan
    return out


def _cell(value: Any) -> str:
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if not math.isfinite(value):
            return "∞"
        if value == 0.0:
            return "0"
        return f"{value:.0f}" if abs(value) >= 100 else f"{value:.3g}"
    return str(value)


def format_table(rows: Mapping[str, Mapping[str, Any]], columns: Mapping[str, str]) -> str:
    """Markdown table: one row per key of ``rows``, one column per metric of ``columns``."""
    lines = ["| | " + " | ".join(columns.values()) + " |", "|---" * (len(columns) + 1) + "|"]
    for name, metrics in rows.items():
        cells = [_cell(metrics.get(key)) for key in columns]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:  # pragma: no cover - report script
    """Print the tables of ``docs/falling.md``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="3 pushes instead of 5")
    parser.add_argument(
        "--dense", action="store_true", help="also 21 pushes from 1x to 2x, counts and medians"
    )
    args = parser.parse_args(argv)
    robot = _robot(None)

    print("## arm_lowering\n")
    lowering = compare_modes("arm_lowering", ("compliant", "paper", "rigid"), robot=robot)
    print(
        format_table(
            lowering,
            {
                "peak_hand_force_N": "hand [N]",
                "peak_arm_joint_torque_Nm": "arm torque [N·m]",
                "max_arm_offset_rad": "max Δq [rad]",
                "arm_return_time_s": "return after F=0 [s]",
                "arm_return_after_lift_s": "return after lift [s]",
                "hand_height_error_m": "hand height error [m]",
            },
        )
    )
    print("\n## fall_forward (task push)\n")
    modes = ("compliant", "no_latch", "windup", "no_hold", "paper", "rigid", "none")
    print(format_table(compare_modes("fall_forward", modes, robot=robot), COLUMNS))
    f_min = minimal_falling_push(robot=robot)
    print(f"\nsmallest push that topples the standing robot: {f_min:.0f} N\n")
    factors = (1.0, 1.5, 2.0) if args.quick else (1.0, 1.25, 1.5, 1.75, 2.0)
    for row in push_sweep(f_min, factors, robot=robot):
        print(f"### push {row['push_N']:.0f} N ({row['factor']:.2f}x)  checks: {row['checks']}\n")
        print(format_table(row["modes"], COLUMNS))
        print()
    if args.dense:
        dense = [1.0 + 0.05 * i for i in range(21)]
        rows = push_sweep(f_min, dense, ("compliant", "rigid"), robot=robot)
        print("### 21 pushes, 1x to 2x (compliant, rigid)\n")
        for row in rows:
            c, r = row["modes"]["compliant"], row["modes"]["rigid"]
            print(
                f"{row['factor']:.2f}x  hand {c['peak_hand_force_N']:.0f} / "
                f"{r['peak_hand_force_N']:.0f} N  chest {c['peak_chest_force_N']:.0f} / "
                f"{r['peak_chest_force_N']:.0f} N  checks {row['checks']}"
            )
        print(f"\nsummary: {sweep_summary(rows)}")


if __name__ == "__main__":  # pragma: no cover
    main()
