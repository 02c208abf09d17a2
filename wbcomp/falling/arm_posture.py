"""The arms of the protective motion, from the robot's kinematics rather than joint names.

An arm is the chain of actuated joints from the torso to the hand frame (:func:`arm_chain`):
BHR-6P's shoulder pitch, shoulder roll and elbow; Talos' seven arm joints. Its parts:

* the elbow: the description's elbow role (``robot.arm_joints[side][2]``);
* the shoulder joints: the chain joints above the elbow; the shoulder centre
  (:func:`shoulder_centre`) is the origin of the last of them (BHR-6P: the shoulder pitch and
  roll axes cross there; Talos: its shoulder's second and third axes);
* the wrist joints below the elbow keep their standing angles.

:func:`swing_arm` poses an arm for a forward swing ``φ`` [rad] about the lateral (world y)
axis: the shoulder→hand vector of the standing arm (elbow at its protective bend) rotated by
``φ`` forwards is the target of an IK over the shoulder joints (Gauss-Newton with the joint
range as a box, warm-started along the swing); :func:`swing_range` gives the swings it
reaches. A shoulder pitch joint (BHR-6P) solves it alone; Talos, whose first shoulder joint
turns about the vertical, solves it by its three shoulder joints together.

:func:`strut_arm` poses an arm as a strut instead: the elbow on its extension stop and the
shoulder→hand vector straight down (world), the shoulder joints inside given bounds (the
reach of the time left at their velocity limits). A ground force along that line loads no
joint but through the stops and the small offsets of the links from the line.

:func:`compliance_joints` names the three compliant joints of each arm for Eqs. (30)-(31) in
the order (swing, roll, elbow) the task files' ``offset_limit`` uses: the shoulder joint whose
world axis in a given posture (the protective posture at the hand touchdown) lies closest to
the lateral axis (it moves the hand most vertically), the one of the others closest to the
forward axis, and the elbow.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import ControlError

__all__ = [
    "arm_chain",
    "compliance_joints",
    "elbow_stop",
    "shoulder_centre",
    "shoulder_joints",
    "strut_arm",
    "strut_length",
    "swing_arm",
    "swing_range",
]

SIDES = ("left", "right")
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: [rad] distance kept from the joint limits by the IK (wbcomp's choice).
LIMIT_MARGIN = 0.05
#: [rad] largest swing increment of one warm-started IK solve (wbcomp's choice).
SWING_STEP = 0.1
#: [m²] Levenberg-Marquardt damping of the IK (wbcomp's choice: steps stay bounded near the
#: singular postures of a shoulder whose first and third axes align).
DAMPING = 1e-4
#: [rad] largest joint step of one IK iteration (wbcomp's choice).
MAX_STEP = 0.1
#: [-] IK residual, in arm lengths (shoulder centre to hand), beyond which a swing counts as
#: out of reach (wbcomp's choice: 5 %, a joint held at its range's margin).
REACH_TOLERANCE = 0.05


def arm_chain(robot: Any, side: str) -> tuple[str, ...]:
    """Actuated joints from the torso to the hand frame of ``side``, torso first."""
    model = robot.model
    hand = model.frames[robot.frame_id(robot.frames.hand(side))].parentJoint
    torso = model.frames[robot.frame_id(robot.frames.torso)].parentJoint
    above_torso = set(model.supports[torso])
    return tuple(model.names[j] for j in model.supports[hand] if j not in above_torso)


def shoulder_joints(robot: Any, side: str) -> tuple[str, ...]:
    """The chain joints above the elbow (``robot.arm_joints[side][2]``)."""
    chain = arm_chain(robot, side)
    elbow = robot.joint_name(robot.arm_joints[side][2])
    if elbow not in chain or chain.index(elbow) == 0:
        raise ControlError(f"the {side} elbow {elbow!r} has no shoulder joint above it")
    return chain[: chain.index(elbow)]


def shoulder_centre(robot: Any, q: np.ndarray, side: str) -> np.ndarray:
    """(3,) [m] world position of the shoulder centre of ``side`` at configuration ``q``."""
    return robot.fk(q).oMi[robot.joint_id(shoulder_joints(robot, side)[-1])].translation.copy()


def _axes(robot: Any, q: np.ndarray, joints: tuple[str, ...]) -> np.ndarray:
    """(n, 3) world axes of ``joints`` at ``q``."""
    data = robot.model.createData()
    pin.computeJointJacobians(robot.model, data, q)
    rows = []
    for j in joints:
        jac = pin.getJointJacobian(robot.model, data, robot.joint_id(j), _LWA)
        rows.append(jac[3:, robot.joint_v_index(j)])
    return np.array(rows)


def compliance_joints(robot: Any, q: np.ndarray) -> dict[str, tuple[str, str, str]]:
    """Per side (swing, roll, elbow): the compliant arm joints in posture ``q`` (nq,)."""
    out = {}
    for side in SIDES:
        shoulder = shoulder_joints(robot, side)
        if len(shoulder) < 2:
            raise ControlError(f"the {side} arm has one shoulder joint; its compliance needs two")
        axes = np.abs(_axes(robot, q, shoulder))
        i_swing = int(np.argmax(axes[:, 1]))
        rest = [i for i in range(len(shoulder)) if i != i_swing]
        i_roll = rest[int(np.argmax(axes[rest, 0]))]
        elbow = robot.joint_name(robot.arm_joints[side][2])
        out[side] = (shoulder[i_swing], shoulder[i_roll], elbow)
    return out


def _solve(
    robot: Any,
    q: np.ndarray,
    side: str,
    arm: np.ndarray,
    v_idx: np.ndarray,
    bounds: tuple[np.ndarray, np.ndarray] | None = None,
) -> float:
    """Gauss-Newton IK of the shoulder→hand vector of ``side`` onto ``arm`` (``q`` in place).

    The unknowns are the joints at ``v_idx``, kept inside their range minus ``LIMIT_MARGIN``
    and inside ``bounds`` (lower, upper [rad] per unknown) if given.

    Returns:
        [m] the distance left between the shoulder→hand vector and ``arm``.
    """
    model, data = robot.model, robot.model.createData()
    fid = robot.frame_id(robot.frames.hand(side))
    centre = robot.joint_id(shoulder_joints(robot, side)[-1])
    qi = v_idx + 1  # 1-DoF joints after the free flyer: idx_q = idx_v + 1
    lo = np.asarray(robot.q_min)[v_idx - 6] + LIMIT_MARGIN
    hi = np.asarray(robot.q_max)[v_idx - 6] - LIMIT_MARGIN
    if bounds is not None:
        lo, hi = np.maximum(lo, bounds[0]), np.minimum(hi, bounds[1])
    err = np.zeros(3)
    for _ in range(200):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        err = arm - (data.oMf[fid].translation - data.oMi[centre].translation)
        if float(err @ err) < 1e-24:
            break
        jac = (
            pin.getFrameJacobian(model, data, fid, _LWA)[:3, v_idx]
            - pin.getJointJacobian(model, data, centre, _LWA)[:3, v_idx]
        )
        step = np.linalg.solve(jac.T @ jac + DAMPING * np.eye(len(v_idx)), jac.T @ err)
        norm = float(np.linalg.norm(step))
        if norm > MAX_STEP:
            step *= MAX_STEP / norm
        q[qi] = np.clip(q[qi] + step, np.minimum(lo, q[qi]), np.maximum(hi, q[qi]))
        if float(step @ step) < 1e-26:
            break
    pin.framesForwardKinematics(model, data, q)
    return float(np.linalg.norm(arm - (data.oMf[fid].translation - data.oMi[centre].translation)))


def _swings(
    robot: Any, q_bent: np.ndarray, side: str, forward: float
) -> Iterator[tuple[float, np.ndarray, float]]:
    """Yield (swing [rad], configuration, IK residual [m]) along the swing to ``forward``."""
    q = np.array(q_bent, dtype=float)
    arm = robot.fk(q).oMf[robot.frame_id(robot.frames.hand(side))].translation - shoulder_centre(
        robot, q, side
    )
    v_idx = np.array([robot.joint_v_index(j) for j in shoulder_joints(robot, side)])
    steps = max(1, math.ceil(abs(forward) / SWING_STEP))
    for k in range(1, steps + 1):
        a = -forward * k / steps  # a forward swing of a hanging arm turns it about -y
        c, s = math.cos(a), math.sin(a)
        rot = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        yield -a, q, _solve(robot, q, side, rot @ arm, v_idx)


def swing_arm(robot: Any, q_bent: np.ndarray, side: str, forward: float) -> np.ndarray:
    """Configuration ``q_bent`` with the arm of ``side`` swung ``forward`` [rad] (see module).

    Args:
        robot: The :class:`wbcomp.Robot`.
        q_bent: (nq,) standing configuration with the elbow at its protective bend.
        side: ``"left"`` or ``"right"``.
        forward: [rad] forward swing about the lateral axis through the shoulder centre.

    Returns:
        (nq,) the configuration with the shoulder joints solved (a copy).
    """
    q = np.array(q_bent, dtype=float)
    for _, q_swung, _ in _swings(robot, q_bent, side, forward):
        q = q_swung
    return q.copy()


def swing_range(robot: Any, q_bent: np.ndarray, side: str) -> tuple[float, float]:
    """[rad] backward and forward swings (lo <= 0 <= hi) the arm of ``side`` reaches.

    Walked in steps of ``SWING_STEP`` until the IK leaves the swung shoulder→hand vector by
    more than ``REACH_TOLERANCE`` of its length (within ±π): with a shoulder pitch joint,
    its range.
    """
    q = np.asarray(q_bent, dtype=float)
    hand = robot.fk(q).oMf[robot.frame_id(robot.frames.hand(side))].translation
    tolerance = REACH_TOLERANCE * float(np.linalg.norm(hand - shoulder_centre(robot, q, side)))
    ends = []
    for sign in (-1.0, 1.0):
        reached = 0.0
        for swing, _, residual in _swings(robot, q_bent, side, sign * math.pi):
            if residual > tolerance:
                break
            reached = swing
        ends.append(reached)
    return ends[0], ends[1]


def elbow_stop(robot: Any, side: str) -> float:
    """[rad] the extension stop of the elbow of ``side``: the end of its range nearer 0."""
    i = robot.joint_q_index(robot.arm_joints[side][2]) - 7
    lo, hi = float(robot.q_min[i]), float(robot.q_max[i])
    return lo if abs(lo) < abs(hi) else hi


def strut_arm(
    robot: Any, q: np.ndarray, side: str, bounds: tuple[np.ndarray, np.ndarray]
) -> tuple[np.ndarray, float]:
    """Configuration ``q`` with the arm of ``side`` posed as a strut (see module).

    Args:
        robot: The :class:`wbcomp.Robot`.
        q: (nq,) configuration (base and body; its arm joints are the IK's start).
        side: ``"left"`` or ``"right"``.
        bounds: (lower, upper) [rad] of the shoulder joints (``shoulder_joints`` order).

    Returns:
        The configuration (a copy), and the angle [rad] of its shoulder→hand line from the
        downward vertical (0: the hand right under the shoulder).
    """
    q = np.array(q, dtype=float)
    q[robot.joint_q_index(robot.arm_joints[side][2])] = elbow_stop(robot, side)
    fid = robot.frame_id(robot.frames.hand(side))
    arm = robot.fk(q).oMf[fid].translation - shoulder_centre(robot, q, side)
    length = float(np.linalg.norm(arm))
    v_idx = np.array([robot.joint_v_index(j) for j in shoulder_joints(robot, side)])
    _solve(robot, q, side, np.array([0.0, 0.0, -length]), v_idx, bounds)
    arm = robot.fk(q).oMf[fid].translation - shoulder_centre(robot, q, side)
    return q, math.acos(min(1.0, max(-1.0, -float(arm[2]) / length)))


def strut_length(robot: Any) -> float:
    """[m] the longer shoulder-centre→hand distance of the two arms, elbows on their stops."""
    q = np.array(robot.q_stand, dtype=float)
    out = 0.0
    for side in SIDES:
        q[robot.joint_q_index(robot.arm_joints[side][2])] = elbow_stop(robot, side)
        hand = robot.fk(q).oMf[robot.frame_id(robot.frames.hand(side))].translation
        out = max(out, float(np.linalg.norm(hand - shoulder_centre(robot, q, side))))
    return out
