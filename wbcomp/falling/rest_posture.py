"""The resting posture after a forward fall: hands and knees on the ground, chosen by the statics.

Once the hands have landed, the protective motion of ref. [19] keeps going to the posture
it was optimised to reach at the chest touchdown (the legs extended, the torso low); held
off the ground by the arms, the robot then rests as a plank on its toes and hands, the hands
far ahead of the shoulders, and the shoulders are back-driven at their torque limit.

:func:`rest_candidates` lists resting postures on the knees and hands around the posture
of the modelled hand touchdown: a grid over the hip pitch, shoulder pitch and elbow (both
sides alike, :class:`RestPostureConfig`), each candidate placed on the ground by
:func:`place_on_knees_and_hands` and scored by the worst arm-joint torque ratio of the
resting load (:mod:`wbcomp.falling.arm_statics`: the hands carry the weight share of a
robot resting on its knees, ``τ = −Jᵀ F``; the knees and hips take the rest of the
weight). A candidate keeps the chest and the soles off the ground and every joint inside
its range. :func:`select_rest_posture` picks the one for a knee-to-hand distance (that of
the touchdown, modelled or measured: neither contact has to slide), :func:`fit_distance`
fits its hips to the distance exactly; :func:`choose_rest_posture` is both in one call.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Annotated, Any, NamedTuple

import numpy as np
import pinocchio as pin

from ..config import ConfigBase, NonNegative, Positive, Range
from ..exceptions import ControlError
from . import arm_statics
from .config import check_built

__all__ = [
    "RestPostureConfig",
    "RestCandidate",
    "choose_rest_posture",
    "fit_distance",
    "knee_hand_distance",
    "motion_touchdown",
    "place_on_knees_and_hands",
    "rest_candidate",
    "rest_candidates",
    "select_rest_posture",
]

SIDES = ("left", "right")


def _grid(lo: float, hi: float, step: float) -> tuple[float, ...]:
    n = round((hi - lo) / step)
    return tuple(round(lo + i * step, 6) for i in range(n + 1))


@dataclass(frozen=True)
class RestPostureConfig(ConfigBase):
    """Search of the resting posture (:func:`choose_rest_posture`).

    Sources: wbcomp's estimates (the ranges cover the postures with the hands near the
    shoulders on BHR-6P; the clearances are a hand's width).

    Attributes:
        max_torque_ratio: Worst arm-joint ``|τ|/τ_max`` a resting posture may have: among
            the candidates within it the one of the smallest joint change is taken (0.6:
            a 40 % margin, twice the 20 % required, for the friction and the plant's
            spread that the statics leave out), else the one of the least ratio.
        hip_offsets: [rad] hip pitch changes tried, relative to the touchdown posture.
        shoulder_offsets: [rad] shoulder pitch changes tried, relative to the touchdown
            posture (positive: the arm swings back, towards the knees, on BHR-6P).
        elbow_values: [rad] elbow angles tried (absolute; 0 is straight).
        distance_tolerance: [m] largest change of the knee-to-hand distance.
        min_chest_height: [m] lowest point of the chest pad above the ground.
        min_sole_height: [m] lowest point of either sole above the ground.
        joint_margin: [rad] distance kept from every joint limit.
    """

    max_torque_ratio: Annotated[float, Range(0.0, 1.0)] = 0.6
    hip_offsets: tuple[float, ...] = field(default_factory=lambda: _grid(-0.9, 0.9, 0.15))
    shoulder_offsets: tuple[float, ...] = field(default_factory=lambda: _grid(-0.9, 1.2, 0.15))
    elbow_values: tuple[float, ...] = (-0.3, -0.15, 0.0)
    distance_tolerance: Annotated[float, Positive] = 0.05
    min_chest_height: Annotated[float, NonNegative] = 0.1
    min_sole_height: Annotated[float, NonNegative] = 0.01
    joint_margin: Annotated[float, NonNegative] = 0.05

    def __post_init__(self) -> None:
        check_built(self)


class RestCandidate(NamedTuple):
    """A posture resting on its knees and hands, with its statics.

    Attributes:
        q: (nq,) full configuration (base placed by :func:`place_on_knees_and_hands`).
        distance: [m] forward distance from the knee pads to the hand pads.
        chest_height: [m] lowest chest pad point above the ground.
        sole_height: [m] lowest sole point above the ground.
        torque_ratio: worst ``|τ|/τ_max`` of the arm joints under the resting load.
        change: [rad] sum of |Δq| from the posture the search started from.
    """

    q: np.ndarray
    distance: float
    chest_height: float
    sole_height: float
    torque_ratio: float
    change: float = 0.0


def _pad_points(robot: Any, data: Any, frames: tuple[str, ...]) -> np.ndarray:
    """(n, 3) [m] world points of the contact bodies on ``frames`` (frames already placed)."""
    out = []
    for body in robot.contact_bodies:
        if body.frame in frames:
            T = data.oMf[robot.frame_id(body.frame)]
            out.append(np.asarray(body.points, dtype=float) @ T.rotation.T + T.translation)
    if not out:
        raise ControlError(f"the robot has no contact body on {frames}")
    return np.vstack(out)


def _pads(robot: Any) -> dict[str, tuple[str, ...]]:
    f = robot.frames
    return {
        "knees": (f.l_knee, f.r_knee),
        "hands": (f.l_hand, f.r_hand),
        "chest": (f.chest,),
        "soles": (f.l_sole, f.r_sole),
    }


def _pitch(x: np.ndarray, z: np.ndarray, theta: float) -> np.ndarray:
    """Heights of points (x, z) after a rotation ``theta`` [rad] about +y (forward: > 0)."""
    return -math.sin(theta) * x + math.cos(theta) * z


def place_on_knees_and_hands(robot: Any, q_joints: np.ndarray) -> np.ndarray | None:
    """(nq,) configuration with the lowest knee and hand pad points on the ground (z = 0).

    The whole body is pitched forwards about +y (bisection on the pitch in [0, π/2]) until
    the lowest hand point is as low as the lowest knee point, then lowered onto the ground.

    Args:
        robot: The :class:`wbcomp.Robot`.
        q_joints: (n_joints,) [rad] joint angles.

    Returns:
        The configuration, or ``None`` if no forward pitch puts both on the ground.
    """
    q0 = robot.configuration(np.asarray(q_joints, dtype=float))
    data = robot.data
    pin.framesForwardKinematics(robot.model, data, q0)
    pads = _pads(robot)
    knees = _pad_points(robot, data, pads["knees"])
    hands = _pad_points(robot, data, pads["hands"])

    def gap(theta: float) -> float:
        low_hand = _pitch(hands[:, 0], hands[:, 2], theta).min()
        return float(low_hand - _pitch(knees[:, 0], knees[:, 2], theta).min())

    lo, hi = 0.0, 0.5 * math.pi
    if gap(lo) < 0.0 or gap(hi) > 0.0:
        return None
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if gap(mid) > 0.0 else (lo, mid)
    theta = 0.5 * (lo + hi)
    c, s = math.cos(theta), math.sin(theta)
    R = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    z = _pitch(knees[:, 0], knees[:, 2], theta).min()
    return robot.configuration(q0[7:], np.array([0.0, 0.0, -z]), R @ _base_rotation(q0))


def _base_rotation(q: np.ndarray) -> np.ndarray:
    return pin.Quaternion(np.asarray(q[3:7], dtype=float)).toRotationMatrix()


def rest_candidate(robot: Any, q_joints: np.ndarray) -> RestCandidate | None:
    """The posture ``q_joints`` placed on its knees and hands, with its arm statics.

    Returns:
        The candidate, or ``None`` if it cannot rest on knees and hands (hands behind the
        knees, or no placement).
    """
    q = place_on_knees_and_hands(robot, q_joints)
    if q is None:
        return None
    data = robot.data
    pin.framesForwardKinematics(robot.model, data, q)
    pads = _pads(robot)
    rear = float(_pad_points(robot, data, pads["knees"])[:, 0].mean())
    distance = float(_pad_points(robot, data, pads["hands"])[:, 0].mean()) - rear
    if distance <= 0.0:
        return None
    chest = float(_pad_points(robot, data, pads["chest"])[:, 2].min())
    soles = float(_pad_points(robot, data, pads["soles"])[:, 2].min())
    forces = arm_statics.resting_hand_forces(robot, q, rear)
    ratio = arm_statics.torque_ratio(robot, arm_statics.arm_static_torques(robot, q, forces))
    return RestCandidate(q, distance, chest, soles, ratio)


def knee_hand_distance(robot: Any, q: np.ndarray) -> float:
    """[m] horizontal distance from the knee pads to the hand pads along the base heading.

    The heading is the horizontal direction normal to the base's lateral (y) axis,
    ``y_base × e_z``: a forward pitch, however far (the pelvis of a robot on its knees and
    hands may point its x axis straight down or past it), leaves it forwards, where the
    horizontal part of the base x axis vanishes and then turns backwards.

    Args:
        robot: The :class:`wbcomp.Robot`.
        q: (nq,) full configuration (only its orientation and joints matter).
    """
    data = robot.data
    pin.framesForwardKinematics(robot.model, data, np.asarray(q, dtype=float))
    pads = _pads(robot)
    delta = _pad_points(robot, data, pads["hands"]).mean(0)
    delta -= _pad_points(robot, data, pads["knees"]).mean(0)
    heading = np.cross(_base_rotation(q)[:, 1], np.array([0.0, 0.0, 1.0]))
    heading[2] = 0.0
    norm = float(np.linalg.norm(heading))
    heading = heading / norm if norm > 1e-9 else np.array([1.0, 0.0, 0.0])
    return float(delta @ heading)


def _joint_sets(robot: Any, hip_joints: tuple[str, ...]) -> tuple[list[int], list[int], list[int]]:
    """Joint-vector indices of (hip pitch, shoulder pitch, elbow), both sides."""
    hips = [robot.joint_q_index(n) - 7 for n in hip_joints]
    shoulders = [robot.joint_q_index(robot.arm_joints[s][0]) - 7 for s in SIDES]
    elbows = [robot.joint_q_index(robot.arm_joints[s][2]) - 7 for s in SIDES]
    return hips, shoulders, elbows


def rest_candidates(
    robot: Any,
    q_touchdown: np.ndarray,
    config: RestPostureConfig | None = None,
    hip_joints: tuple[str, ...] = ("l_hip_pitch", "r_hip_pitch"),
) -> list[RestCandidate]:
    """Every grid posture near a touchdown posture that can rest on its knees and hands.

    Args:
        robot: The :class:`wbcomp.Robot`.
        q_touchdown: (n_joints,) [rad] joint angles at the hand touchdown.
        config: Search settings (the grid, clearances, joint margin).
        hip_joints: The hip pitch joints (``ProtectiveMotionConfig.joints.hip_pitch``).

    Returns:
        The candidates inside the joint ranges with the chest and soles off the ground,
        each with its joint change from ``q_touchdown``.
    """
    cfg = config or RestPostureConfig()
    start = np.asarray(q_touchdown, dtype=float)
    hips, shoulders, elbows = _joint_sets(robot, hip_joints)
    e = elbows[0]  # the elbow flexes towards the larger side of its range
    sign = -1.0 if abs(robot.q_min[e]) > abs(robot.q_max[e]) else 1.0
    lo = np.asarray(robot.q_min) + cfg.joint_margin
    hi = np.asarray(robot.q_max) - cfg.joint_margin
    out = []
    for dh, ds, elbow in itertools.product(cfg.hip_offsets, cfg.shoulder_offsets, cfg.elbow_values):
        q = start.copy()
        q[hips] += dh
        q[shoulders] += ds
        q[elbows] = sign * abs(elbow)
        if np.any(q < lo) or np.any(q > hi):
            continue
        cand = rest_candidate(robot, q)
        if cand is None or cand.chest_height < cfg.min_chest_height:
            continue
        if cand.sole_height >= cfg.min_sole_height:
            out.append(cand._replace(change=float(np.abs(q - start).sum())))
    return out


def select_rest_posture(
    candidates: list[RestCandidate], distance: float, config: RestPostureConfig | None = None
) -> RestCandidate:
    """The candidate for a knee-to-hand distance ``distance`` [m].

    Among the candidates within ``distance_tolerance`` of it (none: those of the nearest
    distance), the one of the smallest joint change whose arm torque ratio is within
    ``max_torque_ratio``, else the one of the least ratio.

    Raises:
        ControlError: No candidate at all.
    """
    cfg = config or RestPostureConfig()
    if not candidates:
        raise ControlError("no resting posture on knees and hands (rest.posture ranges)")
    gaps = np.array([abs(c.distance - distance) for c in candidates])
    near = gaps <= max(cfg.distance_tolerance, float(gaps.min()) + 1e-3)
    pool = [c for c, keep in zip(candidates, near, strict=True) if keep]

    def score(c: RestCandidate) -> tuple[float, float]:
        within = c.torque_ratio <= cfg.max_torque_ratio
        return (0.0, c.change) if within else (c.torque_ratio, c.change)

    return min(pool, key=score)


def fit_distance(
    robot: Any,
    candidate: RestCandidate,
    distance: float,
    hip_joints: tuple[str, ...] = ("l_hip_pitch", "r_hip_pitch"),
    span: float = 0.3,
) -> RestCandidate:
    """The candidate with its hip pitch changed so that it rests at ``distance`` [m] exactly.

    On the ground the knee-to-hand distance is closed by the contacts: a posture of another
    distance makes the servos fight the friction, the weakest joint (the shoulder) at its
    torque limit and the hands sliding. A bisection on a common hip pitch change within
    ``±span`` [rad] removes the difference; the candidate is kept if it cannot.
    """
    hips = [robot.joint_q_index(n) - 7 for n in hip_joints]
    base = candidate.q[7:].copy()

    def gap(dh: float) -> float:
        q = base.copy()
        q[hips] += dh
        placed = place_on_knees_and_hands(robot, q)
        return math.inf if placed is None else knee_hand_distance(robot, placed) - distance

    lo, hi = -span, span
    g_lo, g_hi = gap(lo), gap(hi)
    if not (math.isfinite(g_lo) and math.isfinite(g_hi)) or g_lo * g_hi > 0.0:
        return candidate
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        g = gap(mid)
        if not math.isfinite(g):
            return candidate
        lo, hi, g_lo = (mid, hi, g) if g * g_lo > 0.0 else (lo, mid, g_lo)
    q = base.copy()
    q[hips] += 0.5 * (lo + hi)
    fitted = rest_candidate(robot, q)
    return candidate if fitted is None else fitted._replace(change=candidate.change)


def motion_touchdown(robot: Any, motion: Any) -> tuple[np.ndarray, float]:
    """Joint angles (n_joints,) [rad] and knee-to-hand distance [m] of a motion's touchdown.

    Args:
        robot: The :class:`wbcomp.Robot`.
        motion: The :class:`~wbcomp.falling.ProtectiveMotion` (its ``hand_contact_time``,
            or the chest touchdown if the modelled hands never land).
    """
    t = motion.hand_contact_time
    if not math.isfinite(t):
        t = motion.chest_contact_time
    return motion.sample(t), knee_hand_distance(robot, motion.configuration(t))


def choose_rest_posture(
    robot: Any,
    q_touchdown: np.ndarray,
    distance: float,
    config: RestPostureConfig | None = None,
    hip_joints: tuple[str, ...] = ("l_hip_pitch", "r_hip_pitch"),
) -> RestCandidate:
    """:func:`select_rest_posture` among the :func:`rest_candidates` of a touchdown posture.

    Args:
        robot: The :class:`wbcomp.Robot`.
        q_touchdown: (n_joints,) [rad] joint angles at the hand touchdown.
        distance: [m] knee-to-hand distance to rest at.
        config: Search settings.
        hip_joints: The hip pitch joints.
    """
    candidates = rest_candidates(robot, q_touchdown, config, hip_joints)
    return select_rest_posture(candidates, distance, config)
