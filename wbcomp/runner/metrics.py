"""Run metrics from the ground truth: fall, tilt, peak forces, penetration.

Computed by :class:`MetricsTracker` once per control tick and written to
``metrics.json``:

``fallen``
    Torso tilt above ``metrics.fall_tilt_deg``, CoM below ``fall_com_height_ratio`` of
    its initial height above the ground, or a force above ``contact_threshold`` on a
    contact body not in ``support_bodies`` (knees, hands, chest).
``fall_time_s``
    First time any of these happened (``null`` if never).
``duration_s``, ``max_torso_tilt_deg``, ``peak_contact_force_N`` (by body, norm of the
total force: the largest per-tick reading, the period's mean force on both plants; at a
stiff impact it still depends on the simulation step: ``fall_forward``'s sole peak is 1575
and 1928 N on MuJoCo at 0.25 and 0.0625 ms), ``peak_contact_force_20ms_N`` (by body: the
largest mean of that norm over any 20 ms, :data:`FORCE_WINDOW`, each tick's reading taken
as constant over its period; the load a force plate or a protective-motion requirement
measures, and one that converges with the step: within 5 % on both plants at a 4x finer
step, where 10 ms windows still differ by 13-14 % on the built-in),
``max_penetration_m``, ``min_com_height_m``, ``final_base_position_m``,
``saturated_joints`` (joints that reached their torque limit), ``wall_time_s``,
``realtime_factor`` (simulated / wall time); ``faults`` and ``safety`` come from the
safety layer (:mod:`wbcomp.runner.safety`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..interfaces import GroundTruth
from .task import MetricsConfig

__all__ = ["FORCE_WINDOW", "RUNNER_METRICS", "MetricsTracker", "windowed_peak_force"]

#: [s] window of ``peak_contact_force_20ms_N`` (wbcomp's choice, the falling metrics'
#: ``force_window``: five control periods, short against a fall's or a step's loading, long
#: against an impact's spike).
FORCE_WINDOW = 0.020

#: Keys the runner itself writes (controller metrics with these names are renamed).
RUNNER_METRICS = (
    "task",
    "controller",
    "seed",
    "fallen",
    "fall_time_s",
    "duration_s",
    "max_torso_tilt_deg",
    "peak_contact_force_N",
    "peak_contact_force_20ms_N",
    "max_penetration_m",
    "min_com_height_m",
    "final_base_position_m",
    "saturated_joints",
    "faults",
    "safety",
    "wall_time_s",
    "realtime_factor",
)


class MetricsTracker:
    """Accumulates the runner metrics tick by tick.

    Args:
        config: Fall criteria.
        body_names: Contact body names.
        ground_height: [m] ground height (for the CoM height criterion).
        com0: (3,) [m] initial CoM.
    """

    def __init__(
        self,
        config: MetricsConfig,
        body_names: tuple[str, ...],
        ground_height: float,
        com0: np.ndarray,
    ) -> None:
        self.config = config
        self._names = body_names
        self._ground = ground_height
        self._com_limit = ground_height + config.fall_com_height_ratio * (com0[2] - ground_height)
        self._cos_tilt = math.cos(math.radians(config.fall_tilt_deg))
        self._others = [b for b in body_names if b not in config.support_bodies]
        self._others_set = frozenset(self._others)
        self._threshold2 = config.contact_threshold**2
        self.max_tilt_cos = 1.0
        self.peak = dict.fromkeys(body_names, 0.0)
        self._f2: list[list[float]] = []  # |F|² per tick and body, for the windowed peaks
        self._t: list[float] = []
        self._f2_names: tuple[str, ...] = ()
        self.max_penetration = 0.0
        self.min_com = math.inf
        self.fall_time: float | None = None
        self.final_base = np.zeros(3)
        self.t = 0.0

    def update(self, gt: GroundTruth) -> None:
        """Account for one tick."""
        cz = float(gt.torso_orientation[2, 2])
        if cz < self.max_tilt_cos:
            self.max_tilt_cos = cz
        fallen = cz < self._cos_tilt
        peak, others, threshold2 = self.peak, self._others_set, self._threshold2
        row: list[float] = []
        if not self._f2:
            self._f2_names = tuple(gt.contact_forces)
        self._f2.append(row)
        self._t.append(float(gt.t))
        for name, force in gt.contact_forces.items():
            # |F|² on Python floats: the same sequential sum as ``force @ force`` (BLAS
            # ddot of a 3-vector), without its ~0.7 µs of dispatch per body
            f0, f1, f2 = force.tolist()
            f2 = f0 * f0 + f1 * f1 + f2 * f2
            row.append(f2)
            if f2 > peak[name]:
                peak[name] = f2
            if f2 > threshold2 and name in others:  # a body other than the feet touches
                fallen = True
        com_z = float(gt.com[2])
        if com_z < self.min_com:
            self.min_com = com_z
        if com_z < self._com_limit:
            fallen = True
        if gt.penetration > self.max_penetration:
            self.max_penetration = gt.penetration
        if fallen and self.fall_time is None:
            self.fall_time = float(gt.t)
        self.final_base = gt.base_position
        self.t = float(gt.t)

    def result(self) -> dict[str, Any]:
        """The metrics so far (without the timing keys)."""
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, self.max_tilt_cos))))
        return {
            "fallen": self.fall_time is not None,
            "fall_time_s": self.fall_time,
            "duration_s": self.t,
            "max_torso_tilt_deg": tilt,
            "peak_contact_force_N": {k: math.sqrt(v) for k, v in self.peak.items()},
            "peak_contact_force_20ms_N": self._windowed_peaks(),
            "max_penetration_m": self.max_penetration,
            "min_com_height_m": self.min_com - self._ground,
            "final_base_position_m": [float(x) for x in self.final_base],
        }

    def _windowed_peaks(self) -> dict[str, float]:
        """``peak_contact_force_20ms_N``: per body, :func:`windowed_peak_force` of the ticks."""
        out = dict.fromkeys(self.peak, 0.0)
        if not self._f2_names:
            return out
        force = np.sqrt(np.array(self._f2, dtype=float))
        t = np.array(self._t)
        dt = float(np.median(np.diff(t))) if t.size > 1 else FORCE_WINDOW
        peaks = windowed_peak_force(force, dt, FORCE_WINDOW)
        out.update(zip(self._f2_names, peaks.tolist(), strict=True))
        return out


def windowed_peak_force(force: np.ndarray, dt: float, window: float) -> np.ndarray:
    """Largest mean force over any ``window`` of time, per column.

    Each tick's reading is taken as constant over its period ``dt`` (the built-in
    simulator's readings are period means), so the mean over a window that does not span
    whole ticks is exact: the running integral is piecewise linear, and the largest mean
    lies where an edge of the window meets a tick boundary.

    Args:
        force: (n, m) [N] readings, one row per tick.
        dt: [s] tick period (> 0).
        window: [s] averaging window (> 0); a run shorter than it gives its mean force.

    Returns:
        (m,) [N] the largest windowed means.
    """
    f = np.asarray(force, dtype=float)
    n = f.shape[0]
    if n == 0:
        return np.zeros(f.shape[1:])
    edges = dt * np.arange(n + 1)
    integral = np.vstack([np.zeros((1, f.shape[1])), np.cumsum(f, axis=0) * dt])
    span = min(window, edges[-1])
    ends = np.concatenate([edges, edges + span])
    ends = ends[(ends >= span - 1e-12) & (ends <= edges[-1] + 1e-12)]
    means = [
        (np.interp(ends, edges, integral[:, j]) - np.interp(ends - span, edges, integral[:, j]))
        / span
        for j in range(f.shape[1])
    ]
    return np.max(np.array(means), axis=1)
