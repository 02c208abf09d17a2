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
[s_f, 1]); :class:`~wbcomp.walking.landing.LandingAdapter` handles a swing foot that
touches the ground before its planned touch-down.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exceptions import ParameterError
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
