"""Metrics of the walking controller, from its own (sensor-based) estimates.

Accumulated every tick by :class:`WalkingMetrics` and returned by
:meth:`WalkingController.metrics` (merged into ``metrics.json``; the runner adds its own
ground-truth metrics such as ``fallen`` and ``max_torso_tilt_deg``, so the controller's
estimate of the latter appears as ``controller/max_torso_tilt_deg``):

``max_torso_tilt_deg``
    Largest torso tilt from vertical seen by the IMU [deg].
``max_dcm_error_m``
    Largest horizontal distance between the measured and the desired DCM while the robot
    stands on its feet [m].
``max_zmp_margin_violation_m``
    Largest intrusion of the measured ZMP into the band of width ``zmp_margin`` along the
    inside of the support polygon (convex hull of the loaded soles at their planned poses):
    0 if the ZMP always kept at least ``zmp_margin`` from the edge, ``zmp_margin`` at the
    edge, more if outside [m].
``final_position_error_m``
    Horizontal distance between the estimated final CoM and the pattern's final CoM [m]
    (the estimate assumes the stance feet where the plan put them, so a slip is invisible;
    the ground-truth version is in the log, ``gt/com``).
``peak_fz_N``
    Largest measured vertical force per foot ``{"left": .., "right": ..}`` [N].
``max_compliance_offset``
    Largest ankle offset magnitude per axis over both feet ``{"z_m", "roll_rad",
    "pitch_rad"}``.
``recovery_time_s``
    Time from the last lift-off (the total vertical force falling below ``liftoff_force``
    after the robot was supported) until every |Δp_z| is back within
    ``recovery_tolerance`` for good; ``None`` without a lift-off, ``inf`` (``null`` in
    JSON) if it never recovers. ``liftoff_time_s`` gives the lift-off time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np

from ..config import ConfigBase, NonNegative, Positive

__all__ = ["WalkingMetrics", "WalkingMetricsConfig", "support_margin"]


@dataclass(frozen=True)
class WalkingMetricsConfig(ConfigBase):
    """Thresholds of the walking metrics (wbcomp's choices, not the paper's).

    Attributes:
        zmp_margin: [m] width of the band inside the support polygon edge that counts as a
            margin violation.
        recovery_tolerance: [m] |Δp_z| below which a foot offset counts as recovered.
        liftoff_force: [N] total vertical force below which the robot has lifted off.
    """

    zmp_margin: Annotated[float, NonNegative] = 0.02
    recovery_tolerance: Annotated[float, Positive] = 0.001
    liftoff_force: Annotated[float, Positive] = 20.0


def support_margin(point: np.ndarray, corners: np.ndarray) -> float:
    """Signed distance of a 2-D point inside the convex hull of ``corners`` [m].

    Args:
        point: (2,) [m].
        corners: (n, 2) [m], n >= 3, not all aligned.

    Returns:
        Distance to the nearest edge line, positive inside, negative outside (for points
        outside, the largest violated edge distance: a lower bound of the distance).
    """
    eq = _hull_equations(corners)
    return float(-np.max(eq[:, :2] @ point + eq[:, 2]))


def _hull_equations(corners: np.ndarray) -> np.ndarray:
    """(n_edges, 3) outward unit normals and offsets of the convex hull of ``corners``."""
    from scipy.spatial import ConvexHull

    return np.asarray(ConvexHull(corners).equations)


class WalkingMetrics:
    """Per-tick accumulation of the walking metrics (see the module docstring).

    Args:
        config: Thresholds.
        robot: The robot (sole geometry).
        pattern: The walking pattern (final CoM, sole poses).
        dt: [s] control period.
    """

    #: History columns: t, total f_z, max |Δz|, ZMP x, y, loaded l, r, pattern index,
    #: supported, IK ok, tilt, CoM x, y.
    _COLS = 13

    def __init__(self, config: WalkingMetricsConfig, robot: Any, pattern: Any, dt: float) -> None:
        self.config = config
        self.pattern = pattern
        self.dt = dt
        b = robot.sole.bounds("left")
        self._corners_local = np.array(
            [[b[1], b[3]], [b[1], b[2]], [b[0], b[2]], [b[0], b[3]]], dtype=float
        )
        self._history = np.zeros((1024, self._COLS))
        n = pattern.t.shape[0] if pattern is not None else 0
        #: Horizontal sole offsets per pattern sample of a step adjustment (n, 2, 2) [m].
        self._foot_shift = np.zeros((n, 2, 2))
        self._final_shift = np.zeros(2)
        self.reset()

    def record_shift(self, k: int, feet: np.ndarray, final: np.ndarray) -> None:
        """Record the soles' step-adjustment offsets at sample k and the final stance's.

        Args:
            k: Pattern sample index.
            feet: Horizontal offsets of the two soles (2, 2) [m].
            final: Horizontal offset of the final stance (2,) [m].
        """
        self._foot_shift[k] = feet
        self._final_shift[:] = final

    def reset(self) -> None:
        """Forget everything."""
        self._n = 0
        self.max_dcm = 0.0
        self.max_tilt = 0.0
        self.peak_fz = np.zeros(2)
        self.max_offset = np.zeros(3)
        self.ik_failures = 0
        self._foot_shift.fill(0.0)
        self._final_shift.fill(0.0)

    def update(
        self,
        t: float,
        k: int,
        dcm_des: np.ndarray,
        est: Any,
        offset: np.ndarray,
        ik_ok: bool,
    ) -> None:
        """Account for one tick.

        Args:
            t: Time [s].
            k: Pattern sample index of the tick.
            dcm_des: Desired DCM of the tick (3,) [m].
            est: The state estimate (:class:`~wbcomp.walking.estimator.StateEstimate`).
            offset: Ankle offsets ``[Δz, Δθ_r, Δθ_p]`` per foot (2, 3) [m, rad, rad].
            ik_ok: Whether the IK succeeded.
        """
        if est.supported:
            dx, dy = est.dcm[:2] - dcm_des[:2]
            self.max_dcm = max(self.max_dcm, math.hypot(dx, dy))
        r, p = est.tilt
        tilt = math.acos(max(-1.0, min(1.0, math.cos(r) * math.cos(p))))
        self.max_tilt = max(self.max_tilt, tilt)
        np.fmax(self.peak_fz, est.fz, out=self.peak_fz)
        largest = np.abs(offset).max(axis=0)  # per axis [Δz, Δθ_r, Δθ_p]
        np.fmax(self.max_offset, largest, out=self.max_offset)
        if not ik_ok:
            self.ik_failures += 1
        if self._n == self._history.shape[0]:
            self._history = np.concatenate([self._history, np.zeros_like(self._history)])
        self._history[self._n] = (
            t,
            est.total_force,
            largest[0],
            est.zmp[0],
            est.zmp[1],
            est.loaded[0],
            est.loaded[1],
            k,
            est.supported,
            ik_ok,
            tilt,
            est.com[0],
            est.com[1],
        )
        self._n += 1

    def _zmp_violation(self, hist: np.ndarray) -> float:
        margin = self.config.zmp_margin
        pat = self.pattern
        rows = hist[(hist[:, 8] != 0) & ((hist[:, 5] != 0) | (hist[:, 6] != 0))]
        if rows.shape[0] == 0:
            return 0.0
        # The support polygon only changes from step to step: rows are grouped by what
        # defines it (sole centres, yaws, loaded feet), and each group's hull is computed once.
        k = rows[:, 7].astype(int)
        loaded = rows[:, 5:7] != 0
        centres = pat.feet.position[k, :, :2] + self._foot_shift[k]  # (n, 2, 2)
        yaws = pat.feet.yaw[k]  # (n, 2)
        # (an unloaded foot's pose, e.g. a swing foot's, does not count)
        keys = np.concatenate(
            ((centres * loaded[:, :, None]).reshape(-1, 4), yaws * loaded, loaded), axis=1
        )
        _, first, group = np.unique(keys, axis=0, return_index=True, return_inverse=True)
        group = group.ravel()
        worst = 0.0
        for g, i in enumerate(first):
            pts = []
            for foot in (0, 1):
                if loaded[i, foot]:
                    c, s = math.cos(float(yaws[i, foot])), math.sin(float(yaws[i, foot]))
                    rot = np.array([[c, -s], [s, c]])
                    pts.append(centres[i, foot] + self._corners_local @ rot.T)
            eq = _hull_equations(np.concatenate(pts))
            zmp = rows[group == g, 3:5]
            inside = -np.max(zmp @ eq[:, :2].T + eq[:, 2], axis=1)
            worst = max(worst, float(np.max(margin - inside)))
        return worst

    def _recovery(self, hist: np.ndarray) -> tuple[float | None, float | None]:
        cfg = self.config
        total = hist[:, 1]
        sup = hist[:, 8] > 0.5
        if not sup.any():
            return None, None
        last_sup = int(np.flatnonzero(sup)[-1])
        after = np.flatnonzero(total[last_sup:] < cfg.liftoff_force)
        if after.size == 0:
            return None, None
        i0 = last_sup + int(after[0])
        t0 = float(hist[i0, 0])
        bad = np.flatnonzero(hist[i0:, 2] > cfg.recovery_tolerance)
        if bad.size == 0:
            return t0, 0.0
        j = i0 + int(bad[-1]) + 1
        if j >= hist.shape[0]:
            return t0, math.inf
        return t0, float(hist[j, 0]) - t0

    def result(self) -> dict[str, Any]:
        """The metrics (see the module docstring)."""
        hist = self._history[: self._n]
        final = self.pattern.com[-1][:2] + self._final_shift
        err = float(np.hypot(*(hist[-1, 11:13] - final))) if self._n else math.nan
        t_lo, rec = self._recovery(hist) if self._n else (None, None)
        return {
            "max_torso_tilt_deg": math.degrees(self.max_tilt),
            "max_dcm_error_m": self.max_dcm,
            "max_zmp_margin_violation_m": self._zmp_violation(hist) if self._n else 0.0,
            "final_position_error_m": err,
            "peak_fz_N": {"left": float(self.peak_fz[0]), "right": float(self.peak_fz[1])},
            "max_compliance_offset": {
                "z_m": float(self.max_offset[0]),
                "roll_rad": float(self.max_offset[1]),
                "pitch_rad": float(self.max_offset[2]),
            },
            "recovery_time_s": rec,
            "liftoff_time_s": t_lo,
            "ik_failures": self.ik_failures,
        }
