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
from ._fast import count_nonzero as _count_nonzero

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

    Attributes:
        ideal: Whether joints track their command exactly.
        omega: [rad/s] natural frequency ``2π·bandwidth``.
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
        self._kp = self.omega**2
        self._kd = 2.0 * config.damping_ratio * self.omega
        self._ff = 1.0 if config.velocity_feedforward else 0.0
        # The gains as 0-d arrays: array * 0-d array is the same IEEE product as with a
        # Python float, dispatched ~0.3 µs faster by numpy.
        self._kp0 = np.array(self._kp)
        self._kd0 = np.array(self._kd)
        self._dt = -1.0
        self._dt0 = np.array(0.0)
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
        self._v_low = -self.v_max
        #: Whether the position limits are checked this period (see begin_period).
        self.check_position = self.limit_position
        self._reach_dt = 0.0
        self._reach = np.zeros_like(self.v_max)  # v_max * dt of the last begin_period dt

    def acceleration(
        self, q: np.ndarray, v: np.ndarray, r: np.ndarray, r_dot: np.ndarray
    ) -> np.ndarray:
        """Second-order servo law ``ω²(r − q) + 2ζω(ṙ − v)`` [rad/s²]."""
        if self._ff == 1.0:  # velocity feed-forward on: 1.0 * ṙ is ṙ, skip the product
            return self._kp0 * (r - q) + self._kd0 * (r_dot - v)
        return self._kp0 * (r - q) + self._kd0 * (self._ff * r_dot - v)

    def integrate(
        self, q: np.ndarray, v: np.ndarray, a: np.ndarray, dt: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Semi-implicit Euler step with velocity and position limits.

        Returns:
            ``(q_new, v_new)``.
        """
        if dt != self._dt:
            self._dt, self._dt0 = dt, np.array(float(dt))
        dt0 = self._dt0
        v_new = v + dt0 * a
        if self.limit_velocity:
            v_new = np.minimum(np.maximum(v_new, self._v_low), self.v_max)
        q_new = q + dt0 * v_new
        if self.limit_position and self.check_position:
            q_new, v_new = self.stop(q_new, v_new)
        return q_new, v_new

    def begin_period(self, q: np.ndarray, start: np.ndarray, end: np.ndarray, dt: float) -> None:
        """Decide whether position limits can be reached during the coming period.

        Args:
            q: (n,) [rad] joint positions now.
            start: (n,) [rad] commanded line start.
            end: (n,) [rad] commanded line end.
            dt: [s] period length.
        """
        if not self.limit_position:
            self.check_position = False
            return
        if dt != self._reach_dt:
            self._reach_dt, self._reach = dt, self.v_max * dt
        reach = self._reach
        low = np.minimum(np.minimum(q, start), end)
        high = np.maximum(np.maximum(q, start), end)
        self.check_position = bool(
            _count_nonzero((low - reach) <= self.q_min)
            or _count_nonzero((high + reach) >= self.q_max)
        )

    def track(self, q: np.ndarray, r_next: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Ideal servo: reach ``r_next`` at the end of the substep.

        Returns:
            ``(q_new, v_new)`` with ``v_new = (q_new − q) / dt``.
        """
        q_new = r_next.copy()
        if self.limit_position and self.check_position:
            q_new = np.minimum(np.maximum(q_new, self.q_min), self.q_max)
        return q_new, (q_new - q) / dt

    def stop(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Hard stops: clamp ``q`` to the joint range, zero the velocity into a stop."""
        low = q < self.q_min
        high = q > self.q_max
        if _count_nonzero(low) or _count_nonzero(high):
            q = np.minimum(np.maximum(q, self.q_min), self.q_max)
            v = np.where((low & (v < 0)) | (high & (v > 0)), 0.0, v)
        return q, v
