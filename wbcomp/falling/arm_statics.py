"""Static arm-joint torques of a robot resting on its hands: τ = −Jᵀ F.

A hand pressed on the ground by a force ``F`` (world frame, on the robot) loads each arm joint
with the torque its actuator must supply to hold the posture, ``τ = −J_handᵀ F``: the
negative of Eq. (30)'s ``JᵀF`` (:meth:`wbcomp.Robot.arm_joint_torques`); the arm links' own
weight is small against the robot's and left out. A posture holds only if every
``|τ_i| ≤ τ_max,i``; a torque-limited joint past its limit is back-driven (the arm folds).

:func:`resting_hand_forces` gives the vertical share of the robot's weight on the hands when
it rests on its knees (or toes) and hands (moment balance about the rear support line);
:func:`torque_ratio` the worst ``|τ|/τ_max`` of the arm joints, :func:`chain_torque_ratio`
that of every joint of the arm chains (the wrists too: Talos' carry 3–6.6 N·m). Used to
choose the resting arm posture of the protective motion (``wbcomp/falling/protective_motion.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import ParameterError
from .arm_posture import arm_chain

__all__ = [
    "arm_joint_indices",
    "arm_static_torques",
    "chain_torque_ratio",
    "resting_hand_forces",
    "torque_ratio",
]

SIDES = ("left", "right")


def arm_joint_indices(robot: Any) -> list[int]:
    """Actuated-joint indices of (left, right) × (shoulder pitch, shoulder roll, elbow)."""
    names = list(robot.joint_names)
    return [names.index(j) for s in SIDES for j in robot.arm_joints[s]]


def _hand_frames(robot: Any) -> tuple[int, int]:
    return robot.frame_id(robot.frames.l_hand), robot.frame_id(robot.frames.r_hand)


def arm_static_torques(robot: Any, q: np.ndarray, hand_forces: np.ndarray) -> np.ndarray:
    """Arm-joint torques (6,) [N·m] that hold configuration ``q`` against the hand forces.

    Args:
        robot: The :class:`wbcomp.Robot`.
        q: (nq,) full configuration (floating base + joints).
        hand_forces: (2, 3) [N] ground forces on the (left, right) hand, world frame.

    Returns:
        τ = −Jᵀ F per arm joint, in :func:`arm_joint_indices` order.
    """
    forces = np.asarray(hand_forces, dtype=float)
    if forces.shape != (2, 3):
        raise ParameterError("hand_forces", forces.shape, "must have shape (2, 3)")
    q = np.asarray(q, dtype=float)
    return -np.concatenate(
        [robot.arm_joint_torques(q, side, forces[k]) for k, side in enumerate(SIDES)]
    )


def resting_hand_forces(robot: Any, q: np.ndarray, rear_x: float) -> np.ndarray:
    """(2, 3) [N] vertical hand forces carrying the weight share of a robot at rest.

    Moment balance about the rear support line at ``x = rear_x`` (knees or toes): the hands,
    at their mean forward position ``x_h``, carry ``m g (x_com − rear_x) / (x_h − rear_x)``,
    split equally (the robot falls forwards along +x).

    Args:
        robot: The :class:`wbcomp.Robot`.
        q: (nq,) full configuration.
        rear_x: [m] world x of the rear support line.
    """
    model, data = robot.model, robot.data
    q = np.asarray(q, dtype=float)
    com = pin.centerOfMass(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    x_hand = float(np.mean([data.oMf[f].translation[0] for f in _hand_frames(robot)]))
    if x_hand - rear_x <= 1e-6:
        raise ParameterError("rear_x", rear_x, "must be behind the hands")
    weight = pin.computeTotalMass(model) * 9.81
    share = float(np.clip((com[0] - rear_x) / (x_hand - rear_x), 0.0, 1.0))
    return np.tile([0.0, 0.0, 0.5 * weight * share], (2, 1))


def torque_ratio(robot: Any, torques: np.ndarray) -> float:
    """Worst ``|τ_i| / τ_max,i`` [-] of the arm torques (:func:`arm_static_torques` order)."""
    limit = np.asarray(robot.tau_max, dtype=float)[arm_joint_indices(robot)]
    return float(np.max(np.abs(np.asarray(torques, dtype=float)) / limit))


def chain_torque_ratio(robot: Any, q: np.ndarray, hand_forces: np.ndarray) -> float:
    """Worst ``|τ_i| / τ_max,i`` [-] over every joint of both arm chains, ``τ = −Jᵀ F``.

    Args:
        robot: The :class:`wbcomp.Robot`.
        q: (nq,) full configuration.
        hand_forces: (2, 3) [N] ground forces on the (left, right) hand, world frame.
    """
    forces = np.asarray(hand_forces, dtype=float)
    if forces.shape != (2, 3):
        raise ParameterError("hand_forces", forces.shape, "must have shape (2, 3)")
    q = np.asarray(q, dtype=float)
    limit = np.asarray(robot.tau_max, dtype=float)
    worst = 0.0
    for k, side in enumerate(SIDES):
        chain = arm_chain(robot, side)
        v_idx = np.array([robot.joint_v_index(j) for j in chain])
        tau = robot.arm_joint_torques(q, side, forces[k], v_idx)
        worst = max(worst, float(np.max(np.abs(tau) / limit[v_idx - 6])))
    return worst
