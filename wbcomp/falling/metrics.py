"""Ground-truth metrics of the falling tasks (``arm_lowering``, ``fall_forward``), from the log.

Controllers never see ground truth, so these metrics are computed after the run from the
run log (``gt/...`` and the controllers' ``ctrl/...`` entries) by :func:`falling_metrics`:

``peak_hand_force_N``, ``peak_chest_force_N``, ``peak_knee_force_N``, ``peak_foot_force_N``
    Largest contact force magnitude on either hand, the chest, either knee, either sole
    [N] (the soles also carry the standing weight, ~250 N each). These are single log
    samples: the simulator logs the penalty force of the last 1 ms substep of each 4 ms
    tick, and at a touchdown that is dominated by the pad damping times the impact speed
    for one substep (a spike whose sampled height depends on the substep phase).
``peak_hand_force_window_N``, ``peak_chest_force_window_N``, ``peak_knee_force_window_N``
    The same peaks of the force averaged over ``force_window`` (20 ms by default,
    moving mean of the logged magnitudes, per body): the load the body carries
    over a few ticks, less sensitive to the single-substep spikes. The raw peaks above
    are kept unchanged.
``peak_arm_joint_torque_Nm``
    Largest |actuator torque| of the 6 arm joints (the simulator's inverse dynamics) [N·m].
``rest_arm_torque_margin``
    Smallest torque margin 1 − |τ|/τ_max of the 6 arm joints over the last ``rest_window``
    of the run (the posture the robot rests in) [-]; ≤ 0: a joint rests at its torque limit.
``max_arm_offset_rad``
    Largest |Δq| of the arm compliance (``ctrl/arm/offsets``) [rad].
``hand_height_error_m``
    Largest |estimated − true| hand height over the ticks where a knee touches the ground
    (the condition under which Eq. (32) takes the knees as the ground); the true height
    is the lowest point of the hand pad above the terrain, from the simulated
    configuration [m]. ``None`` if the knees never touch.
``arm_return_time_s``
    Time from the last tick with a non-zero Eq. (32) force (the hands back above h0)
    until every |Δq| stays below ``return_tolerance`` [s] (``None`` if the force never
    rose, ``inf`` if the offsets never settle).
``arm_return_after_lift_s``
    Same, counted from the last keyframe of the task's hoist (the end of the lift) [s]
    (``None`` without a hoist).
``arm_return_1pct_s``, ``arm_return_1pct_after_lift_s``, ``arm_return_1pct_after_lift_start_s``
    The same return times with every offset within 1 % of its peak
    (:func:`~wbcomp.falling.arm_compliance.offset_return_time`), counted from the hands
    leaving h0, the end of the lift and the start of the lift [s].
``hand_contact_time_s``, ``knee_contact_time_s``, ``chest_contact_time_s``
    First time a hand / knee / the chest carries more than ``contact_threshold`` [s].
``torso_speed_at_hand_contact_mps``
    Speed of the torso centre (IMU point) when a hand first touches [m/s].
``torso_speed_at_chest_contact_mps``
    Same when the chest first touches [m/s].
``hand_impulse_Ns``
    ∫ |F| dt of both hands' contact forces over the run [N·s] (the momentum the arms
    take out of the fall).
``detection_delay_s``
    ``detection_time_s`` (a controller metric) minus the start of the first push [s].
``came_to_rest``
    The base moved slower than ``rest_speed`` and turned slower than ``rest_rate`` over
    the last ``rest_window`` of the run.

:func:`add_falling_metrics` merges them into a :class:`~wbcomp.runner.RunResult`'s metrics.
The runner metrics hook :func:`falling_metrics_hook` (registered by
:mod:`wbcomp.falling.controllers`) adds them to the metrics of every run that used the arm
compliance, with or without an output folder.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np

from ..config import ConfigBase, NonNegative, Positive
from ..exceptions import ParameterError
from .config import check_built

__all__ = [
    "FallingMetricsConfig",
    "add_falling_metrics",
    "falling_metrics",
    "falling_metrics_hook",
    "true_hand_heights",
    "windowed_peak",
]

HANDS = ("l_hand", "r_hand")
KNEES = ("l_knee", "r_knee")


@dataclass(frozen=True)
class FallingMetricsConfig(ConfigBase):
    """Thresholds of :func:`falling_metrics`.

    Sources: measurement thresholds, not parameters of the method; all wbcomp's choices.

    Attributes:
        contact_threshold: [N] force that counts as a contact (default: the task's
            ``metrics.contact_threshold``).
        return_tolerance: [rad] |Δq| below which the arms are back at the nominal posture.
        rest_speed: [m/s] base speed below which the robot is at rest.
        rest_rate: [rad/s] base angular speed below which the robot is at rest.
        rest_window: [s] final time window checked for rest.
        force_window: [s] width of the moving mean of the ``*_window_N`` peaks (at
            least one tick).
    """

    contact_threshold: Annotated[float, NonNegative] | None = None
    return_tolerance: Annotated[float, Positive] = 0.01
    rest_speed: Annotated[float, Positive] = 0.05
    rest_rate: Annotated[float, Positive] = 0.2
    rest_window: Annotated[float, Positive] = 0.3
    force_window: Annotated[float, Positive] = 0.02

    def __post_init__(self) -> None:
        check_built(self)


def true_hand_heights(robot: Any, q: np.ndarray, ground_height: float = 0.0) -> np.ndarray:
    """Lowest point of each hand pad above flat ground, for logged configurations.

    Args:
        robot: The :class:`wbcomp.Robot`.
        q: (n, nq) configurations (``gt/q``).
        ground_height: [m] terrain height.

    Returns:
        (n, 2) [m] left and right hand heights.
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    bodies = {b.name: b for b in robot.contact_bodies}
    out = np.empty((q.shape[0], 2))
    for j, name in enumerate(HANDS):
        body = bodies[name]
        fid = robot.frame_id(body.frame)
        pts = np.asarray(body.points, dtype=float)
        for i, qi in enumerate(q):
            T = robot.fk(qi).oMf[fid]
            out[i, j] = float(np.min(pts @ T.rotation[2] + T.translation[2])) - ground_height
    return out


def _norms(log: Mapping[str, np.ndarray], bodies: tuple[str, ...]) -> np.ndarray:
    """(n, len(bodies)) contact force magnitudes."""
    return np.stack([np.linalg.norm(log[f"gt/contact/{b}/force"], axis=1) for b in bodies], 1)


def windowed_peak(force: np.ndarray, samples: int) -> float:
    """Largest mean of ``samples`` consecutive values (a moving mean), per column.

    Args:
        force: (n,) or (n, m) [N] force magnitudes, one row per tick.
        samples: window length in ticks (>= 1; 1 gives the plain maximum).

    Returns:
        [N] the largest windowed mean over every column (0 for an empty log).
    """
    f = np.asarray(force, dtype=float)
    if f.ndim == 1:
        f = f[:, None]
    n = int(samples)
    if n < 1:
        raise ParameterError("samples", samples, "must be >= 1")
    if f.shape[0] == 0:
        return 0.0
    if n == 1 or f.shape[0] < n:
        return float(f.max(initial=0.0)) if n == 1 else float(f.mean(axis=0).max(initial=0.0))
    c = np.cumsum(np.vstack([np.zeros((1, f.shape[1])), f]), axis=0)
    mean = (c[n:] - c[:-n]) / n
    return float(mean.max(initial=0.0))


def _first(t: np.ndarray, mask: np.ndarray) -> float | None:
    idx = np.flatnonzero(mask)
    return float(t[idx[0]]) if idx.size else None


def falling_metrics(
    log: Mapping[str, np.ndarray],
    robot: Any,
    task: Any = None,
    controller_metrics: Mapping[str, Any] | None = None,
    config: FallingMetricsConfig | None = None,
) -> dict[str, Any]:
    """Ground-truth metrics of a falling-protection run (see the module docstring).

    Args:
        log: The run log (:attr:`wbcomp.runner.RunResult.log`).
        robot: The robot of the run.
        task: The :class:`~wbcomp.runner.TaskConfig` (terrain height, contact threshold,
            push start); defaults apply if ``None``.
        controller_metrics: The run's metrics (for ``detection_time_s``).
        config: Thresholds.

    Returns:
        Metric name → value (floats, ``None`` when undefined, ``came_to_rest`` a bool).
    """
    cfg = config or FallingMetricsConfig()
    ground = float(task.terrain.ground_height) if task is not None else 0.0
    threshold = cfg.contact_threshold
    if threshold is None:
        threshold = float(task.metrics.contact_threshold) if task is not None else 20.0
    t = np.asarray(log["t"], dtype=float)
    dt = float(t[1] - t[0]) if t.size > 1 else float(log.get("meta/dt", 0.004))
    forces = {
        "hand": _norms(log, HANDS),
        "chest": np.linalg.norm(log["gt/contact/chest/force"], axis=1),
        "knee": _norms(log, KNEES),
        "foot": _norms(log, ("l_sole", "r_sole")),
    }
    out = _force_peaks(forces, max(1, round(cfg.force_window / dt)))
    out["peak_arm_joint_torque_Nm"] = _arm_torque_peak(log, robot)
    out["rest_arm_torque_margin"] = _rest_torque_margin(log, robot, t >= t[-1] - cfg.rest_window)
    out.update(_arm_offset_metrics(log, t, task, cfg.return_tolerance))
    out["hand_height_error_m"] = _hand_height_error(log, robot, forces["knee"], threshold, ground)
    out.update(_contacts(log, t, dt, forces, threshold))
    out["hand_impulse_Ns"] = float(forces["hand"].sum() * dt)
    out["detection_delay_s"] = _detection_delay(task, controller_metrics)
    out["came_to_rest"] = _came_to_rest(log, t, cfg)
    return out


def _force_peaks(forces: Mapping[str, np.ndarray], n_window: int) -> dict[str, Any]:
    """``peak_<body>_force_N`` of every body group, ``..._window_N`` but for the feet."""
    out: dict[str, Any] = {
        f"peak_{k}_force_N": float(f.max(initial=0.0)) for k, f in forces.items()
    }
    for key in ("hand", "chest", "knee"):
        out[f"peak_{key}_force_window_N"] = windowed_peak(forces[key], n_window)
    return out


def _arm_torque_peak(log: Mapping[str, np.ndarray], robot: Any) -> float:
    """[N·m] largest |actuator torque| of the arm joints."""
    names = list(robot.joint_names)
    arm = [names.index(j) for s in ("left", "right") for j in robot.arm_joints[s]]
    torques = np.asarray(log["gt/joint_torques"])[:, arm]
    return float(np.abs(torques).max(initial=0.0))


def _rest_torque_margin(log: Mapping[str, np.ndarray], robot: Any, window: np.ndarray) -> float:
    """[-] smallest 1 − |τ|/τ_max of the arm joints over the ticks of ``window``."""
    names = list(robot.joint_names)
    arm = [names.index(j) for s in ("left", "right") for j in robot.arm_joints[s]]
    torques = np.abs(np.asarray(log["gt/joint_torques"])[window][:, arm])
    limit = np.asarray(robot.tau_max, dtype=float)[arm]
    return float(1.0 - (torques / limit).max(initial=0.0))


def _settle_time(t: np.ndarray, mag: np.ndarray, k: int, t_ref: float, tol: float) -> float:
    """[s] from ``t_ref`` until ``mag`` stays below ``tol`` for good (from tick ``k`` on)."""
    away = np.flatnonzero(mag[k:] >= tol)
    if away.size == 0:
        return 0.0
    if k + int(away[-1]) >= t.size - 1:
        return math.inf
    return float(t[k + int(away[-1]) + 1] - t_ref)


def _arm_offset_metrics(
    log: Mapping[str, np.ndarray], t: np.ndarray, task: Any, tol: float
) -> dict[str, Any]:
    """``max_arm_offset_rad`` and the ``arm_return_*`` times (none without arm offsets)."""
    offsets = log.get("ctrl/arm/offsets")
    if offsets is None:
        return {}
    arm_offsets = np.asarray(offsets, dtype=float)
    mag = np.nan_to_num(np.abs(np.asarray(offsets)), nan=0.0).max(axis=1)
    out: dict[str, Any] = {"max_arm_offset_rad": float(mag.max(initial=0.0))}
    force = log.get("ctrl/arm/force")
    if force is None:
        return out
    pushing = np.flatnonzero(np.nan_to_num(np.asarray(force), nan=0.0).max(axis=1) > 0.0)
    k0 = int(pushing[-1]) if pushing.size else 0
    out["arm_return_time_s"] = _settle_time(t, mag, k0, float(t[k0]), tol) if pushing.size else None
    hoists = [a for a in task.actions if getattr(a, "type", "") == "hoist"] if task else []
    lift_end = max(h.keyframes[-1][0] for h in hoists) if hoists else None
    out["arm_return_after_lift_s"] = (
        None
        if lift_end is None
        else _settle_time(t, mag, int(np.searchsorted(t, lift_end)), lift_end, tol)
    )
    # the same with the relative definition: every offset within 1 % of its peak
    from .arm_compliance import offset_return_time

    out["arm_return_1pct_s"] = (
        None if pushing.size == 0 else offset_return_time(t, arm_offsets, float(t[k0]))
    )
    keys = [h.keyframes for h in hoists if len(h.keyframes) >= 2]
    lift_start = max(k[-2][0] for k in keys) if keys else None
    after_start = None
    if lift_end is not None and lift_start is not None:
        after_start = offset_return_time(t, arm_offsets, lift_start)
    out["arm_return_1pct_after_lift_s"] = (
        None if lift_end is None else offset_return_time(t, arm_offsets, lift_end)
    )
    out["arm_return_1pct_after_lift_start_s"] = after_start
    return out


def _hand_height_error(
    log: Mapping[str, np.ndarray], robot: Any, knees: np.ndarray, threshold: float, ground: float
) -> float | None:
    """[m] largest |estimated − true| hand height while a knee is down (None: never)."""
    estimate = log.get("ctrl/arm/hand_height")
    kneeling = knees.max(axis=1) > threshold
    if estimate is None or not kneeling.any():
        return None
    idx = np.flatnonzero(kneeling & np.all(np.isfinite(estimate), axis=1))
    true = true_hand_heights(robot, np.asarray(log["gt/q"])[idx], ground)
    err = np.abs(np.asarray(estimate)[idx] - true)
    return float(err.max(initial=0.0))


def _contacts(
    log: Mapping[str, np.ndarray],
    t: np.ndarray,
    dt: float,
    forces: Mapping[str, np.ndarray],
    threshold: float,
) -> dict[str, Any]:
    """First contact times of hands, knees and chest; the torso speed at the first two."""
    out: dict[str, Any] = {}
    for name in ("hand", "knee", "chest"):
        f = forces[name]
        out[f"{name}_contact_time_s"] = _first(t, (f.max(axis=1) if f.ndim > 1 else f) > threshold)
    torso = np.asarray(log["gt/frames/imu"], dtype=float)
    speed = np.linalg.norm(np.gradient(torso, dt, axis=0), axis=1) if t.size > 1 else None
    for name in ("hand", "chest"):
        tc = out[f"{name}_contact_time_s"]
        at = None if tc is None or speed is None else float(speed[int(np.searchsorted(t, tc))])
        out[f"torso_speed_at_{name}_contact_mps"] = at
    return out


def _detection_delay(task: Any, controller_metrics: Mapping[str, Any] | None) -> float | None:
    """[s] ``detection_time_s`` minus the start of the first push (None: either missing)."""
    detection = (controller_metrics or {}).get("detection_time_s")
    starts = [a.start for a in task.actions if getattr(a, "type", "") == "push"] if task else []
    if detection is None or not starts:
        return None
    return float(detection) - min(starts)


def _came_to_rest(log: Mapping[str, np.ndarray], t: np.ndarray, cfg: FallingMetricsConfig) -> bool:
    """Whether the base moved and turned slower than the rest limits over the last window."""
    window = t >= t[-1] - cfg.rest_window
    v = np.linalg.norm(np.asarray(log["gt/base_linear_velocity"])[window], axis=1)
    w = np.linalg.norm(np.asarray(log["gt/base_angular_velocity"])[window], axis=1)
    return bool(v.max(initial=0.0) < cfg.rest_speed and w.max(initial=0.0) < cfg.rest_rate)


def add_falling_metrics(
    result: Any, robot: Any, config: FallingMetricsConfig | None = None
) -> dict[str, Any]:
    """Compute :func:`falling_metrics` of a :class:`~wbcomp.runner.RunResult` and merge them.

    Returns:
        The new metrics (also merged into ``result.metrics``).
    """
    extra = falling_metrics(result.log, robot, result.task, result.metrics, config)
    result.metrics.update(extra)
    return extra


def falling_metrics_hook(result: Any) -> dict[str, Any]:
    """Runner metrics hook: :func:`falling_metrics` of runs that used the arm compliance.

    Runs without ``ctrl/arm/hand_height`` in their log get no extra metrics.
    """
    if "ctrl/arm/hand_height" not in result.log:
        return {}
    from ..robot import load_robot

    return falling_metrics(result.log, load_robot(result.task.robot), result.task, result.metrics)
