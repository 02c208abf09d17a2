"""What each arm-side addition buys: Figs. 8a and 8b from the ``printed`` arm preset.

The ``printed`` preset (:data:`wbcomp.falling.arm_compliance.ARM_COMPLIANCE_PRESETS`) runs
Eqs. (30)-(32) as printed: Eq. (32) without the damping gate, the hand height above the
knee frames, ``τ̇`` by forward difference, the explicit Eq. (16) stepping, no offset rate
bound, Table I's Q and R on the arm model identified on the built-in plant. wbcomp's
additions (:data:`ADDITIONS`) are then added one at a time ("+ x": alone on top of the
printed laws), cumulatively ("… + x": every addition above it too) and, with
``--leave-one-out``, all but one ("all − x"). The last
cumulative row of ``arm_lowering`` is the ``paper`` preset the task uses; the last one of
``fall_forward`` is the task as written. The ``rigid`` preset (same motion, no offsets) is
the reference of the hand forces. Each row is one run of the task's single push or
lowering: in ``fall_forward`` a change of the push by 1 % moves the peaks by kN (whether the
robot bounces on its arms), so read single differences there with care.

Columns: the verdict (``pass``, or the first criterion that fails: ``chest`` the chest
touches the ground, ``no rest`` the robot still moves at the end, ``no return`` the arm
offsets do not settle after the lift of ``arm_lowering``, ``hands`` the hands of
``arm_lowering`` take a higher peak than rigid arms do); the peak chest force; the
median (over the ticks a hand carries load) and peak hand contact force; the arm joint
torque margin at rest (the smallest ``τ_max − |τ|`` of the 6 arm joints over the last
0.3 s); the largest arm offset.

The same rows run on either plant (``--backend mujoco``: the MuJoCo plant, the task's
``sim.backend`` replaced; there also ``printed_mujoco``, the printed laws on the arm model
identified on MuJoCo).

Command line (prints one Markdown table per task)::

    PYTHONPATH=. python -m experiments.falling_ablation [--task fall_forward] [--cumulative-only]
        [--push 350] [--leave-one-out] [--backend mujoco]
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from wbcomp.runner.run import RunResult, run_task

__all__ = ["ADDITIONS", "TASK_ADDITIONS", "ablation_rows", "format_rows", "row_metrics"]

#: Arm-side additions of wbcomp, in the order they are added: name → change of the
#: ``arm_compliance`` section (merged key by key into the preset).
ADDITIONS: Mapping[str, Mapping[str, Any]] = {
    "implicit stepping": {"integration": "implicit"},
    "damping gate": {"impact": {"damping_gate": True}},
    "approach-only τ̇": {"torque_rate": "approach"},
    "pad points, soles as ground": {
        "height_reference": "contact_points",
        "ground_bodies": ["l_knee", "r_knee", "l_sole", "r_sole"],
    },
    "5 rad/s offset rate bound": {"axis": {"dp_dot_limit": 5.0}},
    "BHR code base model": {"axis": {"k1": 1000.0, "k2": 500.0, "b": 100.0}},
}

#: Additions of one task only (``fall_forward``): its arm tuning, and the ``arm_hold``
#: stage (``None``: the task's own section; the rows without it run ``arm_hold: off``).
TASK_ADDITIONS: Mapping[str, Mapping[str, Mapping[str, Any] | None]] = {
    "arm_lowering": {},
    "fall_forward": {
        "task tuning (30 ms lead, 5.5 rad/s)": {
            "lead_time": 0.03,
            "axis": {"dp_dot_limit": 5.5},
        },
        "arm_hold stage": None,
    },
}

ARM_KEY = "controller.config.arm_compliance"
HOLD_KEY = "controller.config.arm_hold"


def _merge(base: dict[str, Any], change: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in change.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _merge(dict(out[key]), value)
        else:
            out[key] = value
    return out


def _overrides(task: str, names: Sequence[str], preset: str) -> dict[str, Any]:
    """Task overrides of the ``preset`` arm section plus the additions ``names``."""
    arm: dict[str, Any] = {"preset": preset}
    extra = TASK_ADDITIONS[task]
    hold = False
    for name in names:
        change = ADDITIONS.get(name, extra.get(name))
        if name == "arm_hold stage":
            hold = True
        elif change is not None:
            arm = _merge(arm, change)
    out: dict[str, Any] = {ARM_KEY: arm}
    if task == "fall_forward" and not hold:
        out[HOLD_KEY] = False
    return out


def row_metrics(
    result: RunResult,
    robot: Any,
    lift: bool = False,
    hand_limit: float | None = None,
    rest_window: float = 0.3,
) -> dict[str, Any]:
    """The table's metrics of one run (see the module docstring).

    Args:
        result: The run.
        robot: Its robot.
        lift: The task lifts the robot (``arm_lowering``): the offsets must settle after it.
        hand_limit: [N] peak hand force above which the arms fail (``arm_lowering``: the
            rigid arms' peak), or ``None``.
        rest_window: [s] final window of the torque margin at rest.
    """
    m = result.metrics
    log = result.log
    t = np.asarray(log["t"], dtype=float)
    hands = np.stack(
        [np.linalg.norm(log[f"gt/contact/{b}/force"], axis=1) for b in ("l_hand", "r_hand")], 1
    )
    threshold = float(result.task.metrics.contact_threshold)
    loaded = hands[hands > threshold]
    names = list(robot.joint_names)
    arm = [names.index(j) for s in ("left", "right") for j in robot.arm_joints[s]]
    rest = t >= t[-1] - rest_window
    torque = np.abs(np.asarray(log["gt/joint_torques"])[rest][:, arm]).max(axis=0)
    margin = float(np.min(np.asarray(robot.tau_max)[arm] - torque))
    verdict = "pass"
    if m["peak_chest_force_N"] > 0.0:
        verdict = "chest"
    elif not m["came_to_rest"]:
        verdict = "no rest"
    elif lift and not np.isfinite(m.get("arm_return_after_lift_s") or np.inf):
        verdict = "no return"
    elif hand_limit is not None and m["peak_hand_force_N"] > hand_limit:
        verdict = "hands"
    return {
        "verdict": verdict,
        "chest_N": float(m["peak_chest_force_N"]),
        "hand_median_N": float(np.median(loaded)) if loaded.size else 0.0,
        "hand_peak_N": float(m["peak_hand_force_N"]),
        "rest_margin_Nm": margin,
        "max_offset_rad": float(m.get("max_arm_offset_rad", 0.0)),
    }


def ablation_rows(
    task: str,
    cumulative_only: bool = False,
    robot: Any = None,
    push: float | None = None,
    leave_one_out: bool = False,
    backend: str | None = None,
) -> dict[str, dict[str, Any]]:
    """Row label → :func:`row_metrics` for ``task`` (``arm_lowering`` or ``fall_forward``).

    Args:
        task: Task name.
        cumulative_only: Skip the one-at-a-time rows.
        robot: Robot to reuse.
        push: [N] peak of the push replacing the task's first action's (``fall_forward``).
        leave_one_out: Also every addition but one ("all − x" rows).
        backend: The plant (``builtin`` or ``mujoco``; ``None``: the task's ``sim.backend``).
    """
    if robot is None:
        from wbcomp.robot import load_robot

        robot = load_robot("bhr6p")
    names = [*ADDITIONS, *TASK_ADDITIONS[task]]
    lift = task == "arm_lowering"
    runs: dict[str, tuple[Sequence[str], str]] = {
        "printed": ((), "printed"),
        "printed_bhr (BHR code base model)": ((), "printed_bhr"),
    }
    if backend == "mujoco":
        runs["printed_mujoco (MuJoCo-identified model)"] = ((), "printed_mujoco")
    if not cumulative_only:
        runs.update({f"+ {n}": ((n,), "printed") for n in names[1:]})
    runs.update({f"… + {n}": (names[: i + 1], "printed") for i, n in enumerate(names)})
    if leave_one_out:
        runs.update({f"all − {n}": ([m for m in names if m != n], "printed") for n in names})
    extra: dict[str, Any] = {} if push is None else {"actions.0.force": [float(push), 0.0, 0.0]}
    if backend is not None:
        extra["sim.backend"] = backend
    rigid = run_task(task, overrides={**_overrides(task, (), "rigid"), **extra}, robot=robot)
    reference = row_metrics(rigid, robot)
    limit = reference["hand_peak_N"] if lift else None
    rows = {}
    for label, (added, preset) in runs.items():
        ov = {**_overrides(task, added, preset), **extra}
        result = run_task(task, overrides=ov, robot=robot)
        rows[label] = row_metrics(result, robot, lift, limit)
    result = run_task(task, overrides=extra, robot=robot)
    rows["task as written"] = row_metrics(result, robot, lift, limit)
    rows["rigid arms (reference)"] = reference
    return rows


def format_rows(rows: Mapping[str, Mapping[str, Any]]) -> str:
    """Markdown table of :func:`ablation_rows`."""
    head = (
        "| | verdict | chest peak [N] | hand median [N] | hand peak [N] "
        "| arm τ margin at rest [N·m] | max Δq [rad] |"
    )
    lines = [head, "|---" * 7 + "|"]
    for label, r in rows.items():
        lines.append(
            f"| {label} | {r['verdict']} | {r['chest_N']:.0f} | {r['hand_median_N']:.0f} "
            f"| {r['hand_peak_N']:.0f} | {r['rest_margin_Nm']:.1f} | {r['max_offset_rad']:.2f} |"
        )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:  # pragma: no cover - report script
    """Print the ablation tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", action="append", choices=tuple(TASK_ADDITIONS))
    parser.add_argument("--cumulative-only", action="store_true")
    parser.add_argument("--push", type=float, help="[N] push peak of fall_forward")
    parser.add_argument("--leave-one-out", action="store_true", help="also 'all - x' rows")
    parser.add_argument("--backend", choices=("builtin", "mujoco"), help="the plant")
    args = parser.parse_args(argv)
    for task in args.task or tuple(TASK_ADDITIONS):
        push = args.push if task == "fall_forward" else None
        plant = "" if args.backend is None else f", {args.backend}"
        print(f"## {task}{plant}" + ("" if push is None else f" (push {push:.0f} N)") + "\n")
        rows = ablation_rows(
            task,
            args.cumulative_only,
            push=push,
            leave_one_out=args.leave_one_out,
            backend=args.backend,
        )
        print(format_rows(rows))
        print()


if __name__ == "__main__":  # pragma: no cover
    main()
