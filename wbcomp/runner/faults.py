"""Fault campaign: run a task once per sensor fault and tabulate what survives.

:func:`run_fault_campaign` (CLI: ``wbcomp faults TASK``) runs the task unchanged
(``none``), then once under each fault of :func:`standard_faults`, each fault alone,
with the simulator's sensor models (:mod:`wbcomp.sim.sensors`) and command delay
(``sim.command_delay``). Every run goes through the safety layer
(:mod:`wbcomp.runner.safety`) as usual. The result is a table (:class:`FaultCampaign`,
markdown and JSON): fault, fallen or not (and when), largest torso tilt, peak contact
forces under the soles and on any other body (knees, hands, chest), final base
position, and the safety-layer events.

**Full scale.** F/T noise is given in percent of the full scale of BHR-6P's ankle
sensors, taken as :data:`FT_FULL_SCALE_FORCE` = 1000 N (about twice the robot's weight)
and :data:`FT_FULL_SCALE_TORQUE` = 100 N·m: 1 % is σ = 10 N and 1 N·m per component.

**The faults** (``fault_time`` t_f defaults to 40 % of the task duration):

============================  ==========================================================
``ft_noise_1pct``/``3pct``    white noise on both F/T sensors, σ = 1 % / 3 % full scale
``ft_bias_pos``/``neg``       both F/T sensors +20 N / −20 N on every force component and
                              +2 / −2 N·m on every torque component
``ft_bias_split``             left sensor +20 N, +2 N·m; right sensor −20 N, −2 N·m
``ft_spikes``                 1000 N single-sample spikes on both force channels, random
                              component and sign, 1 per second on average per sensor,
                              plus one on each sensor at t_f
``ft_spikes_z``               the same on the vertical component only
``<sensor>_dropout_nan``      one sensor (``l_ft``, ``r_ft``, ``imu``, ``encoders``) reports
                              NaN for 50 ms from t_f
``<sensor>_dropout_stale``    the same sensor repeats its last sample for 50 ms from t_f
``imu_noise``                 IMU white noise: orientation σ = 0.01 rad, angular velocity
                              σ = 0.05 rad/s, specific force σ = 0.2 m/s²
``imu_bias``                  IMU bias: orientation +1° about x and y, angular velocity
                              +0.01 rad/s and specific force +0.1 m/s² on every axis
``latency_1``/``latency_2``   commands applied 1 / 2 control periods late
============================  ==========================================================

``quick`` shortens every run to :data:`QUICK_DURATION` (for tests and smoke checks).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import (
    ConfigError,
    ControlError,
    NameLookupError,
    ParameterError,
    SimulationError,
)
from .task import LoadedTask, TaskConfig, load_task

__all__ = [
    "FT_FULL_SCALE_FORCE",
    "FT_FULL_SCALE_TORQUE",
    "QUICK_DURATION",
    "FaultCampaign",
    "FaultCase",
    "FaultResult",
    "run_fault_campaign",
    "standard_faults",
]

#: [N] full scale of the ankle F/T sensors' force channels (noise is given in % of it).
FT_FULL_SCALE_FORCE = 1000.0
#: [N·m] full scale of the ankle F/T sensors' torque channels.
FT_FULL_SCALE_TORQUE = 100.0
#: [s] duration of every run of a ``quick`` campaign.
QUICK_DURATION = 1.0
#: [s] length of the dropout windows.
DROPOUT_DURATION = 0.05
#: Bodies whose peak force the table shows in columns of their own.
SOLES = ("l_sole", "r_sole")


@dataclass(frozen=True)
class FaultCase:
    """One fault of the campaign.

    Attributes:
        name: Short name (table row).
        description: One line.
        overrides: Dotted task key -> value applied to the task (see
            :func:`~wbcomp.runner.task.apply_overrides`).
    """

    name: str
    description: str
    overrides: Mapping[str, Any] = field(default_factory=dict)


def standard_faults(fault_time: float) -> tuple[FaultCase, ...]:
    """The faults of the campaign (module docstring), the no-fault baseline first.

    Args:
        fault_time: [s] start of the dropouts and time of the scheduled spikes.
    """
    if not (isinstance(fault_time, int | float) and math.isfinite(fault_time) and fault_time >= 0):
        raise ConfigError("fault_time", f"expected a finite number >= 0 [s], got {fault_time!r}")
    t = float(fault_time)
    return (
        FaultCase("none", "no fault (baseline)"),
        *_ft_faults(t),
        *_dropout_faults(t),
        *_imu_faults(),
        *_latency_faults(),
    )


def _both_ft(**per_sensor: Any) -> dict[str, Any]:
    """Overrides setting ``per_sensor`` (key under ``sensors.<ft>``) on both F/T sensors."""
    out: dict[str, Any] = {}
    for sensor in ("l_ft", "r_ft"):
        for key, value in per_sensor.items():
            out[f"sensors.{sensor}.{key}"] = value
    return out


def _ft_faults(t: float) -> list[FaultCase]:
    """F/T noise, biases and spikes (one scheduled at ``t`` [s])."""
    cases = []
    for pct in (1, 3):
        f, tau = pct / 100 * FT_FULL_SCALE_FORCE, pct / 100 * FT_FULL_SCALE_TORQUE
        cases.append(
            FaultCase(
                f"ft_noise_{pct}pct",
                f"F/T noise {pct} % full scale (σ {f:g} N, {tau:g} N·m), both sensors",
                _both_ft(**{"force.noise_std": f, "torque.noise_std": tau}),
            )
        )
    for sign, name in ((1, "pos"), (-1, "neg")):
        cases.append(
            FaultCase(
                f"ft_bias_{name}",
                f"F/T bias {20 * sign:+d} N, {2 * sign:+d} N·m on every axis, both sensors",
                _both_ft(**{"force.bias": 20.0 * sign, "torque.bias": 2.0 * sign}),
            )
        )
    cases.append(
        FaultCase(
            "ft_bias_split",
            "F/T bias +20 N, +2 N·m (left) and -20 N, -2 N·m (right)",
            {
                "sensors.l_ft.force.bias": 20.0,
                "sensors.l_ft.torque.bias": 2.0,
                "sensors.r_ft.force.bias": -20.0,
                "sensors.r_ft.torque.bias": -2.0,
            },
        )
    )
    spikes = {"force.spike_magnitude": 1000.0, "force.spike_rate": 1.0, "force.spike_times": [t]}
    cases.append(
        FaultCase(
            "ft_spikes",
            f"1000 N single-sample force spikes, random axis, 1/s + one at {t:g} s, both sensors",
            _both_ft(**spikes),
        )
    )
    cases.append(
        FaultCase(
            "ft_spikes_z",
            f"1000 N single-sample vertical force spikes, 1/s + one at {t:g} s, both sensors",
            _both_ft(**spikes, **{"force.spike_axis": 2}),
        )
    )
    return cases


def _dropout_faults(t: float) -> list[FaultCase]:
    """Each sensor reporting NaN, or repeating its last sample, for a while from ``t`` [s]."""
    window = {"start": t, "duration": DROPOUT_DURATION}
    ms = round(1000 * DROPOUT_DURATION)
    return [
        FaultCase(
            f"{sensor}_dropout_{mode}",
            f"{sensor} {text} for {ms} ms from {t:g} s",
            {f"sensors.{sensor}.dropout": [{**window, "mode": mode}]},
        )
        for sensor in ("l_ft", "r_ft", "imu", "encoders")
        for mode, text in (("nan", "reports NaN"), ("stale", "repeats its last sample"))
    ]


def _imu_faults() -> list[FaultCase]:
    """IMU noise and bias."""
    deg = math.radians(1.0)
    return [
        FaultCase(
            "imu_noise",
            "IMU noise σ 0.01 rad, 0.05 rad/s, 0.2 m/s²",
            {
                "sensors.imu.orientation.noise_std": 0.01,
                "sensors.imu.angular_velocity.noise_std": 0.05,
                "sensors.imu.linear_acceleration.noise_std": 0.2,
            },
        ),
        FaultCase(
            "imu_bias",
            "IMU bias 1° roll and pitch, 0.01 rad/s, 0.1 m/s²",
            {
                "sensors.imu.orientation.bias": [deg, deg, 0.0],
                "sensors.imu.angular_velocity.bias": 0.01,
                "sensors.imu.linear_acceleration.bias": 0.1,
            },
        ),
    ]


def _latency_faults() -> list[FaultCase]:
    """Control latency of one and two periods."""
    return [
        FaultCase(
            f"latency_{n}",
            f"control latency {n} period{'s' if n > 1 else ''}",
            {"sim.command_delay": n},
        )
        for n in (1, 2)
    ]


@dataclass(frozen=True)
class FaultResult:
    """One row of the campaign table.

    Attributes:
        case: The fault.
        fallen: The run fell (runner criteria), or stopped with an error (the simulation
            diverged, or the controller failed with ``safety.on_exception: raise``).
        fall_time_s: [s] when it fell (``None`` if it did not).
        max_torso_tilt_deg: [deg] largest torso tilt from vertical (ground truth).
        peak_force_N: [N] peak contact force by body.
        final_base_position_m: (3,) [m] base position at the end.
        safety_events: Safety-layer event counts by kind (``faults`` of metrics.json).
        com_deviation_m: [m] largest horizontal distance between the CoM of this run and
            that of the baseline run at the same instant, up to the time either of them
            fell; over the whole run if the baseline itself falls (a fall task);
            ``nan`` without a baseline.
        error: The error that stopped the run (e.g. a diverged simulation), if any.
        metrics: The run's complete ``metrics.json`` content (empty on error).
    """

    case: FaultCase
    fallen: bool
    fall_time_s: float | None
    max_torso_tilt_deg: float
    peak_force_N: dict[str, float]
    final_base_position_m: tuple[float, ...]
    safety_events: dict[str, int]
    com_deviation_m: float = math.nan
    error: str | None = None
    metrics: dict[str, Any] = field(default_factory=dict)

    @property
    def latched_time_s(self) -> float | None:
        """[s] when the safety layer latched its safe mode, else ``None``.

        The robot then only holds its last safe command: it did not fall, but it did not
        cope either.
        """
        safety = self.metrics.get("safety")
        t = safety.get("latched_time_s") if isinstance(safety, Mapping) else None
        return None if t is None else float(t)

    @property
    def coped(self) -> bool:
        """Neither fell nor ended latched in the safe mode."""
        return not self.fallen and self.latched_time_s is None

    def peak_pair(self, part: str) -> float | None:
        """[N] larger peak force of ``l_<part>`` and ``r_<part>`` (``None`` if neither)."""
        values = [
            self.peak_force_N[k] for k in (f"l_{part}", f"r_{part}") if k in self.peak_force_N
        ]
        return max(values) if values else None

    @property
    def peak_other_N(self) -> float:
        """[N] largest peak force on a body other than the soles (knees, hands, chest)."""
        others = [v for k, v in self.peak_force_N.items() if k not in SOLES]
        return max(others, default=0.0)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (JSON)."""
        return {
            "fault": self.case.name,
            "description": self.case.description,
            "overrides": dict(self.case.overrides),
            "fallen": self.fallen,
            "fall_time_s": self.fall_time_s,
            "max_torso_tilt_deg": self.max_torso_tilt_deg,
            "peak_force_N": dict(self.peak_force_N),
            "peak_other_N": self.peak_other_N,
            "final_base_position_m": list(self.final_base_position_m),
            "safety_events": dict(self.safety_events),
            "com_deviation_m": self.com_deviation_m,
            "error": self.error,
            "metrics": self.metrics,
        }


def _fmt(x: float | None, digits: int = 1) -> str:
    if x is None or not math.isfinite(x):
        return "-"
    return f"{x:.{digits}f}"


@dataclass(frozen=True)
class FaultCampaign:
    """Results of :func:`run_fault_campaign`.

    Attributes:
        task: Task name.
        duration: [s] simulated duration of every run.
        fault_time: [s] start of the dropouts / scheduled spikes.
        seed: Task seed.
        quick: Whether the runs were shortened.
        results: One row per fault, the baseline first.
    """

    task: str
    duration: float
    fault_time: float
    seed: int
    quick: bool
    results: tuple[FaultResult, ...]

    @property
    def survived(self) -> tuple[str, ...]:
        """Faults under which the robot did not fall and did not end latched in safe mode."""
        return tuple(r.case.name for r in self.results if r.coped)

    @property
    def failed(self) -> tuple[str, ...]:
        """Faults under which the robot fell, stopped with an error or latched in safe mode.

        A frozen robot holding its last safe command is not a survivor.
        """
        return tuple(r.case.name for r in self.results if not r.coped)

    def to_dict(self) -> dict[str, Any]:
        """Plain-data form (``faults.json``)."""
        return {
            "task": self.task,
            "duration_s": self.duration,
            "fault_time_s": self.fault_time,
            "seed": self.seed,
            "quick": self.quick,
            "ft_full_scale": {"force_N": FT_FULL_SCALE_FORCE, "torque_Nm": FT_FULL_SCALE_TORQUE},
            "survived": len(self.survived),
            "total": len(self.results),
            "results": [r.to_dict() for r in self.results],
        }

    def to_markdown(self) -> str:
        """The table in markdown (``faults.md``).

        Columns: fault; fallen (and when); largest torso tilt; CoM deviation from the
        baseline (until either run fell, or the whole run if the baseline falls); peak
        contact force under each sole, on the knees, hands and chest (largest of the
        pair); the controller's fall detection time when it reports one
        (``detection_time_s``); final base x; safety-layer events.
        """
        head = (
            f"Fault campaign `{self.task}`: {self.duration:g} s per run, faults at "
            f"{self.fault_time:g} s, seed {self.seed}{' (quick)' if self.quick else ''}; "
            f"survived {len(self.survived)}/{len(self.results)} (not fallen, no latched "
            "safe mode)."
        )
        detect = any("detection_time_s" in r.metrics for r in self.results)
        cols = [
            "fault",
            "fallen",
            "max tilt [deg]",
            "CoM dev. [mm]",
            "l_sole [N]",
            "r_sole [N]",
            "knees [N]",
            "hands [N]",
            "chest [N]",
        ]
        cols += ["fall detected [s]"] if detect else []
        cols += ["final x [m]", "safety events"]
        align = ["---", "---"] + ["---:"] * (len(cols) - 3) + ["---"]
        lines = [head, "", "| " + " | ".join(cols) + " |", "|" + "|".join(align) + "|"]
        for r in self.results:
            if r.error is not None:
                fallen = f"**error**: {r.error}"
            elif r.fallen:
                fallen = f"**yes** ({_fmt(r.fall_time_s, 2)} s)"
            elif r.latched_time_s is not None:
                fallen = f"no, **safe mode latched** ({_fmt(r.latched_time_s, 2)} s)"
            else:
                fallen = "no"
            events = ", ".join(f"{k} {v}" for k, v in r.safety_events.items() if v) or "0"
            x = r.final_base_position_m[0] if r.final_base_position_m else None
            cells = [
                r.case.name,
                fallen,
                _fmt(r.max_torso_tilt_deg, 2),
                _fmt(1e3 * r.com_deviation_m, 1),
                _fmt(r.peak_force_N.get("l_sole"), 0),
                _fmt(r.peak_force_N.get("r_sole"), 0),
                _fmt(r.peak_pair("knee"), 0),
                _fmt(r.peak_pair("hand"), 0),
                _fmt(r.peak_force_N.get("chest"), 0),
            ]
            if detect:
                cells.append(_fmt(r.metrics.get("detection_time_s"), 3))
            cells += [_fmt(x, 3), events]
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines) + "\n"


def _atomic_write(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _row(case: FaultCase, metrics: Mapping[str, Any], com_deviation: float) -> FaultResult:
    return FaultResult(
        case=case,
        fallen=bool(metrics["fallen"]),
        fall_time_s=metrics["fall_time_s"],
        max_torso_tilt_deg=float(metrics["max_torso_tilt_deg"]),
        peak_force_N={k: float(v) for k, v in metrics["peak_contact_force_N"].items()},
        final_base_position_m=tuple(float(x) for x in metrics["final_base_position_m"]),
        safety_events={k: int(v) for k, v in metrics.get("faults", {}).items()},
        com_deviation_m=com_deviation,
        metrics=dict(metrics),
    )


def run_fault_campaign(
    task: str | Path | Mapping[str, Any],
    out_dir: str | Path | None = None,
    *,
    quick: bool = False,
    fault_time: float | None = None,
    only: Sequence[str] = (),
    overrides: Sequence[str] | Mapping[str, Any] = (),
    seed: int | None = None,
    robot: Any = None,
    progress: Callable[[FaultResult], None] | None = None,
) -> FaultCampaign:
    """Run ``task`` under every fault of :func:`standard_faults` and tabulate.

    Args:
        task: Task file, shipped task name or mapping.
        out_dir: If given, write ``faults.md`` and ``faults.json`` there (each file
            atomically, once every run is done).
        quick: Shorten every run to :data:`QUICK_DURATION` (if the task is longer).
        fault_time: [s] start of the dropouts / scheduled spikes (default: 40 % of the
            duration, on a control tick); must lie within the duration.
        only: Run only these faults (names of :func:`standard_faults`); the baseline
            ``none`` always runs (the CoM deviation is measured from it).
        overrides: ``"dotted.key=value"`` strings applied to the task before the faults.
        seed: Replaces the task seed.
        robot: An already loaded robot.
        progress: Called with each row as soon as its run is done.

    Returns:
        The :class:`FaultCampaign`.

    Raises:
        ParameterError: An argument of the wrong kind (``only`` a single string).
        ConfigError, NameLookupError: Invalid task, override, fault time or fault name
            (checked before any run), or an invalid controller configuration (raised by
            the first run); nothing is written then.
    """
    from ..robot import load_robot

    base: LoadedTask = load_task(task, overrides, seed)
    cfg = base.config
    duration = min(cfg.duration, QUICK_DURATION) if quick else cfg.duration
    at = _fault_time(fault_time, duration, cfg.sim.dt)
    cases = _select(standard_faults(at), only)
    data = {**cfg.to_dict(), "duration": duration}
    # validate every case and the output folder before running any
    loaded = [load_task(data, dict(c.overrides)).config for c in cases]
    out = _out_folder(out_dir)
    robot = robot if robot is not None else load_robot(cfg.robot)
    results = _run_cases(cases, loaded, robot, progress)
    campaign = FaultCampaign(
        task=base.name,
        duration=duration,
        fault_time=at,
        seed=cfg.seed,
        quick=quick,
        results=results,
    )
    if out is not None:
        _write_campaign(out, campaign)
    return campaign


def _out_folder(out_dir: str | Path | None) -> Path | None:
    """``out_dir`` as a path (``None``: none).

    Raises:
        ConfigError: It exists and is not a folder.
    """
    out = Path(out_dir) if out_dir is not None else None
    if out is not None and out.exists() and not out.is_dir():
        raise ConfigError("--out", f"{out} exists and is not a folder")
    return out


def _fault_time(fault_time: float | None, duration: float, dt: float) -> float:
    """The fault time [s]: the one given, or 40 % of ``duration`` [s] on a control tick.

    Args:
        fault_time: [s] the time asked for (``None``: the default).
        duration: [s] length of every run; the time must lie in ``[0, duration)``.
        dt: [s] control period.

    Raises:
        ConfigError: ``fault_time`` not a number in ``[0, duration)``.
    """
    if fault_time is None:
        return float(round(0.4 * duration / dt) * dt)
    if not (
        isinstance(fault_time, int | float)
        and not isinstance(fault_time, bool)
        and math.isfinite(fault_time)
        and 0.0 <= fault_time < duration
    ):
        raise ConfigError(
            "--at", f"fault time must be a number in [0, {duration:g}) s, got {fault_time!r}"
        )
    return float(fault_time)


def _select(cases: tuple[FaultCase, ...], only: Sequence[str]) -> tuple[FaultCase, ...]:
    """The cases ``only`` names, and the baseline (all cases when ``only`` is empty).

    Raises:
        ParameterError: ``only`` not a list of names.
        NameLookupError: A name that is no fault.
    """
    if isinstance(only, str | bytes) or not isinstance(only, Sequence):
        raise ParameterError("only", only, "must be a list of fault names")
    if not only:
        return cases
    names = [c.name for c in cases]
    for name in only:
        if name not in names:
            raise NameLookupError("fault", name, names)
    return tuple(c for c in cases if c.name in only or c.name == "none")


def _run_cases(
    cases: Sequence[FaultCase],
    loaded: Sequence[TaskConfig],
    robot: Any,
    progress: Callable[[FaultResult], None] | None,
) -> tuple[FaultResult, ...]:
    """Run every case in turn (the baseline first), reporting each row to ``progress``."""
    results = []
    baseline: tuple[np.ndarray, int] | None = None
    for case, task_cfg in zip(cases, loaded, strict=True):
        row, track = _run_case(case, task_cfg, robot, baseline)
        if case.name == "none" and track is not None:
            baseline = track
        results.append(row)
        if progress is not None:
            progress(row)
    return tuple(results)


def _run_case(
    case: FaultCase, task_cfg: TaskConfig, robot: Any, baseline: tuple[np.ndarray, int] | None
) -> tuple[FaultResult, tuple[np.ndarray, int] | None]:
    """Run one case; its row and its CoM track ``(xy [m], samples before a fall)``.

    ``baseline`` is the no-fault run's track (``None`` before it ran, or if it failed);
    the track is ``None`` when the run failed with a simulation or control error.
    """
    from .run import run_task

    try:
        result = run_task(task_cfg, robot=robot)
    except (SimulationError, ControlError) as exc:  # the run failed (config errors raise)
        return _failed_row(case, exc), None
    com = result.log["gt/com"][:, :2]
    fall = result.metrics["fall_time_s"]
    end = len(com) if fall is None else round(fall / task_cfg.sim.dt) + 1
    if case.name == "none":
        baseline = (com, end)
    deviation = math.nan if baseline is None else _com_deviation(com, end, *baseline)
    return _row(case, result.metrics, deviation), (com, end)


def _com_deviation(com: np.ndarray, end: int, baseline: np.ndarray, baseline_end: int) -> float:
    """Largest horizontal distance [m] of CoM track ``com`` from the baseline's.

    Until either run fell (then they part anyway), over the whole run when the baseline
    itself falls (a fall task: how the fault changed the fall).
    """
    stop = len(com) if baseline_end < len(baseline) else min(end, baseline_end)
    n = min(stop, len(com), len(baseline))
    diff = com[:n] - baseline[:n]
    return float(np.sqrt((diff * diff).sum(axis=1)).max()) if n else 0.0


def _failed_row(case: FaultCase, exc: Exception) -> FaultResult:
    """The row of a run that raised ``exc``: counted as a fall."""
    return FaultResult(
        case=case,
        fallen=True,
        fall_time_s=None,
        max_torso_tilt_deg=math.nan,
        peak_force_N={},
        final_base_position_m=(),
        safety_events={},
        error=f"{type(exc).__name__}: {exc}",
    )


def _write_campaign(out: Path, campaign: FaultCampaign) -> None:
    """``faults.json`` and ``faults.md`` in folder ``out``, each written atomically."""
    from .run import _clean, _json_default

    out.mkdir(parents=True, exist_ok=True)
    payload = json.loads(json.dumps(campaign.to_dict(), default=_json_default))
    _atomic_write(
        out / "faults.json",
        json.dumps(_clean(payload), indent=2, sort_keys=False, allow_nan=False) + "\n",
    )
    _atomic_write(out / "faults.md", campaign.to_markdown())
