"""The MuJoCo plant's servos: the built-in servo law as a torque-limited velocity loop.

The built-in simulator's second-order servo (:class:`~wbcomp.sim.servo.Servo`,
``q̈ = ω² (r − q) + 2ζω (ṙ − q̇)``) is kinematic: the joint follows it whatever the load.
On MuJoCo a joint is driven by a torque. :class:`TrackingServo` applies the same law as a
torque ``τ = I_j (ω² (r − q) + 2ζω (ṙ − q̇))``, written as a velocity loop (per MuJoCo
step)::

    u = clip(ṙ + ω / (2ζ) · (r − q), −v_max, v_max)     (rate demand, the actuator's ctrl)
    τ = clip(kv (u − q̇), −τ_max, τ_max),  kv = 2ζω I_j  (the actuator)

The ``−kv q̇`` term is the actuator's affine bias, which MuJoCo integrates implicitly.

``u`` is the built-in's :meth:`~wbcomp.sim.servo.Servo.acceleration` at rest over ``2ζω``.
``I_j`` is :func:`~wbcomp.sim.mujoco.model.joint_inertia` (``sim.mujoco.servo_inertia``;
default: the joint's diagonal inertia plus the rotor armature, so a joint alone has the
servo's bandwidth and damping; a stance joint, which moves more of the robot, is softer
than the built-in's kinematic servo and yields slightly under load). With velocity limits
the rate demand is clamped: a joint at its velocity limit is driven no faster, and one
pushed beyond it is braked with at most ``τ_max`` (a torque-limited actuator, not a rigid
rate stop). The ``ideal`` model demands the rate that reaches the line's end of each step
(``u = (r_next − q) / h``, unclamped).

With ``sim.mujoco.servo_tracking: stiff`` the command response and the load stiffness
are set apart, as in a position-controlled drive (feed-forward and a high-gain inner loop
behind a stiff gear): a reference state ``(r_s, ṙ_s)`` follows the commanded line by the
built-in's law (the same :class:`~wbcomp.sim.servo.Servo` acceleration, semi-implicit
Euler over each MuJoCo step, rate and range clamped like the built-in's joint), and the
joint tracks it with the stiffness ``K = sim.mujoco.servo_stiffness`` [N·m/rad]::

    u = clip(ṙ_s + K / kv · (r_s − q), −v_max, v_max),  kv = 2 √(K I_w)
    τ = clip(kv (u − q̇), −τ_max, τ_max)  =  K (r_s − q) + kv (ṙ_s − q̇)  unclamped

``I_w`` is the whole robot's inertia about the joint's axis (critical damping of a
stance joint; a swing joint is overdamped, its rate loop fast). A static load ``τ``
deflects the joint by ``τ / K`` whatever the bandwidth.
"""

from __future__ import annotations

import numpy as np

from ..servo import Servo, ServoConfig

__all__ = ["TrackingServo"]


class TrackingServo:
    """Rate demand of every actuated joint (see the module docstring).

    Args:
        config: The servo configuration (``sim.servo``, the built-in's).
        q_min: (n,) [rad] lower joint limits.
        q_max: (n,) [rad] upper joint limits.
        v_max: (n,) [rad/s] velocity limits.
        tau_max: (n,) [N·m] torque limits.
        stiffness_rate: (n,) [1/s] ``K / kv`` of the ``stiff`` tracking (the joint follows
            a reference state); ``None``: the law itself (default).
    """

    def __init__(
        self,
        config: ServoConfig,
        q_min: np.ndarray,
        q_max: np.ndarray,
        v_max: np.ndarray,
        tau_max: np.ndarray,
        stiffness_rate: np.ndarray | None = None,
    ) -> None:
        self.law = Servo(config, q_min, q_max, v_max, tau_max)
        self._rate = None if stiffness_rate is None else np.asarray(stiffness_rate, dtype=float)
        self.reference: tuple[np.ndarray, np.ndarray] | None = None  # (r_s [rad], ṙ_s [rad/s])
        self.damping_gain = 2.0 * config.damping_ratio * 2.0 * np.pi * config.bandwidth  # 2ζω
        self._v_max = np.asarray(v_max, dtype=float) if config.velocity_limits else None
        self._limit = np.asarray(tau_max, dtype=float) * (1.0 - 1e-9)
        self._limit_torque = bool(config.torque_limits)
        self._rest = np.zeros_like(self._limit)

    def demand(
        self, q: np.ndarray, r: np.ndarray, r_next: np.ndarray, slope: np.ndarray, h: float
    ) -> np.ndarray:
        """The rate demand ``u`` [rad/s] for one MuJoCo step of ``h`` [s].

        Args:
            q: (n,) [rad] joint positions at the start of the step.
            r: (n,) [rad] commanded line at the start of the step.
            r_next: (n,) [rad] commanded line at its end (the ideal servo's target).
            slope: (n,) [rad/s] slope of the commanded line.
            h: [s] MuJoCo time step.
        """
        if self.law.ideal:
            return (r_next - q) / h
        if self._rate is not None:
            return self._track(q, r, slope, h)
        u = self.law.acceleration(q, self._rest, r, slope) / self.damping_gain
        if self._v_max is not None:
            u = np.clip(u, -self._v_max, self._v_max)
        return np.asarray(u)

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Start the reference state at the joints' positions ``q`` [rad], rates ``v`` [rad/s]."""
        self.reference = (np.array(q, dtype=float), np.array(v, dtype=float))

    def _track(self, q: np.ndarray, r: np.ndarray, slope: np.ndarray, h: float) -> np.ndarray:
        """Advance the reference state over the step; the rate demand that tracks it."""
        if self.reference is None:
            self.reset(q, np.zeros_like(q))
        assert self.reference is not None
        law = self.law
        rs, vs = self.reference
        vs = vs + h * law.acceleration(rs, vs, r, slope)
        if law.limit_velocity:
            vs = np.clip(vs, -law.v_max, law.v_max)
        rs = rs + h * vs
        if law.limit_position:
            vs = np.where((rs < law.q_min) & (vs < 0.0) | (rs > law.q_max) & (vs > 0.0), 0.0, vs)
            rs = np.clip(rs, law.q_min, law.q_max)
        self.reference = (rs, vs)
        u = vs + self._rate * (rs - q)
        if self._v_max is not None:
            u = np.clip(u, -self._v_max, self._v_max)
        return np.asarray(u)

    def saturated(self, torque: np.ndarray) -> np.ndarray:
        """(n,) joints whose actuator ``torque`` [N·m] is at its limit."""
        if not self._limit_torque:
            return np.zeros(torque.shape, dtype=bool)
        return np.asarray(np.abs(torque) >= self._limit)
