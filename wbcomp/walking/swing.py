"""Swing- and support-foot trajectories by polynomial interpolation.

During the single-support phase of step i (duration D, normalised time s = (t - t_lift) / D)
the swing sole moves from its lift-off placement p_0 to its touch-down placement p_1 as

    p(s) = p_0 + (p_1 - p_0) q(s) + h(s) e_z,
    q(s) = 10 s³ - 15 s⁴ + 6 s⁵,          (quintic: zero velocity and acceleration at s = 0, 1)
    h(s) = 64 H s³ (1 - s)³,             (height bump: h(1/2) = H, h = h' = h'' = 0 at s = 0, 1)

so the sole rises ``swing_height`` H above the straight lift-off/touch-down line at mid-swing
and leaves and lands with zero velocity and acceleration. The yaw follows
ψ(s) = ψ_0 + wrap(ψ_1 - ψ_0) q(s). The support foot and both feet in double support stay at
their placements.

:func:`foot_trajectories` also offers a *landing profile* for unknown terrain (horizontal
motion on a window [s_0, s_1] of the swing, height rising over [0, s_r], descending over
[s_f, 1]), and :class:`LandingAdapter` handles a swing foot that touches the ground
before its planned touch-down (held at the height it touched, treated as landed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated

import numpy as np

from ..exceptions import ParameterError
from ..runner.schema import ConfigBase, NonNegative, Positive, Range
from ._kernels import level_positions_step as _level_compiled
from ._kernels import level_positions_step_reference as _level_reference
from .footsteps import SIDES, FootstepPlan
from .schedule import GaitSchedule, PhaseKind


@dataclass(frozen=True, eq=False)
class FootTrajectories:
    """Sole targets of both feet on a time grid; foot axis 0 is left, 1 is right.

    Attributes:
        t: Times, shape (n,) [s].
        position: Sole centre in the world, shape (n, 2, 3) [m].
        velocity: Sole velocity, shape (n, 2, 3) [m/s].
        acceleration: Sole acceleration, shape (n, 2, 3) [m/s²].
        yaw: Sole heading about world z, shape (n, 2) [rad].
        yaw_rate: Heading rate, shape (n, 2) [rad/s].
        contact: Planned contact of each foot, shape (n, 2) bool.
        swing_phase: Normalised swing time s in (0, 1) of a swinging foot, 0 otherwise,
            shape (n, 2) [-].
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    yaw: np.ndarray
    yaw_rate: np.ndarray
    contact: np.ndarray
    swing_phase: np.ndarray

    def __post_init__(self) -> None:
        for name in (
            "t",
            "position",
            "velocity",
            "acceleration",
            "yaw",
            "yaw_rate",
            "contact",
            "swing_phase",
        ):
            getattr(self, name).flags.writeable = False

    def transforms(self, k: int) -> np.ndarray:
        """Sole transforms ``[T_world_lsole, T_world_rsole]`` at sample k, shape (2, 4, 4)."""
        c = np.cos(self.yaw[k])
        s = np.sin(self.yaw[k])
        T = np.zeros((2, 4, 4))
        T[:, 0, 0] = c
        T[:, 0, 1] = -s
        T[:, 1, 0] = s
        T[:, 1, 1] = c
        T[:, 2, 2] = 1.0
        T[:, 3, 3] = 1.0
        T[:, :3, 3] = self.position[k]
        return T


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _window_quintic(
    s: np.ndarray, start: float, end: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The quintic q(σ) = 10σ³ - 15σ⁴ + 6σ⁵ on a window of the swing and its s-derivatives.

    σ = clip((s - start) / (end - start), 0, 1); returns q, dq/ds, d²q/ds².
    """
    w = end - start
    x = np.clip((s - start) / w, 0.0, 1.0)
    x2 = x * x
    q = x2 * x * (10.0 - 15.0 * x + 6.0 * x2)
    dq = 30.0 * x2 * (1.0 - x) ** 2 / w
    ddq = 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x) / (w * w)
    return q, dq, ddq


def foot_trajectories(
    schedule: GaitSchedule,
    t: np.ndarray,
    swing_height: float,
    horizontal_end: float = 1.0,
    horizontal_start: float = 0.0,
    rise_end: float | None = None,
    fall_start: float | None = None,
) -> FootTrajectories:
    """Sole positions, velocities, accelerations, yaw and contacts of both feet (vectorised).

    Args:
        schedule: Gait schedule (its plan gives the placements, its SS phases the swings).
        t: Sample times, shape (n,) [s].
        swing_height: Apex H of the swing foot above the lift-off/touch-down line [m] (>= 0).
        horizontal_end: Normalised swing time s_h in (0, 1] at which the horizontal motion
            (and the yaw) ends: they follow q(min(s / s_h, 1)), so that for s_h < 1 the
            sole comes down vertically over its touch-down placement (an obstacle met
            early is then met at the planned position, not while the foot still travels).
        horizontal_start: Normalised swing time at which the horizontal motion starts
            (the sole first rises: a box edge just ahead of the toes is cleared).
        rise_end: ``None``: the height bump h(s) above. Otherwise the sole rises by a
            quintic over [0, rise_end] to H, stays there and comes down by a quintic over
            [fall_start, 1].
        fall_start: Start of the descent when ``rise_end`` is set (>= rise_end).

    Returns:
        The trajectories of both feet.

    Raises:
        ParameterError: Negative or non-finite ``swing_height``.
    """
    _check_profile(swing_height, horizontal_start, horizontal_end, rise_end, fall_start)
    t = np.asarray(t, dtype=float)
    n = t.shape[0]
    plan = schedule.plan
    transitions = plan.transitions()
    ss = schedule.ss_phases()
    lift, land = schedule.starts[ss], schedule.ends[ss]
    contact = _planned_contacts(schedule, t)
    if lift.size == 0:  # no step: both feet stand at their initial placements
        pos, yaw = _standing(
            plan, np.zeros(0, dtype=np.int64), np.zeros((0, 3)), np.zeros(0), land, t
        )
        z = np.zeros((n, 2, 3))
        return FootTrajectories(
            t.copy(), pos, z, z.copy(), yaw, np.zeros((n, 2)), contact, np.zeros((n, 2))
        )
    swing_side = np.array([tr.touch_down.index for tr in transitions], dtype=np.int64)
    p_from = np.array([tr.lift_off.position for tr in transitions]).reshape(-1, 3)
    p_to = np.array([tr.touch_down.position for tr in transitions]).reshape(-1, 3)
    y_from = np.array([tr.lift_off.yaw for tr in transitions], dtype=float)
    y_to = np.array([tr.touch_down.yaw for tr in transitions], dtype=float)
    pos, yaw = _standing(plan, swing_side, p_to, y_to, land, t)
    # Swinging foot (at most one at a time): samples strictly inside a SS phase.
    vel, acc = np.zeros((n, 2, 3)), np.zeros((n, 2, 3))
    yaw_rate, phase = np.zeros((n, 2)), np.zeros((n, 2))
    tol = 1e-9  # boundary samples up to rounding count as standing (s = 0 or 1)
    last = np.searchsorted(lift, t, side="right") - 1
    kk = np.maximum(last, 0)
    idx = np.flatnonzero((last >= 0) & (t > lift[kk] + tol) & (t < land[kk] - tol))
    if idx.size:
        k = kk[idx]
        foot = swing_side[k]
        d = land[k] - lift[k]
        s = (t[idx] - lift[k]) / d
        q, dq, ddq = _window_quintic(s, horizontal_start, horizontal_end)
        h, dh, ddh = _height_profile(s, swing_height, rise_end, fall_start)
        delta = p_to[k] - p_from[k]
        dy = _wrap(y_to[k] - y_from[k])
        pos[idx, foot] = p_from[k] + delta * q[:, None]
        pos[idx, foot, 2] += h
        vel[idx, foot] = delta * (dq / d)[:, None]
        vel[idx, foot, 2] += dh / d
        acc[idx, foot] = delta * (ddq / (d * d))[:, None]
        acc[idx, foot, 2] += ddh / (d * d)
        yaw[idx, foot] = y_from[k] + dy * q
        yaw_rate[idx, foot] = dy * dq / d
        phase[idx, foot] = s
    return FootTrajectories(t.copy(), pos, vel, acc, yaw, yaw_rate, contact, phase)


def _check_profile(
    swing_height: float,
    horizontal_start: float,
    horizontal_end: float,
    rise_end: float | None,
    fall_start: float | None,
) -> None:
    """Raise :class:`ParameterError` for a swing profile :func:`foot_trajectories` refuses."""
    if not math.isfinite(swing_height) or swing_height < 0:
        raise ParameterError("swing_height", swing_height, "must be finite and >= 0 [m]")
    if not 0.0 <= horizontal_start < horizontal_end <= 1.0:
        raise ParameterError(
            "horizontal_end", horizontal_end, "must be in (horizontal_start, 1], start >= 0"
        )
    if rise_end is not None:
        fs = rise_end if fall_start is None else fall_start
        if not 0.0 < rise_end <= fs < 1.0:
            raise ParameterError("fall_start", fall_start, "must satisfy 0 < rise_end <= it < 1")


def _standing(
    plan: FootstepPlan,
    swing_side: np.ndarray,
    p_to: np.ndarray,
    y_to: np.ndarray,
    land: np.ndarray,
    t: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Each foot at its placement after its last touch-down (piecewise constant) [m, rad]."""
    n = t.shape[0]
    pos, yaw = np.empty((n, 2, 3)), np.empty((n, 2))
    initial = (plan.left_start, plan.right_start)
    for foot in range(len(SIDES)):  # the two feet, not a per-tick loop
        mine = np.flatnonzero(swing_side == foot)
        placed = np.concatenate([np.asarray(initial[foot].position, dtype=float)[None], p_to[mine]])
        placed_yaw = np.concatenate([[initial[foot].yaw], y_to[mine]])
        j = np.searchsorted(land[mine], t + 1e-9, side="right")
        pos[:, foot] = placed[j]
        yaw[:, foot] = placed_yaw[j]
    return pos, yaw


def _height_profile(
    s: np.ndarray, swing_height: float, rise_end: float | None, fall_start: float | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Swing height above the lift-off/touch-down line and its s-derivatives [m].

    ``rise_end`` ``None``: the bump ``h = 64 H (s (1 - s))³``; otherwise a quintic rise
    over [0, rise_end], a hold at H and a quintic descent over [fall_start, 1].
    """
    if rise_end is None:
        u, du = s * (1.0 - s), 1.0 - 2.0 * s
        H = swing_height
        return 64.0 * H * u**3, 192.0 * H * u * u * du, 384.0 * H * u * (du * du - u)
    up, dup, ddup = _window_quintic(s, 0.0, rise_end)
    dn, ddn, dddn = _window_quintic(s, rise_end if fall_start is None else fall_start, 1.0)
    return swing_height * (up - dn), swing_height * (dup - ddn), swing_height * (ddup - dddn)


def _planned_contacts(schedule: GaitSchedule, t: np.ndarray) -> np.ndarray:
    """(n, 2) bool: every foot in contact but the swing foot of a single-support phase."""
    ph = schedule.phase_index(t)
    in_ss = schedule.kinds[ph] == PhaseKind.SS
    contact = np.ones((t.shape[0], 2), dtype=bool)
    swing_foot = 1 - schedule.support[ph][in_ss].astype(np.int64)
    contact[np.flatnonzero(in_ss), swing_foot] = False
    return contact


@dataclass(frozen=True)
class LandingConfig(ConfigBase):
    """Early-contact handling of the swing foot (:class:`LandingAdapter`).

    Attributes:
        enabled: Detect early contacts (``False``: the swing follows the plan blindly).
        force_threshold: [N] measured vertical force on a swinging foot above which it
            counts as landed.
        confirm_samples: [-] consecutive samples above ``force_threshold`` needed (1: the
            first one). With 1 a single noisy or spiking F/T sample is taken for a
            touch-down (``walk_uneven`` fell under 1 % F/T noise, ±20 N bias and 1000 N
            spikes); 3 (8 ms later) survives them. Until session 3 the default was 1,
            because the foot then pushed on an unknown box 8 ms longer and the robot
            bounced off it; ``AnkleComplianceConfig.landed_force_limit`` now absorbs that
            impact.
        min_swing_phase: [-] normalised swing time before which a force is not taken as a
            landing (lift-off transients).
        horizontal_end: [-] normalised swing time at which the swing's horizontal motion
            ends (:func:`foot_trajectories`; 1 with ``horizontal_start: 0`` and
            ``rise_end: null``: the pattern's plain swing). The defaults (horizontal motion
            over [0.15, 0.75], rise over [0, 0.35], descent over [0.45, 1]) lift the toes
            above a 2.5 cm edge right ahead before moving forward and come down over the
            placement, so that an unknown obstacle is met from above, where it lies.
        horizontal_start: [-] normalised swing time at which it starts.
        rise_end: [-] ``None``: the plain height bump; otherwise the end of the rise of the
            rise-hold-fall height profile (:func:`foot_trajectories`).
        fall_start: [-] start of its descent.
        decay_start: [-] normalised swing time until which a foot that stood on an
            obstacle keeps its height offset; it then decays over the rest of the swing
            (0: from lift-off). With ``decay_start`` at ``horizontal_end`` and
            ``fall_start``, a foot stepping down from an unknown obstacle travels at the
            swing height above it and comes down vertically over its placement.
    """

    enabled: bool = True
    force_threshold: Annotated[float, Positive] = 40.0
    confirm_samples: Annotated[int, Range(1, None)] = 3
    min_swing_phase: Annotated[float, Range(0.0, 1.0)] = 0.5
    horizontal_end: Annotated[float, Range(0.0, 1.0, lo_open=True)] = 0.75
    horizontal_start: Annotated[float, Range(0.0, 1.0)] = 0.15
    rise_end: Annotated[float, Range(0.0, 1.0, lo_open=True)] | None = 0.35
    fall_start: Annotated[float, Range(0.0, 1.0)] | None = 0.45
    decay_start: Annotated[float, Range(0.0, 1.0, hi_open=True)] = 0.0


class LandingAdapter:
    """Height offsets of the soles from early contacts with unknown terrain.

    A swinging foot that measures ``f_z > force_threshold`` after ``min_swing_phase`` of
    its swing has met the ground (an obstacle) early: from that tick its sole is not
    commanded lower than the height it touched at, ``z_cmd = max(z_plan, z_touch)``, i.e.
    a height offset ``h = max(z_touch - z_plan, 0)`` that stays while the foot stands
    (the foot is *treated as landed*; the ankle compliance, Eqs. (18)-(20), handles the
    remaining force error about that height). The swing position leveling's displacement
    (:meth:`SoleLeveler.level_positions`) is not part of that height: it decays after the
    touch, so the sole target moves by the few millimetres it carried. During the foot's
    next swing the offset decays to zero with the swing's quintic, ``h = h_0 (1 - q(s))``,
    so that the next touch-down aims at the planned (flat) ground again.

    Args:
        config: Threshold and phase gate.

    Example::

        land = LandingAdapter(LandingConfig())
        h = land.update(fz_meas, contact_planned, swing_phase, z_planned)
        T_sole[:, 2, 3] += h
    """

    def __init__(self, config: LandingConfig | None = None) -> None:
        self.config = config if config is not None else LandingConfig()
        self.offset = np.zeros(2)
        self.touched = np.zeros(2, dtype=bool)
        self._above = [0, 0]  # consecutive samples above the threshold, per foot
        self._h0 = np.zeros(2)
        self._z_touch = np.zeros(2)
        self._was_swinging = np.zeros(2, dtype=bool)

    def reset(self) -> None:
        """Forget every contact and offset."""
        self.offset.fill(0.0)
        self.touched.fill(False)
        self._above = [0, 0]
        self._h0.fill(0.0)
        self._was_swinging.fill(False)

    def update(
        self, fz: np.ndarray, contact: np.ndarray, swing_phase: np.ndarray, z_planned: np.ndarray
    ) -> np.ndarray:
        """One tick: the sole height offsets (2,) [m] to add to the planned soles.

        Args:
            fz: Measured vertical force per foot (2,) [N].
            contact: Planned contact per foot (2,) bool.
            swing_phase: Normalised swing time per foot (2,) [-] (0 when standing).
            z_planned: Planned sole height per foot (2,) [m].
        """
        cfg = self.config
        if not cfg.enabled:
            return self.offset
        offset, touched, h0, z_touch = self.offset, self.touched, self._h0, self._z_touch
        for i in (0, 1):
            swing = not contact[i]
            if swing and not self._was_swinging[i]:  # lift-off: decay from the held offset
                h0[i] = offset[i]
                touched[i] = False
            self._was_swinging[i] = swing
            s = float(swing_phase[i])
            decay = float(h0[i]) * (1.0 - _quintic(s, cfg.decay_start))
            self._above[i] = self._above[i] + 1 if fz[i] > cfg.force_threshold else 0
            early = s >= cfg.min_swing_phase and self._above[i] >= cfg.confirm_samples
            if swing and not touched[i] and early:  # touched: held at its commanded height
                z_touch[i] = z_planned[i] + decay
                touched[i] = True
            if swing:
                offset[i] = max(float(z_touch[i] - z_planned[i]), 0.0) if touched[i] else decay
        return offset


def _quintic(s: float, start: float) -> float:
    """The swing's quintic ``q(s) = s³ (10 - 15 s + 6 s²)`` of the phase after ``start``."""
    s = (s - start) / (1.0 - start) if s > start else 0.0
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


@dataclass(frozen=True)
class LevelingConfig(ConfigBase):
    """Swing-foot leveling by the measured torso tilt (:class:`SoleLeveler`).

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
            tilt, clamped to ``limit``, rate-limited); ``0``: orientation only (sessions
            1-5). Not in the paper. 0.5: the best of 0.3, 0.5 and 1.0 over 300 sweep
            runs (``docs/walking.md``, *Session 6*).
        position_decay_time: [s] time constant with which the position correction of a
            foot that stands returns to zero: fast, so that the two loaded feet are not
            held in a bent geometry (0.3 s, the orientation's, gave 162 of 180 sweep runs
            against 174 at 0.04 s; ``docs/walking.md``, *Session 6*), but continuous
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
