"""The paper's experiments on every available plant, as one results file and its tables.

:func:`run_report` runs each :data:`EXPERIMENTS` task (Fig. 7a ``stand_on_obstacle``,
Fig. 7b ``walk_uneven``, Fig. 8a ``arm_lowering``, Fig. 8b ``fall_forward``, and the other
shipped tasks ``walk_flat``, ``walk_ramp``, ``walk_rough``, ``stand_flat`` and ``drop``) on
each plant the task files accept (:func:`available_plants`: the built-in simulator always,
MuJoCo when ``sim.backend=mujoco`` is a valid override) and returns a plain dictionary,
written as
``docs/results.json`` by ``wbcomp report``: per experiment and plant the verdict, the
headline metric and the conditions of the run, beside what the paper reports for the same
experiment (each labelled with its source).

:func:`render_results` turns that dictionary into the Markdown block of the README (the
results table and an example console output) and :func:`replace_block` puts it between
the ``<!-- results:begin -->`` and ``<!-- results:end -->`` markers. Rendering runs no
simulation, so a test can check that the README matches the results file.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..exceptions import ConfigError, ParameterError

__all__ = [
    "BEGIN",
    "END",
    "EXPERIMENTS",
    "PLANTS",
    "Experiment",
    "Headline",
    "available_plants",
    "plant_overrides",
    "render_results",
    "replace_block",
    "run_report",
]

#: Markers of the generated block in README.md.
BEGIN = "<!-- results:begin -->"
END = "<!-- results:end -->"

#: Plant name -> the task override that selects it (``()``: the task file's default).
PLANTS: dict[str, tuple[str, ...]] = {
    "builtin": (),
    "mujoco": ("sim.backend=mujoco",),
}

#: Plant name -> the Python package it needs.
_PLANT_PACKAGES = {"mujoco": "mujoco"}

#: Plant name -> how the table names it.
_PLANT_LABELS = {"builtin": "built-in", "mujoco": "MuJoCo"}


@dataclass(frozen=True)
class Headline:
    """One metric of ``metrics.json`` shown in the results table.

    Attributes:
        key: Metric key in ``metrics.json``.
        label: How the table names it.
        unit: Unit shown.
        scale: Factor from the metric's SI value to the unit shown.
        digits: Decimals shown.
    """

    key: str
    label: str
    unit: str
    scale: float = 1.0
    digits: int = 1


@dataclass(frozen=True)
class Experiment:
    """A paper experiment and how its outcome is judged.

    Attributes:
        task: Shipped task name.
        figure: The paper's figure (``""``: not a figure of the paper).
        paper: What the paper reports for it, in one phrase.
        source: Where the paper says so.
        values: The conditions the paper gives (``obstacle_height_m`` [m], ``speed_kmh``
            [km/h]), compared with those of the run.
        judge: ``metrics -> (passed, words)``: whether the run did what the experiment
            shows, and the verdict in words.
        headlines: The metrics shown, first the headline.
    """

    task: str
    figure: str
    paper: str
    source: str
    judge: Callable[[Mapping[str, Any]], tuple[bool, str]]
    headlines: tuple[Headline, ...]
    values: tuple[tuple[str, float], ...] = ()


def _stands(m: Mapping[str, Any]) -> tuple[bool, str]:
    return (True, "stands") if not m.get("fallen", True) else (False, "falls")


def _walks(m: Mapping[str, Any]) -> tuple[bool, str]:
    return (True, "walks the plan") if not m.get("fallen", True) else (False, "falls")


def _arms_yield(m: Mapping[str, Any]) -> tuple[bool, str]:
    """Fig. 8a: the hands, held by the yielding arms, and the chest stay off the ground."""
    if m.get("peak_chest_force_N"):
        return False, "chest on the ground"
    if m.get("peak_hand_force_N") or m.get("fallen", True):
        return False, "hands on the ground"
    return True, "arms yield, hands and chest off the ground"


def _lands_on_hands(m: Mapping[str, Any]) -> tuple[bool, str]:
    """Fig. 8b: the robot comes to rest on knees and hands, the chest off the ground."""
    if m.get("peak_chest_force_N") != 0.0:
        return False, "chest hits the ground"
    if not m.get("came_to_rest", False):
        return False, "chest off the ground, not at rest"
    return True, "lands on knees and hands, chest off the ground"


_TILT = Headline("max_torso_tilt_deg", "max torso tilt", "°", 1.0, 2)
_DCM = Headline("max_dcm_error_m", "max DCM error", "cm", 100.0, 1)
_HAND = Headline("peak_hand_force_N", "peak hand force", "N", 1.0, 0)
_CHEST = Headline("peak_chest_force_N", "peak chest force", "N", 1.0, 0)
_PENETRATION = Headline("max_penetration_m", "max penetration", "mm", 1000.0, 1)

#: The experiments of the report, in the order of the table.
EXPERIMENTS: tuple[Experiment, ...] = (
    Experiment(
        "stand_on_obstacle",
        "Fig. 7a",
        "lowered with one foot on an unknown box, stands; the foot recovers when lifted",
        "paper, Sec. V-B",
        _stands,
        (_TILT, Headline("recovery_time_s", "foot offset recovery", "s", 1.0, 2)),
        (("obstacle_height_m", 0.025),),
    ),
    Experiment(
        "walk_uneven",
        "Fig. 7b",
        "walks over an unknown obstacle",
        "paper, Sec. V-B",
        _walks,
        (_TILT, _DCM),
        (("obstacle_height_m", 0.025), ("speed_kmh", 1.35)),
    ),
    Experiment(
        "walk_flat",
        "",
        "the gait of Fig. 7b on flat ground",
        "paper, Sec. V-B, Fig. 7b",
        _walks,
        (_TILT, _DCM),
        (("speed_kmh", 1.35),),
    ),
    Experiment(
        "walk_ramp",
        "",
        "walks blind up a ramp onto a plateau and down again",
        "not an experiment of the paper",
        _walks,
        (_TILT, _DCM),
    ),
    Experiment(
        "arm_lowering",
        "Fig. 8a",
        "kneeling, lowered to the ground: the arms yield compliantly",
        "paper, Sec. V-B",
        _arms_yield,
        (_HAND, Headline("max_arm_offset_rad", "max arm offset", "°", math.degrees(1.0), 1)),
    ),
    Experiment(
        "fall_forward",
        "Fig. 8b",
        "pushed on the back, lands on the hands and lies on the ground without damage",
        "paper, Sec. V-B",
        _lands_on_hands,
        (_HAND, _CHEST),
    ),
    Experiment(
        "walk_rough",
        "",
        "walks blind over a seeded field of small blocks",
        "not an experiment of the paper",
        _walks,
        (_TILT, _PENETRATION),
        (("speed_kmh", 1.35),),
    ),
    Experiment(
        "stand_flat",
        "",
        "stands still on flat ground",
        "not an experiment of the paper",
        _stands,
        (_TILT, _PENETRATION),
    ),
    Experiment(
        "drop",
        "",
        "released above the ground while the arms swing, lands and stands",
        "not an experiment of the paper",
        _stands,
        (_TILT, _PENETRATION),
    ),
)


def plant_overrides(plant: str) -> tuple[str, ...]:
    """The task overrides that select ``plant``.

    Raises:
        ParameterError: ``plant`` is not one of :data:`PLANTS`.
    """
    if plant not in PLANTS:
        raise ParameterError("plant", plant, f"must be one of {', '.join(PLANTS)}")
    return PLANTS[plant]


def available_plants(task: str = "walk_flat") -> dict[str, str | None]:
    """Plant name -> ``None`` if the task files accept it, else the one-line reason.

    A plant is available when the package it needs is installed and its override
    (:data:`PLANTS`) loads on ``task``; so MuJoCo appears as soon as the task files know
    ``sim.backend``.
    """
    from .task import load_task

    status: dict[str, str | None] = {}
    for plant, overrides in PLANTS.items():
        package = _PLANT_PACKAGES.get(plant)
        if package is not None and importlib.util.find_spec(package) is None:
            status[plant] = f"the {package!r} package is not installed"
            continue
        try:
            load_task(task, list(overrides))
            status[plant] = None
        except (ConfigError, ImportError) as exc:
            status[plant] = str(exc)
    return status


def _conditions(result: Any) -> dict[str, float]:
    """Conditions of the run the paper gives: obstacle height [m], walking speed [km/h]."""
    out: dict[str, float] = {}
    boxes = result.task.terrain.boxes
    if boxes:
        out["obstacle_height_m"] = max(float(b.height) for b in boxes)
    walking = (result.task.controller.config or {}).get("walking") or {}
    if isinstance(walking, Mapping) and {"step_length", "step_time"} <= set(walking):
        out["speed_kmh"] = 3.6 * float(walking["step_length"]) / float(walking["step_time"])
    return out


def _finite(x: Any) -> float | None:
    if isinstance(x, bool) or not isinstance(x, int | float):
        return None
    return float(x) if math.isfinite(x) else None


def run_entry(experiment: Experiment, result: Any) -> dict[str, Any]:
    """The results-file entry of one run (``result``: a :class:`~wbcomp.runner.RunResult`)."""
    m = result.metrics
    ok, words = experiment.judge(m)
    return {
        "verdict": "pass" if ok else "fail",
        "verdict_text": words,
        "fallen": bool(m.get("fallen")),
        "fall_time_s": _finite(m.get("fall_time_s")),
        "metrics": {h.key: _finite(m.get(h.key)) for h in experiment.headlines},
        "conditions": _conditions(result),
    }


def run_report(
    plants: Sequence[str] | None = None,
    experiments: Sequence[Experiment] = EXPERIMENTS,
    console: Callable[[Any], str] | None = None,
    example: str = "stand_on_obstacle",
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run every experiment on every plant and collect the results file's content.

    Args:
        plants: Plants to run (default: every one :func:`available_plants` accepts).
        experiments: The experiments.
        console: ``RunResult -> str``, the console summary stored as the example output.
        example: Task whose run (built-in plant, after the others) is the example output.
        progress: Called with ``"task on plant"`` before each run.

    Returns:
        The results dictionary (see the module docstring).
    """
    from .._version import __version__
    from .run import run_task

    status = available_plants()
    chosen = [p for p, why in status.items() if why is None] if plants is None else list(plants)
    for plant in chosen:
        if status.get(plant, "unknown plant") is not None:
            raise ConfigError("plant", f"{plant!r} is not available: {status.get(plant)}")
    results: dict[str, Any] = {
        "generated_by": "wbcomp report",
        "wbcomp_version": __version__,
        "plants": chosen,
        "unavailable_plants": {p: why for p, why in status.items() if why is not None},
        "experiments": [],
    }
    for exp in experiments:
        entry: dict[str, Any] = {
            "task": exp.task,
            "figure": exp.figure,
            "paper": {"text": exp.paper, "source": exp.source, "values": dict(exp.values)},
            "headlines": [h.__dict__ for h in exp.headlines],
            "runs": {},
        }
        for plant in chosen:
            if progress is not None:
                progress(f"{exp.task} on {plant}")
            result = run_task(exp.task, overrides=list(plant_overrides(plant)))
            entry["runs"][plant] = run_entry(exp, result)
        results["experiments"].append(entry)
    if console is not None:
        # Run again once every kernel is compiled, so that the timing shown is the task's.
        results["example"] = {
            "command": f"wbcomp run {example}",
            "output": console(run_task(example)),
        }
    return results


def _metric_text(h: Mapping[str, Any], value: float | None) -> str:
    if value is None:
        return "–"
    return f"{value * h['scale']:.{h['digits']}f} {h['unit']}".replace(" °", "°")


def _condition_text(conditions: Mapping[str, float]) -> str:
    parts = []
    if "obstacle_height_m" in conditions:
        parts.append(f"box {100 * conditions['obstacle_height_m']:.1f} cm")
    if "speed_kmh" in conditions:
        parts.append(f"{conditions['speed_kmh']:.2f} km/h")
    return ", ".join(parts)


def _run_text(entry: Mapping[str, Any], run: Mapping[str, Any]) -> str:
    """One plant's cell: the verdict, the fall time if any, and the headline metrics."""
    verdict = ("✓ " if run["verdict"] == "pass" else "✗ ") + run["verdict_text"]
    if run["fallen"] and run["fall_time_s"] is not None:
        at = f"{run['fall_time_s']:.2f} s"
        verdict += f" at {at}" if run["verdict_text"] == "falls" else f" (falls at {at})"
    metrics = ", ".join(
        f"{h['label']} {_metric_text(h, run['metrics'].get(h['key']))}" for h in entry["headlines"]
    )
    return f"{verdict}: {metrics}"


def _table(results: Mapping[str, Any]) -> list[str]:
    plants = list(results["plants"])
    lines = [
        "| task | the paper | " + " | ".join(_PLANT_LABELS.get(p, p) for p in plants) + " |",
        "|---" * (2 + len(plants)) + "|",
    ]
    for entry in results["experiments"]:
        name = f"{entry['figure']} `{entry['task']}`".strip()
        given = _condition_text(entry["paper"].get("values") or {})
        source = entry["paper"]["source"]
        paper = f"{entry['paper']['text']} ({given + '; ' if given else ''}{source})"
        runs = entry["runs"]
        ran = next(iter(runs.values()), None)
        cond = _condition_text(ran["conditions"]) if ran else ""
        name += f", {cond}" if cond else ""
        cells = [_run_text(entry, runs[p]) if p in runs else "–" for p in plants]
        lines.append(f"| {name} | {paper} | " + " | ".join(cells) + " |")
    return lines


def render_results(results: Mapping[str, Any]) -> str:
    """The README's generated block (without the markers): the table and the example output."""
    lines = _table(results)
    missing = results.get("unavailable_plants") or {}
    if missing:
        names = ", ".join(_PLANT_LABELS.get(p, p) for p in missing)
        lines += ["", f"Plants not available to this run of `wbcomp report`: {names}."]
    example = results.get("example")
    if example:
        lines += [
            "",
            f"`{example['command']}` prints:",
            "",
            "```text",
            f"$ {example['command']}",
            example["output"],
            "```",
        ]
    return "\n".join(lines)


def replace_block(text: str, block: str) -> str:
    """``text`` with the part between :data:`BEGIN` and :data:`END` replaced by ``block``.

    Raises:
        ConfigError: The markers are missing or out of order.
    """
    start, stop = text.find(BEGIN), text.find(END)
    if start < 0 or stop < start:
        raise ConfigError("README.md", f"needs the markers {BEGIN} ... {END}, in this order")
    return f"{text[: start + len(BEGIN)]}\n{block}\n{text[stop:]}"
