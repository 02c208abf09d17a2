"""Swing-sole leveling by the measured torso tilt (not in the paper).

:class:`SoleLeveler` turns a swinging sole against the torso's tilt so that it meets the
ground flat, and turns its position about the standing sole by a fraction of that rotation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated

import numpy as np

from ..config import ConfigBase, NonNegative, Positive, Range
from ..exceptions import ParameterError
from ._kernels import level_positions_step as _level_compiled
from ._kernels import level_positions_step_reference as _level_reference

__all__ = ["LevelingConfig", "SoleLeveler"]


@dataclass(frozen=True)
class LevelingConfig(ConfigBase):
    """Swing-foot leveling by the measured torso tilt (:class:`SoleLeveler`).

    Not in the paper: an addition; every number here is wbcomp's estimate.

    Attributes:
        enabled: Level the swinging soles (``False``: the soles follow the plan's
            orientation in the IK's world, which is tilted with the robot when it leans).
        gain: [-] fraction of the torso roll/pitch removed from a swinging sole's target.
        limit: [rad] clamp of the leveling rotation per axis.
        decay_time: [s] time constant with which a standing foot's leveling returns to
            zero (the body is then rotated back over the flat foot).
        rate_limit: [rad/s] largest rate of change of a swinging sole's correction (it
            ramps in from the lift-off instead of stepping the IK target).
        cutoff: [Hz] first-order low-pass on the measured tilt before it is used (the
            IMU's sample noise would otherwise reach the swing-sole targets); ``None``:
            unfiltered.
        position_gain: [-] fraction of a sole's leveling rotation also applied to its
            *position*, about the stance sole while it swings
            (:meth:`SoleLeveler.level_positions`): a robot leaning forward by θ lowers a
            foot d ahead of its stance foot by about d·sin θ in the real world, so the
            levelled swing foot would still scuff the ground mid-swing. ``1``: the
            position turned by the whole orientation correction (``gain`` times the
            tilt, clamped to ``limit``, rate-limited); ``0``: orientation only.
            Not in the paper. 0.5: the best of 0.3, 0.5 and 1.0 over 300 sweep
            runs (``docs/walking.md``).
        position_decay_time: [s] time constant with which the position correction of a
            foot that stands returns to zero: fast, so that the two loaded feet are not
            held in a bent geometry (0.3 s, the orientation's, gave 162 of 180 sweep runs
            against 174 at 0.04 s; ``docs/walking.md``), but continuous
            (removing it at once at the touch-down steps a loaded foot's target).
    """

    enabled: bool = True
    gain: Annotated[float, NonNegative] = 1.0
    limit: Annotated[float, NonNegative] = math.radians(5.0)
    decay_time: Annotated[float, Positive] = 0.3
    rate_limit: Annotated[float, Positive] = 0.5
    cutoff: Annotated[float, Positive] | None = 2.0
    position_gain: Annotated[float, Range(0.0, 1.0)] = 0.5
    position_decay_time: Annotated[float, Positive] = 0.04


class SoleLeveler:
    """Roll/pitch corrections that keep a swinging sole parallel to level ground.

    The IK places the soles in its own world, in which the torso is upright. When the real
    robot leans by (φ, θ) (torso roll and pitch from the IMU, in the heading frame), a sole
    commanded flat in that world is tilted by about (φ, θ) in the real one and lands on its
    edge or toes. While a foot swings its target is rotated by ``-gain·(φ, θ)`` (clamped
    to ``limit``, approached at ``rate_limit``, turned from the heading frame into the
    sole's own axes); once it stands (planned contact or an early touch) the correction is
    held and decays to zero with ``decay_time``, so the foot stays flat while the body is
    brought back over it. A non-finite tilt holds the corrections. The swinging sole's
    position is turned about the stance sole in the same way (``position_gain``,
    :meth:`level_positions`).

    Args:
        config: Gain, clamp and decay.
        dt: [s] control period (> 0).
    """

    def __init__(self, config: LevelingConfig | None = None, dt: float = 0.004) -> None:
        if isinstance(dt, bool) or not isinstance(dt, int | float) or not 0.0 < dt < math.inf:
            raise ParameterError("dt", dt, "must be finite and > 0 [s]")
        self.config = config if config is not None else LevelingConfig()
        self._decay = math.exp(-dt / self.config.decay_time)
        self._shift_decay = math.exp(-dt / self.config.position_decay_time)
        self._step = self.config.rate_limit * dt
        cut = self.config.cutoff
        self._alpha = 1.0 if cut is None else -math.expm1(-2.0 * math.pi * cut * dt)
        self._tilt = [0.0, 0.0]  # filtered tilt [rad]
        self._started = False
        #: Current ``[Δθ_r, Δθ_p]`` per foot (2, 2) [rad], in each sole's axes.
        self.offset = np.zeros((2, 2))
        #: World displacement of each sole target by :meth:`level_positions` (2, 3) [m].
        self.shift = np.zeros((2, 3))

    def reset(self) -> None:
        """Zero both corrections and restart the tilt filter."""
        self.offset.fill(0.0)
        self.shift.fill(0.0)
        self._started = False

    def update(
        self, tilt: np.ndarray, standing: np.ndarray, yaw: np.ndarray | None = None
    ) -> np.ndarray:
        """One tick: the corrections (2, 2) [rad] to add to the soles' roll/pitch offsets.

        Args:
            tilt: Torso ``[roll, pitch]`` in the heading frame (2,) [rad].
            standing: Feet (2,) bool that stand (planned contact or touched early).
            yaw: Heading of each sole target relative to the torso heading (2,) [rad]
                (``None``: aligned); the correction is expressed in the sole's axes.
        """
        cfg = self.config
        off = self.offset
        if not cfg.enabled:
            return off
        lim, g, dec, step = cfg.limit, cfg.gain, self._decay, self._step
        r, p = float(tilt[0]), float(tilt[1])
        hold = not (math.isfinite(r) and math.isfinite(p))
        if not hold:  # low-pass on the finite samples (a non-finite one is skipped)
            a = self._alpha
            if self._started and a < 1.0:
                f = self._tilt
                r = f[0] + a * (r - f[0])
                p = f[1] + a * (p - f[1])
            self._tilt = [r, p]
            self._started = True
        for i in (0, 1):
            if standing[i]:
                off[i, 0] *= dec
                off[i, 1] *= dec
                continue
            if hold:
                continue
            tr, tp = -g * r, -g * p
            if yaw is not None:  # heading-frame tilt vector into the sole's axes
                c, s_ = math.cos(float(yaw[i])), math.sin(float(yaw[i]))
                tr, tp = c * tr + s_ * tp, -s_ * tr + c * tp
            tr = min(max(tr, -lim), lim)
            tp = min(max(tp, -lim), lim)
            r0, p0 = float(off[i, 0]), float(off[i, 1])
            off[i, 0] = min(max(tr, r0 - step), r0 + step)
            off[i, 1] = min(max(tp, p0 - step), p0 + step)
        return off

    def level_positions(
        self, R_world_soles: np.ndarray, T_world_targets: np.ndarray, standing: np.ndarray
    ) -> None:
        """Move a swinging sole's target as if its path were turned about the stance sole.

        While foot i swings and the other foot j stands, its target position is turned
        about j's by ``position_gain`` times its current leveling correction
        (:attr:`offset`, in the sole's axes, turned into the world frame by the sole's
        planned orientation): ``p_i ← p_j + R_d (p_i - p_j)`` with ``R_d = R_plan
        R_x(g·Δθ_r) R_y(g·Δθ_p) R_planᵀ`` (``p_j`` without j's own decaying shift). The
        displacement this gives (:attr:`shift`) decays from the touch-down on with
        ``position_decay_time`` (an exponential: continuous, though its first period moves
        a just-landed foot by ``1 - e^(-dt/τ)`` ≈ 10 % of it at 0.04 s); it is held while
        no foot stands. After an early touch the decay also moves the foot relative to the
        stance foot by the shift it touched with (the :class:`LandingAdapter`'s held
        height does not count it): as for the orientation, the body is turned back over
        the foot. At a lift-off the shift is rebuilt from the foot's remaining leveling
        correction (by then decayed for a whole stance; a step of ≲ 0.5 mm with the
        defaults, on a foot that just unloaded). Does nothing with leveling disabled or
        ``position_gain = 0``.

        Args:
            R_world_soles: Planned sole orientations (2, >=3, >=3) (only the 3×3 block
                is read; e.g. the planned sole poses).
            T_world_targets: Sole target poses (2, 4, 4), after the offsets of Eq. (21);
                their positions are modified.
            standing: Feet (2,) bool that stand (planned contact or touched early), as
                given to :meth:`update`.
        """
        cfg = self.config
        g = cfg.position_gain
        if not cfg.enabled or g == 0.0:
            return
        R, T = R_world_soles, T_world_targets
        kernel = _level_reference
        if (  # the compiled kernel reads without bounds checks: exact types and shapes
            _level_compiled is not None
            and type(R) is np.ndarray
            and R.dtype == _F64
            and R.ndim == 3
            and R.shape[0] == 2
            and R.shape[1] >= 3
            and R.shape[2] >= 3
            and type(T) is np.ndarray
            and T.dtype == _F64
            and T.shape == (2, 4, 4)
            and type(standing) is np.ndarray
            and standing.dtype == _BOOL
            and standing.shape == (2,)
        ):
            kernel = _level_compiled
        kernel(R, T, self.offset, self.shift, standing, g, self._shift_decay)


_F64 = np.dtype(np.float64)
_BOOL = np.dtype(np.bool_)
