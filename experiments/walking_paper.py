"""The paper as printed, and what each of wbcomp's additions buys (Figs. 7(a), 7(b)).

Each run starts from the ``paper`` preset of the walking controller
(:mod:`wbcomp.walking.paper_preset`: the printed Eqs. (16)-(29) alone, design models
identified on the built-in plant) and adds wbcomp's additions (:data:`ADDITIONS`):

* ``single``: the preset, the preset on the default's design models (``paper_table_i``:
  Table I's weights on the public BHR code base's torque model and wbcomp's z estimate),
  the preset plus each addition alone (on :data:`SINGLE_TASKS`), and the default
  controller;
* ``presets``: the printed laws alone on each set of design models (``paper``: identified
  on the built-in plant, ``paper_mujoco``: identified on MuJoCo, ``paper_table_i``) and
  the default controller;
* ``cumulative``: ``paper_table_i`` plus the first 0, 1, 2, ... additions in the order of
  :data:`ADDITIONS`, stopping at the first set that passes (the smallest prefix that
  works; with all of them it is the default controller).

on ``stand_on_obstacle`` (Fig. 7(a)), ``walk_uneven`` (Fig. 7(b)) and ``walk_flat``, on the
built-in plant and on MuJoCo. A run **passes** when the robot does not fall, walking ends
within :data:`WALKED_WITHIN` of the plan's final CoM (ground truth), and on Fig. 7(a) the
foot offsets recover after the robot is lifted again (a finite ``recovery_time_s``)::

    python -m experiments.walking_paper single --out results/walking_paper
    python -m experiments.walking_paper presets --tasks stand_on_obstacle walk_uneven --out DIR
    python -m experiments.walking_paper cumulative --plants builtin --out results/walking_paper

Additions the stand task does not use (the swing and the walking pattern's) are skipped
there. The table has the verdict, the fall time, the largest torso tilt and peak vertical
sole force (ground truth) and the largest DCM error (controller); see
:func:`experiments.walking.run_case`.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from experiments.walking import _write, markdown_table, run_case
from wbcomp.walking.ankle import AnkleComplianceConfig
from wbcomp.walking.landing import LandingConfig

__all__ = [
    "ADDITIONS",
    "COLUMNS",
    "PLANTS",
    "TASKS",
    "WALKED_WITHIN",
    "cumulative",
    "overrides",
    "presets",
    "single",
]

_DEFAULT = AnkleComplianceConfig()
_C = "controller.config."
_LANDING = LandingConfig()
#: The default swing's rise-hold-fall profile (:func:`wbcomp.walking.swing.foot_trajectories`).
_PROFILE = {
    k: getattr(_LANDING, k)
    for k in ("horizontal_end", "horizontal_start", "rise_end", "fall_start")
}
#: Stages a task file may switch on (``conformation: on``): off unless added.
_STAGES = ("conformation", "leveling", "landing", "dynamics_filter")

#: Addition name -> (section of the controller configuration, its fields) that switch it
#: on over the ``paper`` preset (the values of the default controller). A section is set as
#: a whole mapping (task files switch sections by ``on``, which a dotted key cannot enter).
ADDITIONS: dict[str, tuple[str, dict[str, Any]]] = {
    "rate deadband": (
        "ankle_compliance",
        {
            "rate_deadband": list(_DEFAULT.rate_deadband),
            "rate_error_limit": list(_DEFAULT.rate_error_limit),
        },
    ),
    "f^d scaling": ("ankle_compliance", {"desired_force": _DEFAULT.desired_force}),
    "CoP term": ("ankle_compliance", {"dcm_cop_gain": list(_DEFAULT.dcm_cop_gain)}),
    "foot damping": ("ankle_compliance", {"damping": _DEFAULT.damping}),
    "conformation": ("conformation", {"enabled": True}),
    "swing profile": ("landing", _PROFILE),
    "swing leveling": ("leveling", {"enabled": True}),
    "landing adapter": ("landing", {"enabled": True}),
    "multi-body CoM": ("dynamics_filter", {"enabled": True}),
    "swing ankle relief": ("swing_ankle", {"enabled": True}),
    "sole capacity": ("ankle_compliance", {"cop_margin": _DEFAULT.cop_margin}),
    "z-difference guard": ("ankle_compliance", {"tilt_guard": _DEFAULT.tilt_guard}),
}
#: Additions without effect on a robot that does not step.
WALK_ONLY = (
    "swing profile",
    "swing leveling",
    "landing adapter",
    "multi-body CoM",
    "swing ankle relief",
)
#: Experiments: Fig. 7(a), Fig. 7(b), flat walking.
TASKS: tuple[str, ...] = ("stand_on_obstacle", "walk_uneven", "walk_flat")
#: Tasks :func:`single` adds each addition to.
SINGLE_TASKS: tuple[str, ...] = ("stand_on_obstacle", "walk_uneven")
#: Plants (``sim.backend``).
PLANTS: tuple[str, ...] = ("builtin", "mujoco")
#: Tasks that pass only if the foot offsets recover after the lift-off (Fig. 7(a)-4/5).
RECOVERY_TASKS: tuple[str, ...] = ("stand_on_obstacle",)
#: [m] largest final horizontal CoM error of a walk that passes.
WALKED_WITHIN = 0.15

#: (key, header, format) of the table.
COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("task", "task", "{}"),
    ("plant", "plant", "{}"),
    ("variant", "variant", "{}"),
    ("verdict", "verdict", "{}"),
    ("fallen", "fallen (t [s])", "{}"),
    ("max_torso_tilt_deg", "max tilt [deg]", "{:.2f}"),
    ("peak_fz_N", "peak sole Fz [N]", "{:.0f}"),
    ("max_dcm_error_m", "DCM error [m]", "{:.3f}"),
    ("final_com_error_m", "final CoM error [m]", "{:.3f}"),
    ("recovery_time_s", "offset recovery [s]", "{:.2f}"),
)


def _additions(task: str) -> list[str]:
    return [k for k in ADDITIONS if task.startswith("walk") or k not in WALK_ONLY]


def overrides(preset: str, names: Sequence[str]) -> dict[str, Any]:
    """Dotted-key overrides of the ``preset`` plus the additions ``names``."""
    sections: dict[str, dict[str, Any]] = {s: {"enabled": False} for s in _STAGES}
    for name in names:
        section, fields = ADDITIONS[name]
        sections.setdefault(section, {"enabled": True}).update(fields)
    return {_C + "preset": preset, **{_C + k: v for k, v in sections.items()}}


def _run(task: str, plant: str, variant: str, ov: Mapping[str, Any], robot: Any) -> dict:
    """One run with its verdict (see the module docstring)."""
    row = run_case(task, {"sim.backend": plant, **ov}, robot)
    walked = not task.startswith("walk") or row["final_com_error_m"] <= WALKED_WITHIN
    rec = row["recovery_time_s"]
    recovered = task not in RECOVERY_TASKS or (rec is not None and math.isfinite(rec))
    row.update(task=task, plant=plant, variant=variant)
    row["verdict"] = "pass" if not row["fallen"] and walked and recovered else "FAIL"
    return row


def single(tasks: Sequence[str], plants: Sequence[str], log: Any = None) -> list[dict]:
    """The preset, ``paper_table_i``, the preset plus each addition, and the default.

    Tasks outside :data:`SINGLE_TASKS` get the first two and the default only.
    """
    from wbcomp.robot import load_robot

    robot, rows = load_robot("bhr6p"), []
    for plant in plants:
        for task in tasks:
            variants = {
                "paper": overrides("paper", []),
                "paper_table_i": overrides("paper_table_i", []),
            }
            for name in _additions(task) if task in SINGLE_TASKS else ():
                variants[f"paper + {name}"] = overrides("paper", [name])
            variants["default"] = {}
            for variant, ov in variants.items():
                rows.append(_run(task, plant, variant, ov, robot))
                _progress(rows[-1], log)
    return rows


#: The variants of :func:`presets`: the printed laws on each set of design models.
PRESET_VARIANTS: tuple[str, ...] = ("paper", "paper_mujoco", "paper_table_i")


def presets(tasks: Sequence[str], plants: Sequence[str], log: Any = None) -> list[dict]:
    """Each preset of :data:`PRESET_VARIANTS` and the default controller, per task and plant."""
    from wbcomp.robot import load_robot

    robot, rows = load_robot("bhr6p"), []
    for plant in plants:
        for task in tasks:
            variants = {name: overrides(name, []) for name in PRESET_VARIANTS}
            variants["default"] = {}
            for variant, ov in variants.items():
                rows.append(_run(task, plant, variant, ov, robot))
                _progress(rows[-1], log)
    return rows


def cumulative(tasks: Sequence[str], plants: Sequence[str], log: Any = None) -> list[dict]:
    """``paper_table_i`` plus the first 0, 1, 2, ... additions until a run passes, pruned.

    ``paper_table_i`` is ``paper`` on the default's design models: with every addition it
    is the default controller. Once a prefix passes, each of its additions is dropped in
    turn (the last first) and stays dropped when the run still passes: the set left is one
    no addition of which can be removed (rows marked ``without``).
    """
    from wbcomp.robot import load_robot

    robot, rows = load_robot("bhr6p"), []
    for plant in plants:
        for task in tasks:
            names: list[str] = []
            for name in ["", *_additions(task)]:
                names += [name] if name else []
                rows.append(_run(task, plant, _label(names), _ov(names), robot))
                _progress(rows[-1], log)
                if rows[-1]["verdict"] == "pass":
                    break
            if rows[-1]["verdict"] != "pass":
                continue
            for name in reversed(list(names)):
                fewer = [n for n in names if n != name]
                rows.append(
                    _run(task, plant, f"{_label(fewer)} (without {name})", _ov(fewer), robot)
                )
                _progress(rows[-1], log)
                if rows[-1]["verdict"] == "pass":
                    names = fewer
            rows[-1]["smallest"] = _label(names)
    return rows


def _label(names: Sequence[str]) -> str:
    return " + ".join(["paper_table_i", *names])


def _ov(names: Sequence[str]) -> dict[str, Any]:
    return overrides("paper_table_i", names)


def _progress(row: Mapping[str, Any], log: Any) -> None:
    if log is not None:
        print(f"{row['task']} {row['plant']} {row['variant']}: {row['verdict']}", file=log)
        log.flush()


def main(argv: Sequence[str] | None = None) -> int:
    """Command line: ``single``, ``presets`` or ``cumulative``, ``--out DIR`` (module docstring)."""
    import sys

    parser = argparse.ArgumentParser(prog="python -m experiments.walking_paper")
    parser.add_argument("experiment", choices=("single", "presets", "cumulative"))
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument("--tasks", nargs="*", default=list(TASKS))
    parser.add_argument("--plants", nargs="*", default=list(PLANTS), choices=PLANTS)
    args = parser.parse_args(argv)
    start = time.perf_counter()
    run = {"single": single, "presets": presets, "cumulative": cumulative}[args.experiment]
    rows = run(args.tasks, args.plants, log=sys.stderr)
    table = markdown_table(rows, COLUMNS)
    _write(args.out, f"{args.experiment}_{'_'.join(args.plants)}", rows, table)
    print(table, end="")
    for row in rows:
        if "smallest" in row:
            print(f"smallest set, {row['task']} on {row['plant']}: {row['smallest']}")
    print(f"{len(rows)} runs in {time.perf_counter() - start:.0f} s -> {args.out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
