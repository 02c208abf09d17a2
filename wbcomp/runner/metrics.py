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
total force), ``max_penetration_m``, ``min_com_height_m``, ``final_base_position_m``,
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

__all__ = ["RUNNER_METRICS", "MetricsTracker"]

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
        for name, force in gt.contact_forces.items():
            # |F|² on Python floats: the same sequential sum as ``force @ force`` (BLAS
            # ddot of a 3-vector), without its ~0.7 µs of dispatch per body
            f0, f1, f2 = force.tolist()
            f2 = f0 * f0 + f1 * f1 + f2 * f2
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
            "max_penetration_m": self.max_penetration,
            "min_com_height_m": self.min_com - self._ground,
            "final_base_position_m": [float(x) for x in self.final_base],
        }
