"""Two-phase against single-model protective motions: what the 24 % of the paper depends on.

The paper reports (after its ref. [19]) a 24 % lower chest impact for the motion optimised
on the two-phase model (TIPF until the knees touch, IPF on the knees after) than for a
single-model optimisation. This script optimises the BHR-6P fall of
:func:`wbcomp.falling.protective_motion.fall_problem` four ways:

``two-phase``
    the committed motion's problem (cost: chest and knee impacts, ``knee_weight`` 0.5);
``two-phase, chest only``
    the same with ``knee_weight = 0``;
``single IPF``
    the fixed-length inverted pendulum with flywheel, straight legs pivoting on the toes
    (what ``python -m wbcomp.falling`` compares against);
``single TIPF``
    the telescopic pendulum alone: the legs fold, but the plan ignores the knee touchdown;
``single TIPF, warm``
    the same, with the single IPF optimum (legs held straight, a plan of the TIPF model
    too) among its starts,

and evaluates every plan on its own model and replayed on the two-phase fall (the open-loop
profiles played on the model where the knees do touch, which is what the robot sees). It
prints the chest impact three ways (peak force ``v·sqrt(k·m_eff)``, touchdown speed ``v``,
momentum ``m_eff·v``) and the reductions of the two-phase plans against each baseline.

Command line (a few minutes: four multi-start optimisations)::

    PYTHONPATH=. python -m experiments.falling_two_phase
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from wbcomp.falling.config import ProtectiveMotionConfig
from wbcomp.falling.fall_optimization import FallProblem, optimize_fall
from wbcomp.falling.fall_simulation import FallSimulation
from wbcomp.falling.protective_motion import fall_problem
from wbcomp.falling.wholebody import WholeBodyFallMap

__all__ = ["MEASURES", "chest_measures", "plans", "reductions"]

#: Chest impact measures: key → header.
MEASURES: Mapping[str, str] = {
    "force_N": "chest peak force [N]",
    "speed_mps": "chest speed [m/s]",
    "momentum_Ns": "chest momentum m_eff·v [N·s]",
}


def chest_measures(sim: FallSimulation) -> dict[str, float]:
    """Chest impact measures and the knee force of a simulated fall."""
    ev = sim.events
    return {
        "force_N": ev.chest_force,
        "speed_mps": ev.chest_speed,
        "momentum_Ns": ev.chest_effective_mass * ev.chest_speed,
        "knee_N": ev.knee_force,
        "chest_time_s": ev.chest_time,
    }


def _problems(base: FallProblem) -> dict[str, FallProblem]:
    chest_only = replace(base.settings, knee_weight=0.0)
    return {
        "two-phase": replace(base, two_phase=True),
        "two-phase, chest only": replace(base, two_phase=True, settings=chest_only),
        "single IPF": replace(base, two_phase=False),
        "single TIPF": replace(base, two_phase=False, telescopic=True),
    }


def plans(robot: Any = None) -> dict[str, dict[str, Any]]:
    """Plan → ``{"feasible", "own": measures, "replayed": measures}``."""
    if robot is None:
        from wbcomp.robot import load_robot

        robot = load_robot("bhr6p")
    config = ProtectiveMotionConfig()
    base = fall_problem(WholeBodyFallMap(robot, config), config)
    out = {}
    results = {}
    for name, problem in _problems(base).items():
        results[name] = result = optimize_fall(problem)
        out[name] = {
            "feasible": result.feasible,
            "own": chest_measures(result.simulation),
            "replayed": chest_measures(problem.simulate(result.x, two_phase=True)),
        }
    tipf = _problems(base)["single TIPF"]
    straight = results["single IPF"].x
    l0 = base.model.stand_length
    warm = optimize_fall(tipf, [np.array([l0, straight[1], l0, straight[3], *straight])])
    out["single TIPF, warm"] = {
        "feasible": warm.feasible,
        "own": chest_measures(warm.simulation),
        "replayed": chest_measures(tipf.simulate(warm.x, two_phase=True)),
    }
    return out


def reductions(rows: Mapping[str, Mapping[str, Any]], plan: str) -> dict[str, dict[str, float]]:
    """1 − measure(plan) / measure(baseline) per baseline and evaluation, for ``plan``."""
    own = rows[plan]["own"]
    out = {}
    for base in ("single IPF", "single TIPF", "single TIPF, warm"):
        for where in ("own", "replayed"):
            ref = rows[base][where]
            out[f"{base} ({where})"] = {k: 1.0 - own[k] / ref[k] for k in MEASURES}
    return out


def _table(rows: Mapping[str, Mapping[str, Any]]) -> str:
    head = "| plan | evaluated on | feasible | " + " | ".join(MEASURES.values()) + " | knee [N] |"
    lines = [head, "|---" * (len(MEASURES) + 4) + "|"]
    for name, row in rows.items():
        for where, label in (("own", "its model"), ("replayed", "two-phase fall")):
            m = row[where]
            cells = [f"{m['force_N']:.0f}", f"{m['speed_mps']:.2f}", f"{m['momentum_Ns']:.1f}"]
            lines.append(
                f"| {name} | {label} | {'yes' if row['feasible'] else 'no'} | "
                + " | ".join(cells)
                + f" | {m['knee_N']:.0f} |"
            )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:  # pragma: no cover - report script
    """Print the plans and the reductions."""
    rows = plans()
    print(_table(rows))
    for plan in ("two-phase", "two-phase, chest only"):
        print(f"\nreduction of the {plan} plan (1 - plan / baseline):\n")
        print("| baseline | " + " | ".join(MEASURES) + " |")
        print("|---" * (len(MEASURES) + 1) + "|")
        for base, red in reductions(rows, plan).items():
            print(f"| {base} | " + " | ".join(f"{100 * red[k]:.1f} %" for k in MEASURES) + " |")


if __name__ == "__main__":  # pragma: no cover
    main()
