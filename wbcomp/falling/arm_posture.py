"""The arms of the protective motion, from the robot's kinematics rather than joint names.

An arm is the chain of actuated joints from the torso to the hand frame (:func:`arm_chain`):
BHR-6P's shoulder pitch, shoulder roll and elbow; Talos' seven arm joints. Its parts:

* the elbow: the description's elbow role (``robot.arm_joints[side][2]``);
* the shoulder joints: the chain joints above the elbow; the shoulder centre
  (:func:`shoulder_centre`) is the origin of the last of them (BHR-6P: the shoulder pitch and
  roll axes cross there; Talos: its shoulder's second and third axes);
* the wrist joints below the elbow keep their standing angles.

:func:`swing_arm` poses an arm for a forward swing ``φ`` [rad] about the lateral (world y)
axis through the shoulder centre: the hand point of the standing arm (elbow at its protective
bend) rotated by ``φ`` forwards is the target of a position IK over the shoulder joints
(Gauss-Newton with the joint range as a box, warm-started along the swing). A shoulder pitch
joint (BHR-6P) solves it alone; Talos, whose first shoulder joint turns about the vertical,
solves it by its three shoulder joints together.

:func:`compliance_joints` names the three compliant joints of each arm for Eqs. (30)-(31) in
the order (swing, roll, elbow) the task files' ``offset_limit`` uses: the shoulder joint whose
world axis in a given posture (the protective posture at the hand touchdown) lies closest to
the lateral axis (it moves the hand most vertically), the one of the others closest to the
forward axis, and the elbow.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import ControlError

__all__ = ["arm_chain", "compliance_joints", "shoulder_centre", "shoulder_joints", "swing_arm"]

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
    return np.array(
        [
            pin.getJointJacobian(robot.model, data, robot.joint_id(j), _LWA)[3:, robot.joint_v_index(j)]
            for j in joints
        ]
    )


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


def _solve(robot: Any, q: np.ndarray, side: str, target: np.ndarray, v_idx: np.ndarray) -> None:
    """Gauss-Newton position IK of the hand of ``side`` on ``q[7 + v_idx - 6]`` (in place)."""
    model, data = robot.model, robot.model.createData()
    fid = robot.frame_id(robot.frames.hand(side))
    qi = v_idx + 1  # 1-DoF joints after the free flyer: idx_q = idx_v + 1
    lo = np.asarray(robot.q_min)[v_idx - 6] + LIMIT_MARGIN
    hi = np.asarray(robot.q_max)[v_idx - 6] - LIMIT_MARGIN
    for _ in range(200):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        err = target - data.oMf[fid].translation
        if float(err @ err) < 1e-24:
            return
        jac = pin.getFrameJacobian(model, data, fid, _LWA)[:3, v_idx]
        step = np.linalg.solve(jac.T @ jac + DAMPING * np.eye(len(v_idx)), jac.T @ err)
        norm = float(np.linalg.norm(step))
        if norm > MAX_STEP:
            step *= MAX_STEP / norm
        q[qi] = np.clip(q[qi] + step, np.minimum(lo, q[qi]), np.maximum(hi, q[qi]))
        if float(step @ step) < 1e-26:
            return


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
    centre = shoulder_centre(robot, q, side)
    hand = robot.fk(q).oMf[robot.frame_id(robot.frames.hand(side))].translation - centre
    v_idx = np.array([robot.joint_v_index(j) for j in shoulder_joints(robot, side)])
    steps = max(1, math.ceil(abs(forward) / SWING_STEP))
    for k in range(1, steps + 1):
        a = -forward * k / steps  # a forward swing of a hanging arm turns it about -y
        c, s = math.cos(a), math.sin(a)
        rot = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
        _solve(robot, q, side, centre + rot @ hand, v_idx)
    return q
