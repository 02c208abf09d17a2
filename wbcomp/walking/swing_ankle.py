"""Swing ankle relief: a swinging sole pitches instead of reaching its ankle's pitch limit.

*Not in the paper* (an addition of wbcomp, switchable: ``swing_ankle: off``). The IK
(:class:`~wbcomp.ik.WholeBodyIK`) holds both soles as hard tasks and the joints inside their
limits. At the start of a swing the trailing foot rises behind the body: its ankle turns
towards its dorsiflexion limit (BHR-6P: -0.8 rad) and, on a 2.5 cm box, reaches it. From
that tick the only way left to hold the swinging sole level is through the hips and the
waist: the IK rolls the pelvis by about 0.1 rad in 60 ms and back (hip and waist roll at
4-5 rad/s). That command is a disturbance of the stance foot: the upper body's reaction
through the stance hip (its roll torque saturated at 120 N·m) pushes the stance sole
sideways by 250-400 N. A stance sole that rests on an edge (its toes on a box, its heel
overhanging it) rolls over it and the robot falls sideways. Servos of 20 Hz low-pass most
of the excursion; servos of 30-40 Hz, or an underdamped servo, or latency, pass it to the
body (the built-in plant's robustness study, ``docs/walking.md``).

**Law**, per swinging foot (no planned contact, no early touch), each control period, from
the IK's own last solution (no measurement): with q_a its ankle pitch, r the pitch this
module added to the sole's target at the last period and k the turn of the sole about its
own y axis per radian of ankle pitch (+1 on BHR-6P, from the kinematics), the ankle the IK
would have without the relief is q_f = q_a - r / k, and

    r = k (clip(q_f, q_min + margin, q_max - margin) - q_f),  |r| <= limit

is added to the sole's target pitch (Eq. (21), after the compliance, the swing leveling and
their clamp). The swinging sole turns toes-down (a toe-off) by what the ankle lacks instead
of the hips and the waist turning the body, and the relief returns to zero by itself as the
foot swings forward and its ankle leaves the limit: r follows the ankle's own motion, so it
is as smooth as the IK's solution. A standing foot (planned contact or early touch) has its
relief return to zero at ``return_rate``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np

from ..config import ConfigBase, Positive, Range
from ..exceptions import ParameterError

__all__ = ["SwingAnkleRelief", "SwingAnkleReliefConfig", "sole_pitch_per_ankle"]


@dataclass(frozen=True)
class SwingAnkleReliefConfig(ConfigBase):
    """Swing ankle relief (module docstring); an addition, not in the paper.

    Every number here is wbcomp's estimate.

    Attributes:
        enabled: Run it (``False``: the reliefs stay zero).
        margin: [rad] distance from each ankle pitch limit at which the relief starts (the
            ankle turns by up to ~7 mrad per 4 ms period early in a swing: the margin keeps
            the IK's hard limit out of reach between two periods).
        limit: [rad] clamp of the relief of each sole.
        return_rate: [rad/s] rate at which a standing foot's relief returns to zero.
    """

    enabled: bool = True
    margin: Annotated[float, Range(0.0, 0.5)] = 0.05
    limit: Annotated[float, Range(0.0, math.pi / 4)] = 0.3
    return_rate: Annotated[float, Positive] = 1.0


def sole_pitch_per_ankle(robot: Any, q: np.ndarray, side: str, h: float = 1e-4) -> float:
    """Turn of a sole about its own y axis per radian of its ankle pitch joint [-].

    Args:
        robot: The robot (:class:`wbcomp.Robot`).
        q: Configuration (nq,) at which to take the derivative.
        side: ``"left"`` or ``"right"``.
        h: [rad] finite-difference step.
    """
    frame = robot.frames.l_sole if side == "left" else robot.frames.r_sole
    j = robot.joint_q_index(f"{side[0]}_ankle_pitch")
    q1 = np.array(q, dtype=float)
    R0 = robot.frame_placement(q1, frame).rotation
    q1[j] += h
    R1 = robot.frame_placement(q1, frame).rotation
    dR = R0.T @ R1  # rotation in the sole's own frame
    return float(math.atan2(dR[0, 2], dR[0, 0]) / h)


class SwingAnkleRelief:
    """Pitch of the swinging soles' IK targets that keeps their ankles off their limits.

    Args:
        config: Margin, clamp and return rate.
        ankle_index: Index of each ankle pitch joint in the IK's joint command (2,)
            (left, right).
        q_min: [rad] lower limits of the two ankle pitch joints (2,).
        q_max: [rad] upper limits (2,).
        gain: [-] turn of each sole about its own y axis per radian of its ankle pitch (2,)
            (:func:`sole_pitch_per_ankle`).
        dt: [s] control period (> 0).

    Raises:
        ParameterError: A non-positive period, a zero gain or limits that leave no room
            inside the margins.
    """

    def __init__(
        self,
        config: SwingAnkleReliefConfig,
        ankle_index: tuple[int, int],
        q_min: np.ndarray,
        q_max: np.ndarray,
        gain: np.ndarray,
        dt: float,
    ) -> None:
        if not 0.0 < dt < math.inf:
            raise ParameterError("dt", dt, "must be finite and > 0 [s]")
        self.config = config
        self.index = np.asarray(ankle_index, dtype=int)
        self.gain = np.asarray(gain, dtype=float)
        if self.gain.shape != (2,) or np.any(np.abs(self.gain) < 1e-6):
            raise ParameterError("gain", gain, "must be two non-zero numbers")
        self.lo = np.asarray(q_min, dtype=float) + config.margin
        self.hi = np.asarray(q_max, dtype=float) - config.margin
        if np.any(self.hi < self.lo):
            raise ParameterError("margin", config.margin, "leaves no range inside the limits")
        self.step_return = config.return_rate * float(dt)
        #: The pitch added to each sole's target (2,) [rad] (sole y axis, toes down > 0).
        self.relief = np.zeros(2)

    def reset(self) -> None:
        """Zero both reliefs."""
        self.relief.fill(0.0)

    def update(self, q_ik: np.ndarray, standing: np.ndarray) -> np.ndarray:
        """One period: the reliefs from the IK's last joint command.

        Args:
            q_ik: The IK's joint command of the last period (n_joints,) [rad].
            standing: Feet (2,) bool that stand (planned contact or early touch).

        Returns:
            :attr:`relief` (2,) [rad], updated in place.
        """
        r = self.relief
        if not self.config.enabled:
            return r
        for i in (0, 1):
            if standing[i]:
                r[i] -= math.copysign(min(abs(r[i]), self.step_return), r[i])
                continue
            q_free = float(q_ik[self.index[i]]) - r[i] / self.gain[i]
            if not math.isfinite(q_free):
                continue
            want = self.gain[i] * (min(max(q_free, self.lo[i]), self.hi[i]) - q_free)
            lim = self.config.limit
            r[i] = min(max(want, -lim), lim)
        return r
