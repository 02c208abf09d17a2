"""How the arms take a forward landing, chosen from the robot's arm statics.

The protective posture of the paper's robot swings the arms ahead of the shoulders
(``ProtectiveMotionConfig.arm_contact_angle``): the hand load then has a lever about the
shoulder and elbow, carried by their actuators. :func:`resting_torque_ratio` measures that
lever against the torque limits: the worst ``|τ|/τ_max`` of every arm-chain joint in a
posture at the modelled hand touchdown under the weight share of a robot resting on its
knees and hands (:mod:`wbcomp.falling.arm_statics`). On BHR-6P (50 kg, 30–40 N·m arm
joints) the swing posture's is 0.46; on Talos (90 kg, 18–22 N·m shoulder roll and elbow,
3–6.6 N·m wrists) 5.0: its arms cannot carry the swing posture. :func:`choose_arm_strategy`
then takes the strut (:func:`wbcomp.falling.arm_posture.strut_arm`: straight arms, the
hands under the shoulders as far as the shoulder joints reach in the time left) if its
ratio is within the bound, else keeps the swing: neither arm posture carries the robot, and
the metadata of the motion says so (``arms_carry``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..exceptions import ParameterError
from . import arm_statics

__all__ = ["choose_arm_strategy", "resting_torque_ratio"]

STRATEGIES = ("auto", "swing", "strut")


def resting_torque_ratio(robot: Any, q: np.ndarray) -> float:
    """Worst arm-joint ``|τ|/τ_max`` [-] of posture ``q`` (nq,) resting on knees and hands.

    The hands carry the share of the weight that the moment balance about the knee frames
    (the rear support) gives (:func:`~wbcomp.falling.arm_statics.resting_hand_forces`).
    """
    q = np.asarray(q, dtype=float)
    frames = robot.frames
    rear = 0.5 * sum(robot.frame_position(q, f)[0] for f in (frames.l_knee, frames.r_knee))
    forces = arm_statics.resting_hand_forces(robot, q, float(rear))
    return arm_statics.chain_torque_ratio(robot, q, forces)


def choose_arm_strategy(
    strategy: str, swing_ratio: float, strut_ratio: float, max_ratio: float
) -> str:
    """``"swing"`` or ``"strut"``: ``strategy`` itself unless ``"auto"`` (see module).

    Args:
        strategy: ``"auto"``, ``"swing"`` or ``"strut"``.
        swing_ratio: [-] :func:`resting_torque_ratio` of the swing posture at its touchdown.
        strut_ratio: [-] the same of the strut posture at its touchdown.
        max_ratio: [-] largest ratio of a posture that carries the robot.

    Returns:
        ``"auto"``: the swing if it carries the robot, else the strut if it does, else the
        swing.
    """
    if strategy not in STRATEGIES:
        raise ParameterError("arm_strategy", strategy, f"must be one of {STRATEGIES}")
    if strategy != "auto":
        return strategy
    return "strut" if swing_ratio > max_ratio and strut_ratio <= max_ratio else "swing"
