"""Study files: a grid of task overrides times a plant ensemble, validated into dataclasses.

A study file (``studies/*.yaml``) names the task(s), the axes to vary and the metrics to
tabulate::

    description: Walking over a box across plants.
    tasks: [walk_uneven]
    overrides: {duration: 8.0}             # applied to every cell
    grid:                                  # task overrides, crossed in full
      terrain.boxes.0.height: [0.005, 0.025, 0.04]          # [m]
      terrain.boxes.0.center.0: {offset: [-0.1, 0.0, 0.1]}  # [m] relative to the task's own
    plants:                                # the plant ensemble, also crossed
      sim.backend: [builtin]
      sim.servo.bandwidth: {uniform: [10.0, 40.0]}          # [Hz] a random draw
      sole_stiffness:                      # one axis setting several keys together
        keys: [sim.contact.bodies.l_sole.stiffness, sim.contact.bodies.r_sole.stiffness]
        log_uniform: [2.75e4, 4.4e5]       # [N/m]
    draws: 20                              # random draws (all random axes drawn together)
    seed: 0                                # of the draws
    split: {tuning: {terrain.boxes.0.center.0: [-0.1, 0.1]}}
    metrics: [max_torso_tilt_deg, fall_time_s]
    heatmaps: [{x: terrain.boxes.0.center.0, y: terrain.boxes.0.height, by: sim.backend}]

An axis is named by the dotted task key it sets (or by any name, with ``keys``). Its
values are one of: a list (the shorthand ``KEY: [a, b]``), ``offset``/``scale`` lists
(added to / multiplied with the task's own value at that key), ``cases`` (named sets of
overrides, e.g. the sensor faults of a campaign), or a random draw: ``uniform`` or
``log_uniform`` ``[lo, hi]``, ``integers`` ``[lo, hi]`` (inclusive), or ``choice`` (one of
a list, e.g. time steps that must divide the control period). List axes are crossed
in full; the ``draws`` random draws are crossed with them. ``when`` applies an axis only
in the cells where other list axes have the given values (e.g. a MuJoCo timestep only with
``sim.backend: mujoco``). The verdict of a cell is ``ok``: the run did not fall and did not
fail; with ``ok_when`` (metric -> largest value, e.g. ``{peak_chest_force_N: 0.0}`` for a
fall that must keep the chest off the ground), every listed metric is within its bound
instead of "did not fall".

:func:`load_study` reads and validates a file; a bad field raises a one-line
:class:`~wbcomp.exceptions.ConfigError` naming its dotted path.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import yaml

from ..config import ConfigBase, NonNegative, fail
from ..exceptions import ConfigError

__all__ = [
    "AxisConfig",
    "HeatmapConfig",
    "LoadedStudy",
    "SplitConfig",
    "StudyConfig",
    "load_study",
]

#: Fields of :class:`AxisConfig` that give its values; exactly one is set.
LIST_KINDS = ("values", "offset", "scale", "cases")
RANDOM_KINDS = ("uniform", "log_uniform", "integers", "choice")
#: Pseudo-axis naming the index of a random draw (for ``split``).
DRAW = "draw"


@dataclass(frozen=True)
class AxisConfig(ConfigBase):
    """One axis of a study: the task keys it sets and the values they take.

    Attributes:
        keys: Dotted task keys set to the axis value (default: the axis name itself).
        values: The values (a list axis).
        offset: Added to the task's own value at each key (a list axis).
        scale: Multiplied with the task's own value at each key (a list axis).
        cases: Case name -> dotted task key -> value (a list axis over the names).
        uniform: ``[lo, hi]`` of a uniform random draw.
        log_uniform: ``[lo, hi]`` (both > 0) of a draw uniform in the logarithm.
        integers: ``[lo, hi]`` of a uniform draw of integers, both included.
        choice: Values one of which is drawn, each equally likely.
        when: Other list axis -> value: the axis applies only in the cells where every
            one of them has that value (elsewhere its keys keep the task's values).
    """

    keys: tuple[str, ...] = ()
    values: tuple[Any, ...] | None = None
    offset: tuple[float, ...] | None = None
    scale: tuple[float, ...] | None = None
    cases: dict[str, dict[str, Any]] | None = None
    uniform: tuple[float, float] | None = None
    log_uniform: tuple[float, float] | None = None
    integers: tuple[int, int] | None = None
    choice: tuple[Any, ...] | None = None
    when: dict[str, Any] = field(default_factory=dict)

    @property
    def kind(self) -> str:
        """The field that gives the values (``"values"``, ``"uniform"``...)."""
        return next(k for k in (*LIST_KINDS, *RANDOM_KINDS) if getattr(self, k) is not None)

    @property
    def random(self) -> bool:
        """Whether the axis is a random draw."""
        return self.kind in RANDOM_KINDS

    def _validate(self, path: str) -> None:
        given = [k for k in (*LIST_KINDS, *RANDOM_KINDS) if getattr(self, k) is not None]
        if len(given) != 1:
            kinds = ", ".join((*LIST_KINDS, *RANDOM_KINDS))
            fail(path, f"give exactly one of {kinds} (got {', '.join(given) or 'none'})")
        kind = given[0]
        where = f"{path}.{kind}"
        if kind in (*LIST_KINDS, "choice") and not getattr(self, kind):
            fail(where, "must not be empty")
        if kind == "cases" and self.keys:
            fail(f"{path}.keys", "a cases axis names its keys in each case")
        for i, key in enumerate(self.keys):
            if not key or any(not part for part in key.split(".")):
                fail(f"{path}.keys.{i}", f"expected a dotted task key, got {key!r}")
        if kind in ("uniform", "log_uniform", "integers"):
            lo, hi = getattr(self, kind)
            if not lo <= hi:
                fail(where, f"expected lo <= hi, got [{lo:g}, {hi:g}]")
            if kind == "log_uniform" and not lo > 0:
                fail(where, f"expected lo > 0, got {lo:g}")


@dataclass(frozen=True)
class SplitConfig(ConfigBase):
    """Which cells tune the controller; the others are held out.

    Attributes:
        tuning: Axis name (or ``draw``, the index of a random draw) -> its values in the
            tuning part; a cell is in it when every listed axis has one of its values.
    """

    tuning: dict[str, tuple[Any, ...]] = field(default_factory=dict)


@dataclass(frozen=True)
class HeatmapConfig(ConfigBase):
    """A heat map of the success rate over two list axes.

    Attributes:
        x: Axis along the horizontal (e.g. the box position).
        y: Axis along the vertical (e.g. the box height).
        by: Axis giving one panel per value (e.g. ``sim.backend``); ``None``: one panel.
    """

    x: str
    y: str
    by: str | None = None


@dataclass(frozen=True)
class StudyConfig(ConfigBase):
    """A study (see the module docstring for the file layout).

    Attributes:
        description: One line.
        tasks: Task names or files (a file relative to the study file's folder).
        overrides: Dotted task key -> value applied to every cell.
        grid: Axis name -> axis: the scenario (terrain, pushes...).
        plants: Axis name -> axis: the plant ensemble (backend, servo, contact...).
        draws: Number of random draws of the random axes (0 without any).
        seed: Seed of the random draws.
        split: Tuning and held-out parts (reported separately; none without a rule).
        metrics: Keys of the run metrics to tabulate (a dotted key reaches into a
            mapping, e.g. ``peak_contact_force_N.l_sole``).
        heatmaps: Success-rate heat maps.
        ok_when: Metric (a dotted key as in ``metrics``) -> largest value for the cell to be
            ``ok``; empty: ``ok`` means the run did not fall.
    """

    tasks: tuple[str, ...]
    description: str = ""
    overrides: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, AxisConfig] = field(default_factory=dict)
    plants: dict[str, AxisConfig] = field(default_factory=dict)
    draws: Annotated[int, NonNegative] = 0
    seed: Annotated[int, NonNegative] = 0
    split: SplitConfig = field(default_factory=SplitConfig)
    metrics: tuple[str, ...] = ("max_torso_tilt_deg", "fall_time_s")
    heatmaps: tuple[HeatmapConfig, ...] = ()
    ok_when: dict[str, float] = field(default_factory=dict)

    @property
    def axes(self) -> dict[str, AxisConfig]:
        """Every axis, the grid's first."""
        return {**self.grid, **self.plants}

    def _validate(self, path: str) -> None:
        def at(name: str) -> str:
            return f"{path}.{name}" if path else name

        if not self.tasks:
            fail(at("tasks"), "name at least one task")
        both = sorted(set(self.grid) & set(self.plants))
        if both:
            fail(at(f"plants.{both[0]}"), "the axis is also in grid")
        axes = self.axes
        if DRAW in axes:
            fail(at(f"grid.{DRAW}"), f"{DRAW!r} names the index of a random draw")
        n_random = sum(a.random for a in axes.values())
        if n_random and not self.draws:
            fail(at("draws"), "random axes need draws >= 1")
        if self.draws and not n_random:
            fail(at("draws"), "draws without a random axis (uniform, log_uniform, integers)")
        for section, group in (("grid", self.grid), ("plants", self.plants)):
            for name, axis in group.items():
                _check_when(at(f"{section}.{name}.when"), axis, axes)
        for name in self.split.tuning:
            if name != DRAW and name not in axes:
                fail(at(f"split.tuning.{name}"), f"unknown axis; axes: {', '.join(axes)}")
        for i, heatmap in enumerate(self.heatmaps):
            for part in ("x", "y", "by"):
                name = getattr(heatmap, part)
                if name is not None and (name not in axes or axes[name].random):
                    fail(at(f"heatmaps.{i}.{part}"), f"expected a list axis, got {name!r}")


def _check_when(path: str, axis: AxisConfig, axes: dict[str, AxisConfig]) -> None:
    for name, value in axis.when.items():
        other = axes.get(name)
        if other is None or other.random:
            fail(f"{path}.{name}", "expected a list axis of the study")
        labels = list(other.cases) if other.cases is not None else getattr(other, other.kind)
        if value not in labels:
            fail(f"{path}.{name}", f"{value!r} is not one of the axis values {labels}")


@dataclass(frozen=True)
class LoadedStudy:
    """A validated study and where it came from.

    Attributes:
        config: The study.
        name: Study name (file stem).
        source: File it was read from (``None`` for a mapping).
    """

    config: StudyConfig
    name: str
    source: Path | None

    def task_ref(self, task: str) -> str:
        """Task ``task`` as :func:`~wbcomp.runner.task.load_task` takes it.

        A file name (with a ``/`` or a ``.yaml`` suffix) is taken relative to the study
        file's folder; a bare name is a shipped task.
        """
        if self.source is not None and ("/" in task or task.endswith((".yaml", ".yml"))):
            path = Path(task)
            return str(path if path.is_absolute() else self.source.parent / path)
        return task


def _shorthand(data: Any) -> Any:
    """Turn ``KEY: [values]`` axes into ``KEY: {values: [...]}``."""
    if not isinstance(data, dict):
        return data
    out = dict(data)
    for section in ("grid", "plants"):
        group = out.get(section)
        if isinstance(group, dict):
            out[section] = {
                k: {"values": v} if isinstance(v, list | tuple) else v for k, v in group.items()
            }
    return out


def load_study(study: str | Path | dict[str, Any]) -> LoadedStudy:
    """Read and validate a study file (or mapping).

    Raises:
        ConfigError: Unreadable file, invalid YAML or an invalid field (one line naming
            its dotted path).
    """
    source: Path | None = None
    if isinstance(study, dict):
        data: Any = study
    else:
        source = Path(study)
        try:
            data = yaml.safe_load(source.read_text())
        except OSError as exc:
            raise ConfigError("<file>", f"cannot read: {exc.strerror}", str(source)) from None
        except yaml.YAMLError as exc:
            detail = " ".join(str(exc).split())
            raise ConfigError("<file>", f"invalid YAML: {detail}", str(source)) from None
    if not isinstance(data, dict):
        raise ConfigError("<root>", "a study file must be a mapping", str(source or ""))
    config = StudyConfig.from_dict(_shorthand(data), source=str(source) if source else None)
    name = source.stem if source is not None else "study"
    return LoadedStudy(config=config, name=name, source=source)
