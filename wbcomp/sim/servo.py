"""Joint position servos: how the actuated joints follow the position commands.

The robot is position controlled: every control period (``dt``) the controller sends
joint positions ``q_cmd`` and the servos track the straight line from the previous command
to the new one over that period (the commanded trajectory, reached at the period's end).

``ideal``
    Exact tracking: the joint is on the commanded line at every substep. No limits.
``second_order`` (default)
    A stiff position loop with natural frequency ``ω = 2π·bandwidth`` and damping
    ratio ``ζ``: ``q̈ = ω² (r − q) + 2ζω (ṙ − q̇)`` where ``r`` is the commanded line and
    ``ṙ`` its slope (velocity feed-forward, can be switched off). The rate is clamped to
    the joint velocity limit, the position to the joint range (hard stops), and the
    simulator clamps the torque this needs to the actuator torque limit by solving the
    joint's equation of motion instead (the joint yields under an overload).

Joints are driven by the servo, not by contact forces: contact forces move the robot only
through its floating base (and through joints whose torque saturates).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np

from ..config import ConfigBase, Positive
from ..exceptions import ParameterError
from . import _kernels as _k

__all__ = ["Servo", "ServoConfig"]


@dataclass(frozen=True)
class ServoConfig(ConfigBase):
    """Servo model of every actuated joint.

    Attributes:
        model: ``"second_order"`` (default) or ``"ideal"``.
        bandwidth: [Hz] natural frequency of the position loop (second order).
        damping_ratio: Damping ratio ζ of the position loop (second order).
        velocity_feedforward: Feed the commanded line's slope forward (removes the lag
            of a ramp).
        velocity_limits: Clamp joint rates to ``robot.v_max``.
        torque_limits: Clamp joint torques to ``robot.tau_max``.
        position_limits: Stop joints at ``robot.q_min`` / ``robot.q_max``.
    """

    model: Literal["ideal", "second_order"] = "second_order"
    bandwidth: Annotated[float, Positive] = 20.0
    damping_ratio: Annotated[float, Positive] = 1.0
    velocity_feedforward: bool = True
    velocity_limits: bool = True
    torque_limits: bool = True
    position_limits: bool = True


class Servo:
    """Vectorised servo of all actuated joints.

    Args:
        config: Servo model and switches.
        q_min: (n,) [rad] lower joint limits.
        q_max: (n,) [rad] upper joint limits.
        v_max: (n,) [rad/s] velocity limits.
        tau_max: (n,) [N·m] torque limits.

    The law itself (one substep of every joint) is compiled: ``_servo`` in
    :mod:`wbcomp.sim._kernels`; this object holds its gains and limits.

    Attributes:
        ideal: Whether joints track their command exactly.
        omega: [rad/s] natural frequency ``2π·bandwidth``.
        kp: [1/s²] position gain ``ω²``.
        kd: [1/s] rate gain ``2ζω``.
        ff: 1.0 with velocity feed-forward, else 0.0.
    """

    def __init__(
        self,
        config: ServoConfig,
        q_min: np.ndarray,
        q_max: np.ndarray,
        v_max: np.ndarray,
        tau_max: np.ndarray,
    ) -> None:
        self.config = config
        self.ideal = config.model == "ideal"
        self.omega = 2.0 * np.pi * config.bandwidth
        self.kp = self.omega**2
        self.kd = 2.0 * config.damping_ratio * self.omega
        self.ff = 1.0 if config.velocity_feedforward else 0.0
        self.q_min = np.asarray(q_min, dtype=float).copy()
        self.q_max = np.asarray(q_max, dtype=float).copy()
        self.v_max = np.asarray(v_max, dtype=float).copy()
        self.tau_max = np.asarray(tau_max, dtype=float).copy()
        for name, arr in (("v_max", self.v_max), ("tau_max", self.tau_max)):
            if np.any(~(arr > 0)):
                raise ParameterError(name, arr, "joint limits must be > 0")
        if np.any(~(self.q_max >= self.q_min)):
            raise ParameterError("q_max", self.q_max, "must be >= q_min")
        self.limit_velocity = config.velocity_limits and not self.ideal
        self.limit_position = config.position_limits
        self.limit_torque = config.torque_limits and not self.ideal
        #: Whether a joint can reach a hard stop this period (set at each period's start).
        self.check_position = self.limit_position

    def acceleration(
        self, q: np.ndarray, v: np.ndarray, r: np.ndarray, r_dot: np.ndarray
    ) -> np.ndarray:
        """The servo law of the kernels (``servo_acceleration``) on all joints [rad/s²].

        Args:
            q: (n,) [rad] joint positions.
            v: (n,) [rad/s] joint rates.
            r: (n,) [rad] commanded positions.
            r_dot: (n,) [rad/s] commanded rates.
        """
        return np.asarray(_k.servo_acceleration(self.kp, self.kd, self.ff, q, v, r, r_dot))
