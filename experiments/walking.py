"""Ablation and robustness experiments of the walking controller (paper Sec. III, Fig. 7).

Run from the shell (results go to ``DIR/ablation.md`` / ``DIR/sweep.md`` and ``.json``)::

    python -m experiments.walking ablation --out results/walking
    python -m experiments.walking sweep --out results/walking
    python -m experiments.walking sweep --out runs/quick --heights 0 0.02 --positions 0

or from Python::

    from experiments.walking import ablation, sweep, markdown_table
    rows = ablation(tasks=("walk_flat",))
    print(markdown_table(rows, ABLATION_COLUMNS))

**Ablation** (:func:`ablation`): each task of :data:`ABLATION_TASKS` with the full
controller, with the ankle compliance off (``ankle_compliance: off``), with the CoM
stabilizer off (``stabilizer: off``), with both off, with the sole conformation off
(``conformation: off``; an addition, not in the paper, which acts only through the
compliance's offsets), with the swing position leveling off (``leveling.position_gain:
0``; an addition, not in the paper) and with the swing ankle relief off (``swing_ankle:
off``; an addition, not in the paper). ``walk_flat_push`` is
``walk_flat`` with a lateral shove (:data:`PUSH`) during the third step.

**Robustness sweep** (:func:`sweep`): ``walk_uneven`` with the box height from 0 to 4 cm
(0.5 cm steps) and the box moved along the path by :data:`SWEEP_POSITIONS` (0: the right
sole lands with its toes on the box and the left sole fully on it; +0.10 m: the left sole
lands fully on it and the next right sole with its heel; +0.20 m: the left sole with its
front 18.5 cm and the right sole with its heel), with the ankle compliance on, off, and on
without the sole conformation or the swing position leveling (:data:`SWEEP_SETTINGS`);
:func:`sweep_summary` counts the upright and walked cases.

Every run goes through :func:`wbcomp.runner.run_task`; a row records ``fallen`` and the
fall time (ground truth), the peak vertical sole force before any fall (ground truth, max
over both soles),
the largest torso tilt (ground truth), the largest measured-minus-desired DCM error and the
largest ankle height offset (controller), and the foot-offset recovery time after lift-off.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from wbcomp.exceptions import NameLookupError

__all__ = [
    "ABLATION_COLUMNS",
    "ABLATION_TASKS",
    "ABLATION_VARIANTS",
    "PUSH",
    "SWEEP_HEIGHTS",
    "SWEEP_POSITIONS",
    "SWEEP_SETTINGS",
    "ablation",
    "main",
    "markdown_table",
    "run_case",
    "sweep",
    "sweep_summary",
    "sweep_table",
]

#: Lateral shove of ``walk_flat_push``: 40 N to the left for 0.1 s at t = 2.9 s.
PUSH: dict[str, Any] = {
    "type": "push",
    "name": "shove",
    "frame": "torso",
    "start": 2.9,
    "duration": 0.1,
    "force": [0.0, 40.0, 0.0],
}

#: Task name -> (shipped task, extra overrides).
ABLATION_TASKS: dict[str, tuple[str, dict[str, Any]]] = {
    "walk_flat": ("walk_flat", {}),
    "walk_flat_push": ("walk_flat", {"actions": [PUSH]}),
    "stand_on_obstacle": ("stand_on_obstacle", {}),
    "walk_uneven": ("walk_uneven", {}),
}

#: Variant name -> overrides of the controller configuration.
ABLATION_VARIANTS: dict[str, dict[str, Any]] = {
    "full": {},
    "compliance off": {"controller.config.ankle_compliance": False},
    "stabilizer off": {"controller.config.stabilizer": False},
    "both off": {
        "controller.config.ankle_compliance": False,
        "controller.config.stabilizer": False,
    },
    "conformation off": {"controller.config.conformation": False},
    "position leveling off": {"controller.config.leveling.position_gain": 0.0},
    "swing ankle relief off": {"controller.config.swing_ankle": False},
}

#: Setting name -> overrides of the sweep's runs: the ankle compliance on (with every
#: default, the sole conformation and the swing position leveling included), off, on
#: without the sole conformation (:mod:`wbcomp.walking.conformation`) and on without the
#: swing position leveling (``leveling.position_gain: 0``; both not in the paper).
SWEEP_SETTINGS: dict[str, dict[str, Any]] = {
    "on": {"controller.config.ankle_compliance": True},
    "off": {"controller.config.ankle_compliance": False},
    "on, no conformation": {
        "controller.config.ankle_compliance": True,
        "controller.config.conformation": False,
    },
    "on, no position leveling": {
        "controller.config.ankle_compliance": True,
        "controller.config.leveling.position_gain": 0.0,
    },
}

#: Box heights of the sweep [m] (0: no box).
SWEEP_HEIGHTS: tuple[float, ...] = tuple(round(0.005 * i, 3) for i in range(9))
#: Box displacements along the path of the sweep, from the ``walk_uneven`` placement [m].
SWEEP_POSITIONS: tuple[float, ...] = (0.0, 0.10, 0.20)

#: (key, header, format) of the ablation table.
ABLATION_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("task", "task", "{}"),
    ("variant", "variant", "{}"),
    ("fallen", "fallen (t [s])", "{}"),
    ("peak_fz_N", "peak sole Fz [N]", "{:.0f}"),
    ("max_torso_tilt_deg", "torso tilt [deg]", "{:.2f}"),
    ("max_dcm_error_m", "DCM error [m]", "{:.3f}"),
    ("max_offset_z_mm", "max dz [mm]", "{:.1f}"),
    ("recovery_time_s", "recovery [s]", "{:.2f}"),
)


def run_case(
    task: str,
    overrides: Mapping[str, Any],
    robot: Any = None,
) -> dict[str, Any]:
    """Run one task with overrides and summarise it.

    Args:
        task: Shipped task name or file.
        overrides: Dotted-key overrides (``{"controller.config.stabilizer": False}``).
        robot: A loaded robot to reuse (``None``: loaded from the task).

    Returns:
        ``fallen``, ``fall_time_s``, ``peak_fz_N`` (ground truth, largest vertical force on a
        sole before the fall, if any), ``peak_fz_meas_N``
        (F/T sensors), ``max_torso_tilt_deg`` (ground truth), ``max_dcm_error_m``,
        ``max_offset_z_mm``, ``recovery_time_s``, ``final_com_error_m`` (ground-truth CoM
        vs the plan's final CoM, horizontal), ``wall_time_s``.
    """
    from wbcomp.runner import run_task

    result = run_task(task, overrides=dict(overrides), robot=robot)
    m = result.metrics
    log = result.log
    peak = 0.0
    t = log["t"]
    fall = m.get("fall_time_s")
    upright = t < fall if fall is not None else np.ones(len(t), dtype=bool)
    for body in ("l_sole", "r_sole"):
        key = f"gt/contact/{body}/force"
        if key in log and upright.any():
            peak = max(peak, float(np.nanmax(log[key][upright, 2])))
    final_err = math.nan
    if "ctrl/com_des" in log and len(log["ctrl/com_des"]):
        final_err = float(np.hypot(*(log["gt/com"][-1, :2] - log["ctrl/com_des"][-1, :2])))
    offset = m.get("max_compliance_offset") or {}
    fz = m.get("peak_fz_N") or {}
    return {
        "fallen": bool(m["fallen"]),
        "fall_time_s": m.get("fall_time_s"),
        "peak_fz_N": peak,
        "peak_fz_meas_N": max(fz.values()) if fz else math.nan,
        "max_torso_tilt_deg": float(m["max_torso_tilt_deg"]),
        "max_dcm_error_m": float(m.get("max_dcm_error_m", math.nan)),
        "max_offset_z_mm": 1000.0 * float(offset.get("z_m", math.nan)),
        "recovery_time_s": m.get("recovery_time_s"),
        "final_com_error_m": final_err,
        "wall_time_s": float(m["wall_time_s"]),
    }


def ablation(
    tasks: Iterable[str] = tuple(ABLATION_TASKS),
    variants: Mapping[str, Mapping[str, Any]] | None = None,
    overrides: Mapping[str, Any] | None = None,
    progress: bool = False,
) -> list[dict[str, Any]]:
    """Each task with the full controller and the variants of :data:`ABLATION_VARIANTS`.

    Args:
        tasks: Names of :data:`ABLATION_TASKS`.
        variants: Variant name -> overrides (default :data:`ABLATION_VARIANTS`).
        overrides: Extra overrides applied to every run (e.g. ``{"duration": 4}``).
        progress: Print one line per run to stderr.

    Returns:
        One row per run (:func:`run_case` plus ``task`` and ``variant``).
    """
    from wbcomp.robot import load_robot

    robot = load_robot("bhr6p")
    rows = []
    for name in tasks:
        task, extra = ABLATION_TASKS[name]
        for variant, ov in (variants or ABLATION_VARIANTS).items():
            row = run_case(task, {**extra, **ov, **(overrides or {})}, robot)
            row.update(task=name, variant=variant)
            if task != "stand_on_obstacle" or not row["max_offset_z_mm"] > 0.0:
                row["recovery_time_s"] = None  # only meaningful for a lift-off with offsets
            rows.append(row)
            if progress:
                print(f"{name:18s} {variant:15s} fallen={row['fallen']}", file=sys.stderr)
    return rows


def sweep(
    heights: Sequence[float] = SWEEP_HEIGHTS,
    positions: Sequence[float] = SWEEP_POSITIONS,
    settings: Sequence[str] = tuple(SWEEP_SETTINGS),
    overrides: Mapping[str, Any] | None = None,
    progress: bool = False,
    shifts: Sequence[float] = (0.0,),
) -> list[dict[str, Any]]:
    """``walk_uneven`` over box heights x box positions, with and without compliance.

    Args:
        heights: Box heights [m] (0: no box).
        positions: Displacements of the box along the path [m].
        settings: Names of :data:`SWEEP_SETTINGS` to run.
        overrides: Extra overrides applied to every run.
        progress: Print one line per run to stderr.
        shifts: Extra displacements of the box [m] each cell is also run with (an
            outcome that hinges on one landing shows as a cell that stands at some shifts
            only; ``(0.0,)``: one run per cell).

    Returns:
        One row per run (:func:`run_case` plus ``height_m``, ``position_m``, ``shift_m``,
        ``setting`` and ``compliance``, the ankle compliance's switch).

    Raises:
        NameLookupError: An unknown setting.
    """
    from wbcomp.robot import load_robot
    from wbcomp.runner.task import load_task

    for name in settings:
        if name not in SWEEP_SETTINGS:
            raise NameLookupError("sweep setting", name, tuple(SWEEP_SETTINGS))
    robot = load_robot("bhr6p")
    base = load_task("walk_uneven").config
    box = base.terrain.boxes[0]
    rows = []
    for h in heights:
        for dx in positions:
            for shift in shifts if h > 0.0 else (0.0,):
                terrain: dict[str, Any] = {"boxes": []}
                if h > 0.0:
                    center = [box.center[0] + dx + shift, box.center[1]]
                    terrain["boxes"] = [{"center": center, "size": list(box.size), "height": h}]
                for name in settings:
                    ov = {"terrain": terrain, **SWEEP_SETTINGS[name]}
                    on = bool(ov.get("controller.config.ankle_compliance", True))
                    row = run_case("walk_uneven", {**ov, **(overrides or {})}, robot)
                    row.update(
                        height_m=float(h),
                        position_m=float(dx),
                        shift_m=float(shift),
                        setting=name,
                        compliance=on,
                    )
                    rows.append(row)
                    if progress:
                        print(
                            f"h={h:.3f} dx={dx:.2f}{shift:+.3f} compliance {name}: "
                            f"fallen={row['fallen']}",
                            file=sys.stderr,
                        )
    return rows


def _cell(row: Mapping[str, Any], key: str, fmt: str) -> str:
    value = row.get(key)
    if key == "fallen":
        t = row.get("fall_time_s")
        return f"yes ({t:.2f})" if value and t is not None else ("yes" if value else "no")
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return fmt.format(value)


def markdown_table(
    rows: Sequence[Mapping[str, Any]], columns: Sequence[tuple[str, str, str]]
) -> str:
    """A markdown table of ``rows`` with ``columns`` = (key, header, format)."""
    lines = [
        "| " + " | ".join(h for _, h, _ in columns) + " |",
        "|" + "|".join("---" for _ in columns) + "|",
    ]
    for row in rows:
        lines.append("| " + " | ".join(_cell(row, k, f) for k, _, f in columns) + " |")
    return "\n".join(lines) + "\n"


def sweep_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Markdown grid of the sweep: one row per height, one column per position and setting.

    A cell is ``ok`` or ``FALL t``, then the peak sole force [N] and torso tilt [deg]; with
    several box shifts per cell, ``k/n up`` and the largest tilt of the upright runs.
    """
    heights = sorted({r["height_m"] for r in rows})
    positions = sorted({r["position_m"] for r in rows})
    names = list(dict.fromkeys(_setting(r) for r in rows))
    order = list(SWEEP_SETTINGS)
    names.sort(key=lambda n: order.index(n) if n in order else len(order))
    cols = [(p, c) for p in positions for c in names]
    head = ["box height"] + [f"+{p:.2f} m, compliance {c}" for p, c in cols]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    index: dict[tuple[float, float, str], list[Mapping[str, Any]]] = {}
    for r in rows:
        index.setdefault((r["height_m"], r["position_m"], _setting(r)), []).append(r)
    for h in heights:
        cells = [f"{100 * h:.1f} cm"]
        for p, c in cols:
            runs = index.get((h, p, c))
            if not runs:
                cells.append("")
                continue
            if len(runs) > 1:  # box shifts: how many stood, their largest tilt
                up = [r for r in runs if not r["fallen"]]
                tilt = f"; {max(r['max_torso_tilt_deg'] for r in up):.1f}°" if up else ""
                cells.append(f"{len(up)}/{len(runs)} up{tilt}")
                continue
            r = runs[0]
            state = f"FALL {r['fall_time_s']:.1f} s" if r["fallen"] else "ok"
            cells.append(f"{state}; {r['peak_fz_N']:.0f} N; {r['max_torso_tilt_deg']:.1f}°")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _setting(row: Mapping[str, Any]) -> str:
    """A sweep row's setting name (rows of older files: from ``compliance``)."""
    name = row.get("setting")
    if isinstance(name, str):
        return name
    return "on" if row.get("compliance", True) else "off"


def sweep_summary(rows: Sequence[Mapping[str, Any]], walked_within: float = 0.15) -> str:
    """One line per setting: box cases (height > 0) upright, and walked to the plan's end.

    Args:
        rows: Rows of :func:`sweep`.
        walked_within: [m] largest final CoM error of a "walked" case.
    """
    lines = []
    names = list(dict.fromkeys(_setting(r) for r in rows))
    for name in names:
        box = [r for r in rows if _setting(r) == name and r["height_m"] > 0.0]
        up = [r for r in box if not r["fallen"]]
        walked = [r for r in up if r["final_com_error_m"] <= walked_within]
        lines.append(
            f"compliance {name}: {len(up)}/{len(box)} box runs upright, {len(walked)} "
            f"within {walked_within:.2f} m of the plan's end (ground truth)"
        )
    return "\n".join(lines) + "\n"


def _write(out: Path, name: str, rows: list[dict[str, Any]], table: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{name}.md").write_text(table)
    clean = json.loads(json.dumps(rows, default=float).replace("NaN", "null"))
    (out / f"{name}.json").write_text(json.dumps(clean, indent=1) + "\n")


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``ablation`` or ``sweep`` with ``--out DIR`` (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m experiments.walking")
    parser.add_argument("experiment", choices=("ablation", "sweep"))
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument("--tasks", nargs="*", default=list(ABLATION_TASKS))
    parser.add_argument("--heights", nargs="*", type=float, default=list(SWEEP_HEIGHTS))
    parser.add_argument("--positions", nargs="*", type=float, default=list(SWEEP_POSITIONS))
    parser.add_argument(
        "--settings", nargs="*", default=list(SWEEP_SETTINGS), help="sweep settings to run"
    )
    parser.add_argument(
        "--shifts",
        nargs="*",
        type=float,
        default=[0.0],
        help="box shifts [m] each cell is run with (e.g. -0.006 -0.003 0 0.003 0.006)",
    )
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    if args.experiment == "ablation":
        rows = ablation(args.tasks, progress=not args.quiet)
        _write(args.out, "ablation", rows, markdown_table(rows, ABLATION_COLUMNS))
    else:
        rows = sweep(
            args.heights,
            args.positions,
            args.settings,
            progress=not args.quiet,
            shifts=args.shifts,
        )
        _write(args.out, "sweep", rows, sweep_table(rows) + "\n" + sweep_summary(rows))
        if not args.quiet:
            print(sweep_summary(rows), end="")
    if not args.quiet:
        print(f"{len(rows)} runs in {time.perf_counter() - start:.0f} s -> {args.out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
