"""Arm joint compliance driven by the virtual impact estimate (Eqs. (30)-(32), Sec. IV).

Per control tick, from the sensors only (IMU and joint encoders, no hand force sensor):

1. the :class:`~wbcomp.falling.impact.HandHeightEstimator` gives each hand's height ``h``
   above the knees and its rate ``ḣ``;
2. the :class:`~wbcomp.falling.impact.VirtualImpactModel` turns them into the vertical
   force on each hand, ``F = -K·min(h - h0, 0) - B·min(ḣ, 0)`` (Eq. (32), damping gated by
   ``h < h0``), optionally on the height anticipated ``lead_time`` ahead on approach,
   ``h + T_a·min(ḣ, 0)`` (the yield then starts a fixed time before the touchdown);
3. ``τ = Jᵀ F`` maps it to the 3 compliant joints of each side (Eq. (30), through
   :meth:`wbcomp.Robot.arm_joint_torques` with ``F = [0, 0, F]`` the force *on* the hand);
4. one compliance axis per arm joint, six axes in one vectorised
   :class:`~wbcomp.control.ComplianceController` (Table I preset ``arm_joint``, R = 100),
   with ``τ^d = 0``, gives the joint offsets ``Δq`` (Eq. (31)); the offsets are clamped
   so that ``q^d + Δq`` stays inside the joint range (minus ``joint_margin``).

The command of the arm joints is then ``q* = q^d + Δq``.

Sign check. :mod:`wbcomp.control.compliance` wants ``f`` to be the torque the environment
exerts about the joint axis, with ``f = -k p`` for an environment pushed into. Here
``F = K (h0 - h(q))`` so ``∂τ/∂q = Jᵀ ∂F/∂q = -K J_zᵀ J_z ≤ 0``: the virtual ground is such
an environment, ``κ1 < 0`` makes ``Δq`` grow along ``τ``, and ``J_z Δq = -κ1/κ3 · K·J_z J_zᵀ
(h0 - h) ≥ 0``: the arms yield upwards whatever their posture.

Stiff virtual spring. In joint space the virtual contact has the stiffness ``K·J_zᵀJ_z``
(``K·|J_z|² ≈ 1.5e4-4e4 N·m/rad`` on the kneeling posture with the BHR code base's K,
30-80x the design model's ``k2 = 500``) and, on approach, the damping ``B·J_zᵀJ_z``.
Through κ1 and κ2 they damp ``Δq̇`` by ``(|κ2|K + |κ1|B)·|J_z|²``, and the paper's
explicit Eq. (16) is stable only if ``T`` times that is below 2; with the BHR code base's
K, B it is 4-12 at 4 ms on that model's gains, 6-16 on the identified model's (a limit
cycle: the hands are kicked far above h0 each time they enter it).
``integration: implicit`` (default) therefore takes those hand-rate terms at the end of
the period (:meth:`ArmCompliance._end_of_period_rate`, closed form per arm) and passes them
to the unchanged compliance core: Eq. (17) is the same law, stepped stably.

Approach-only ``τ̇``. Fed on both directions, ``τ̇`` makes Eq. (17) hold the contact force
while the robot is lifted; in contact its closed loop has a slow pole
``(κ3 + |κ1|k_e)/(κ4 + |κ2|k_e)`` (≈ 0.17 s⁻¹ for ``k_e = 4e3``), so the hands stay
below h0 long after the lift. ``torque_rate: approach`` (default) feeds the spring's rate
only while it is compressed, as Eq. (32) does for its damping. See ``docs/falling.md``
(Fig. 8a) for the measurements.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Annotated, Any, ClassVar, Literal, NamedTuple

import numpy as np

from ..config import ConfigBase, NonNegative, fail
from ..control import PRESETS, ComplianceAxisConfig, ComplianceController
from ..exceptions import ParameterError
from .config import ImpactConfig, check_built
from .impact import SIDES, HandHeightEstimator, VirtualImpactModel

__all__ = [
    "ARM_COMPLIANCE_PRESETS",
    "INTEGRATIONS",
    "TORQUE_RATES",
    "ArmCompliance",
    "ArmComplianceConfig",
    "ArmComplianceState",
    "offset_return_time",
]


#: Sources of ``τ̇`` of Eq. (31) (:attr:`ArmComplianceConfig.torque_rate`).
TorqueRate = Literal["approach", "model", "filter"]
TORQUE_RATES: tuple[str, ...] = typing.get_args(TorqueRate)
#: Steppings of Eqs. (16)-(17) (:attr:`ArmComplianceConfig.integration`).
Integration = Literal["implicit", "explicit"]
INTEGRATIONS: tuple[str, ...] = typing.get_args(Integration)


def _arm_axis_default() -> ComplianceAxisConfig:
    return PRESETS["arm_joint"]


#: Arm joint model identified on the built-in plant (``wbcomp identify -a arm``: a hand on
#: the ground, shoulder pitch excited; NRMSE 1.7 %): k1 [N·m/rad], k2 [N·m/rad],
#: b [N·m·s/rad].
IDENTIFIED_ARM_MODEL: tuple[float, float, float] = (29449.89, 61149.16, 755.5918)
#: Arm joint model identified on the MuJoCo plant (``wbcomp identify -a arm --backend
#: mujoco --set f_end=10 --set taper=0.5 --set lead=0.2``; NRMSE 0.18 %; the torque-driven
#: shoulder servo, with its rate feedback, in series with the glove): k1, k2 [N·m/rad],
#: b [N·m·s/rad].
IDENTIFIED_ARM_MODEL_MUJOCO: tuple[float, float, float] = (4254.011, 42580.77, 69.90813)

#: [rad/s] offset rate bound of the ``printed`` presets: Eq. (31) has no bound; this one is
#: large enough never to act (the servos' own 6 rad/s limit does), wbcomp's estimate.
UNBOUNDED_RATE = 100.0


def _printed_axis(model: tuple[float, float, float]) -> ComplianceAxisConfig:
    """Table I's arm axis (Q, R = 100) on ``model`` (k1, k2, b), without the rate bound."""
    k1, k2, b = model
    return dataclasses.replace(PRESETS["arm_joint"], k1=k1, k2=k2, b=b, dp_dot_limit=UNBOUNDED_RATE)


def _printed(model: tuple[float, float, float]) -> ArmComplianceConfig:
    """Eqs. (30)-(32) as printed (see :data:`ARM_COMPLIANCE_PRESETS`) on ``model``."""
    return ArmComplianceConfig(
        impact=ImpactConfig(damping_gate=False),
        axis=_printed_axis(model),
        height_reference="frames",
        ground_bodies=("l_knee", "r_knee"),
        torque_rate="filter",
        integration="explicit",
    )


@dataclass(frozen=True)
class ArmComplianceConfig(ConfigBase):
    """Configuration of :class:`ArmCompliance`.

    ``from_dict`` takes a ``preset`` (one of :data:`ARM_COMPLIANCE_PRESETS`, default
    ``paper``: the field defaults) and changes to it; ``impact`` and ``axis`` are merged key
    by key into the preset's, e.g.
    ``{"preset": "paper", "impact": {"stiffness": 1e5}, "axis": {"R": 50}}``.

    Sources of the defaults: the laws are the paper's (Eqs. (30)-(32), ``τ^d = 0``); K, B
    and h0 come from the public BHR code base; the axis is Table I's Q and R (the paper) on
    the torque-channel model k1 = 1000, k2 = 500 N·m/rad, b = 100 N·m·s/rad of the public
    BHR code base, with wbcomp's estimates of its ``dp_limit`` (π/2 rad), ``dp_dot_limit``
    (5 rad/s) and ``τ̇`` filter; ``joint_margin``, the pad-point height reference, the soles
    as extra ground, ``torque_rate: approach``, ``integration: implicit`` and Eq. (32)'s
    damping gate are wbcomp's additions (the ``printed`` presets drop them).

    Attributes:
        enabled: Whether the offsets are applied; when false :meth:`ArmCompliance.update`
            still estimates the hand heights and forces (for logs) but returns zero
            offsets (rigid arms).
        impact: Eq. (32) virtual spring-damper: ``stiffness`` K [N/m], ``damping`` B
            [N·s/m], ``rest_height`` h0 [m].
        axis: Compliance axis of every arm joint (design model [N·m/rad], LQR weights,
            ``dp_limit`` [rad], ``dp_dot_limit`` [rad/s], ``ḟ`` filter); Table I
            ``arm_joint`` preset by default.
        joint_margin: [rad] distance kept from the joint limits by ``q^d + Δq``.
        height_reference: What the hand height of Eq. (32) is measured between (see
            :class:`~wbcomp.falling.impact.HandHeightEstimator`): ``"contact_points"``
            (lowest hand pad point above the lowest point of the ``ground_bodies`` pads) or
            ``"frames"`` (hand frame above the mean of the knee frames).
        ground_bodies: Contact bodies whose lowest point is the ground for
            ``"contact_points"``; the paper takes the knees, wbcomp adds the soles so that the
            estimate holds while the knees are off the ground (before they touch, or
            bouncing), as long as a knee or a toe is down.
        torque_rate: How ``τ̇`` of Eq. (31) is obtained: ``"approach"`` (default,
            ``τ̇ = Jᵀ Ḟ`` with ``Ḟ = -K·min(ḣ, 0)`` while ``h < h0``: the rate of the spring
            term of Eq. (32) while the virtual spring is being compressed, zero while it
            extends, like Eq. (32)'s damping), ``"model"`` (the same on both directions,
            ``Ḟ = -K ḣ``) or ``"filter"`` (the compliance core's limited forward
            difference of τ, the default of every axis). ``"model"`` and ``"approach"``
            do not differentiate the measured velocity that Eq. (32)'s damping term
            already contains. See the module docstring for why ``"approach"``.
        integration: How Eqs. (16)-(17) are stepped against the virtual contact:
            ``"implicit"`` (default: the Eq. (32) terms that depend on the hand velocity,
            ``B·ḣ`` and the model ``τ̇``, are taken at the end of the period, solved in
            closed form through ``J_z``) or ``"explicit"`` (the paper's Eq. (16) with
            the terms of this tick's measurement).
        lead_time: [s] anticipation ``T_a`` of the hand height: Eq. (32) takes the height
            predicted ``T_a`` ahead on approach, ``h + T_a·min(ḣ, 0)``, so that the virtual
            contact (and the yield it drives) starts ``T_a + h0/|ḣ|`` before the touchdown
            whatever the speed of the fall; 0 (default): the measured height, as printed.
            Once the hand stops (on the ground, or rising) the prediction is the height.
    """

    enabled: bool = True
    impact: ImpactConfig = field(default_factory=ImpactConfig)
    axis: ComplianceAxisConfig = field(default_factory=_arm_axis_default)
    joint_margin: Annotated[float, NonNegative] = 0.02
    height_reference: Literal["contact_points", "frames"] = "contact_points"
    ground_bodies: tuple[str, ...] = ("l_knee", "r_knee", "l_sole", "r_sole")
    torque_rate: TorqueRate = "approach"
    integration: Integration = "implicit"
    lead_time: Annotated[float, NonNegative] = 0.0

    #: Named starting points of ``from_dict``'s ``preset`` key (set below the class).
    presets: ClassVar[Mapping[str, ArmComplianceConfig]] = MappingProxyType({})

    def __post_init__(self) -> None:
        check_built(self)

    def _validate(self, path: str) -> None:
        if not self.ground_bodies:
            fail(f"{path}.ground_bodies" if path else "ground_bodies", "must name a body")


#: Named starting points of :class:`ArmComplianceConfig` (``from_dict``'s ``preset`` key):
#:
#: * ``paper``: Eq. (32) with K = 2e5 N/m, B = 1e5 N·s/m, h0 = 0.06 m (values of the public
#:   BHR code base, not printed in the paper), the Table I arm axis (R = 100) on the BHR
#:   code base's model, ``τ̇`` on approach only, the damping gate and the implicit stepping
#:   (the defaults of :class:`ArmComplianceConfig`: the paper's laws with wbcomp's
#:   additions); ``arm_lowering`` uses it;
#: * ``sim``: an earlier setting of ``fall_forward``, K = 2e4 N/m, B = 1e5 N·s/m,
#:   h0 = 0.10 m (wbcomp's estimates), same axis, with its stepping (``torque_rate: model``,
#:   ``integration: explicit``) kept so that the measured ``fall_forward`` tables stay
#:   valid. K was lowered because the explicit stepping made the BHR code base's values limit-cycle
#:   (fixed by the implicit stepping, see the module docstring); h0 is larger because the
#:   hands meet the ground at about 3 m/s in the simulated fall and the arms need about
#:   30 ms (servo lag, 5 rad/s offset rate limit) to start yielding;
#: * ``rigid``: the ``sim`` estimate with the offsets off (the rigid-arm baseline; the
#:   estimate is only logged, the arms do not move);
#: * ``printed``: Eqs. (30)-(32) as printed: Eq. (32) without the damping gate (its
#:   ``B·min(ḣ, 0)`` acts at any height), the hand height measured from the knees
#:   (hand frames above the mean of the knee frames), ``τ̇`` by the core's limited forward
#:   difference, the explicit Eq. (16) stepping and no offset rate bound; K, B, h0 of the
#:   public BHR code base; the gains are Table I's Q and R on the arm model identified on
#:   the built-in plant (:data:`IDENTIFIED_ARM_MODEL`);
#: * ``printed_bhr``: the same on the torque-channel model of the public BHR code base
#:   (k1 = 1000, k2 = 500 N·m/rad, b = 100 N·m·s/rad, the ``arm_joint`` preset's);
#: * ``printed_mujoco``: the same on the arm model identified on the MuJoCo plant
#:   (:data:`IDENTIFIED_ARM_MODEL_MUJOCO`).
#:
#: Kept in every preset (not laws of the paper): the joint range minus ``joint_margin``
#: and the core's ``dp_limit`` (a quarter turn, wbcomp's estimate) on ``q^d + Δq``.
ARM_COMPLIANCE_PRESETS: Mapping[str, ArmComplianceConfig] = MappingProxyType(
    {
        "paper": ArmComplianceConfig(),
        "printed": _printed(IDENTIFIED_ARM_MODEL),
        "printed_bhr": _printed(
            (PRESETS["arm_joint"].k1, PRESETS["arm_joint"].k2, PRESETS["arm_joint"].b)
        ),
        "printed_mujoco": _printed(IDENTIFIED_ARM_MODEL_MUJOCO),
        "sim": ArmComplianceConfig(
            impact=ImpactConfig(stiffness=2.0e4, damping=1.0e5, rest_height=0.10),
            torque_rate="model",
            integration="explicit",
        ),
        "rigid": ArmComplianceConfig(
            enabled=False,
            impact=ImpactConfig(stiffness=2.0e4, damping=1.0e5, rest_height=0.10),
            torque_rate="model",
            integration="explicit",
        ),
    }
)
ArmComplianceConfig.presets = ARM_COMPLIANCE_PRESETS


def offset_return_time(
    t: Any, offsets: Any, start: float, relative_tolerance: float = 0.01
) -> float:
    """Time [s] after ``start`` from which every arm offset stays within tolerance.

    "Returned to the nominal posture" means ``max_i |Δq_i| ≤ relative_tolerance · peak``
    from that time to the end of the log, with ``peak`` the largest ``|Δq_i|`` of the
    whole log (a 1 % settling time by default).

    Args:
        t: (n,) [s] tick times, increasing.
        offsets: (n, m) [rad] arm offsets Δq (``ctrl/arm/offsets``).
        start: [s] reference time (e.g. when the hands leave the virtual ground).
        relative_tolerance: Fraction of the peak offset that counts as returned (> 0).

    Returns:
        0 if the offsets are within tolerance from ``start`` on, ``inf`` if they are
        still outside it at the last tick (or the log ends before ``start``), else the
        time from ``start`` to the first tick of the final within-tolerance stretch. A
        non-finite offset counts as outside the tolerance (the peak is taken over the
        finite ones).

    Raises:
        ParameterError: Mismatched shapes or a tolerance outside (0, 1).
    """
    t = np.asarray(t, dtype=float)
    raw = np.asarray(offsets, dtype=float)
    # a non-finite offset (a faulted tick) is not "returned": it counts as the peak
    mag = np.abs(np.where(np.isfinite(raw), raw, np.inf))
    if mag.ndim != 2 or t.shape != (mag.shape[0],):
        raise ParameterError("t/offsets", (t.shape, mag.shape), "need shapes (n,) and (n, m)")
    if not 0.0 < relative_tolerance < 1.0:
        raise ParameterError("relative_tolerance", relative_tolerance, "must be in (0, 1)")
    mag = mag.max(axis=1)
    finite = mag[np.isfinite(mag)]
    tolerance = relative_tolerance * float(finite.max(initial=0.0))
    k0 = int(np.searchsorted(t, start))
    if k0 >= t.size:  # the log ends before start: nothing shows a return
        return math.inf
    away = np.flatnonzero(mag[k0:] > tolerance)
    if away.size == 0:
        return 0.0
    last = k0 + int(away[-1])
    if last >= t.size - 1:
        return math.inf
    return float(t[last + 1] - start)


class ArmComplianceState(NamedTuple):
    """One tick of :class:`ArmCompliance` (left arm first, then right).

    Attributes:
        offsets: (6,) [rad] joint offsets Δq (Eq. (31)), in :attr:`ArmCompliance.joint_names`
            order; zeros when disabled.
        hand_height: (2,) [m] estimated hand heights above the knees.
        hand_rate: (2,) [m/s] their rates.
        force: (2,) [N] Eq. (32) vertical force on each hand.
        torque: (6,) [N·m] Eq. (30) arm joint torques τ = Jᵀ F.
    """

    offsets: np.ndarray
    hand_height: np.ndarray
    hand_rate: np.ndarray
    force: np.ndarray
    torque: np.ndarray


class ArmCompliance:
    """Compliant arms from the virtual impact estimate (Eqs. (30)-(32)); see the module doc.

    Args:
        robot: The :class:`wbcomp.Robot`.
        dt: [s] control period.
        config: Settings (defaults: preset ``paper``).
        joints: Per side the 3 compliant joints (swing, roll, elbow), e.g. from
            :func:`~wbcomp.falling.arm_posture.compliance_joints`; default
            ``robot.arm_joints``.

    Attributes:
        joint_names: The 6 arm joints (left swing, roll, elbow, then right).
        joint_indices: (6,) their indices in the actuated joint vector (``q[7:]`` order).
        controller: The 6-axis :class:`~wbcomp.control.ComplianceController`.

    Example:
        >>> arms = ArmCompliance(robot, 0.004)
        >>> state = arms.update(obs.imu.orientation, obs.imu.angular_velocity,
        ...                     obs.q_joints, obs.v_joints, q_des[arms.joint_indices])
        >>> q_cmd[arms.joint_indices] = q_des[arms.joint_indices] + state.offsets
    """

    def __init__(
        self,
        robot: Any,
        dt: float,
        config: ArmComplianceConfig | None = None,
        joints: Mapping[str, tuple[str, str, str]] | None = None,
    ) -> None:
        self.robot = robot
        self.config = config or ArmComplianceConfig()
        self.dt = float(dt)
        self.estimator = HandHeightEstimator(
            robot, self.config.height_reference, self.config.ground_bodies
        )
        self.impact = VirtualImpactModel.from_config(self.config.impact)
        arms = robot.arm_joints if joints is None else joints
        self.joint_names: tuple[str, ...] = tuple(
            robot.joint_name(j) for s in SIDES for j in arms[s]
        )
        self.joint_indices = np.array(
            [robot.joint_q_index(j) - 7 for j in self.joint_names], dtype=int
        )
        self._v_idx = (self.joint_indices + 6).reshape(2, 3)
        self.controller = ComplianceController.from_axes(
            [self.config.axis] * len(self.joint_names), self.dt, names=self.joint_names
        )
        m = self.config.joint_margin
        self._q_lo = np.asarray(robot.q_min)[self.joint_indices] + m
        self._q_hi = np.asarray(robot.q_max)[self.joint_indices] - m
        self._limit = self.controller.dp_limit.copy()
        self._unit = np.array([0.0, 0.0, 1.0])  # Eq. (30) with F = 1 N: τ = J_zᵀ
        self._u = np.zeros((2, 3))
        kappa = self.controller.kappa
        # -κ1 >= 0 and -κ2 >= 0 per axis, (2, 3) (left, right): the implicit step's
        # denominators and signs rely on it (every LQR design of the model gives it)
        if self.config.integration == "implicit" and (
            np.any(kappa[:, 0] > 0.0) or np.any(kappa[:, 1] > 0.0)
        ):
            raise ParameterError(
                "arm_compliance.axis",
                kappa[:, :2].tolist(),
                "implicit integration needs kappa1 <= 0 and kappa2 <= 0 (an LQR design of "
                "the viscoelastic model); use integration: explicit for other gains",
            )
        self._g1 = -kappa[:, 0].reshape(2, 3)
        self._g2 = -kappa[:, 1].reshape(2, 3)
        self._k3 = kappa[:, 2].reshape(2, 3).copy()
        self._k4 = kappa[:, 3].reshape(2, 3).copy()
        self._zero6 = np.zeros(6)
        self._lo = np.zeros(6)
        self._hi = np.zeros(6)
        self._stroke: np.ndarray | None = None

    def set_stroke_limit(self, limit: Any) -> None:
        """Bound ``|Δq|`` inside the compliance core (its own anti-windup bounds).

        The bound is intersected with the joint range and ``dp_limit`` at every
        :meth:`update`, so the core's ``Δq`` and ``Δq̇`` never run past it (no windup).

        Args:
            limit: (6,) [rad] largest ``|Δq|`` per joint (``joint_names`` order), finite and
                >= 0, or ``None`` for no bound besides the joint range and ``dp_limit``.

        Raises:
            ParameterError: Wrong shape, negative or non-finite entries.
        """
        if limit is None:
            self._stroke = None
            return
        value = np.array(limit, dtype=float)
        if value.shape != (6,) or not np.all(np.isfinite(value)) or np.any(value < 0.0):
            raise ParameterError("limit", limit, "must be 6 finite numbers >= 0 [rad] or None")
        self._stroke = value

    @property
    def enabled(self) -> bool:
        """Whether the offsets are applied."""
        return self.config.enabled

    def reset(self) -> None:
        """Zero the offsets and the controller's filter history."""
        self.controller.reset()

    def _rate(self, inside: np.ndarray, rate: np.ndarray) -> np.ndarray:
        """(2,) [N/s] Ḟ of the model torque rates while the hands are within h0."""
        if self.config.torque_rate == "approach":
            rate = np.minimum(rate, 0.0)
        return np.where(inside, -self.impact.stiffness * rate, 0.0)

    def _end_of_period_rate(
        self, h: np.ndarray, hd: np.ndarray, inside: np.ndarray, u: np.ndarray
    ) -> np.ndarray:
        """(2,) [m/s] hand rates at the end of this period, with this period's Eq. (17).

        One step of Eqs. (16)-(17) changes the offset rates by ``δ = T·(c - w·ḣ')``,
        where ``c`` holds the terms that do not depend on the hand rate (the spring
        force, ``κ3 Δq``, ``κ4 Δq̇``) and ``w = (B·(-κ1) + K·(-κ2))∘J_z`` the ones that do
        (Eq. (32)'s damping through κ1, the model ``τ̇`` through κ2), and the hand rate
        becomes ``ḣ' = ḣ + J_z·δ`` (the body keeps its velocity, the servos follow the
        command). Taking both at the end of the period gives, per arm,
        ``ḣ' = (ḣ + T J_z·c) / (1 + T J_z·w)``. The terms are one-sided (approach only)
        and the sign of ``ḣ'`` is the sign of ``ḣ + T J_z·c`` whatever the branch, so the
        branch is known before solving.
        """
        ctrl = self.controller
        dt = self.dt
        k = self.impact.stiffness
        spring = (k * (self.impact.rest_height - h)) * inside
        back = self._k3 * ctrl.dp.reshape(2, 3) + self._k4 * ctrl.dp_dot.reshape(2, 3)
        c = self._g1 * u * spring[:, None] - back
        x = hd + dt * (u * c).sum(axis=1)
        approaching = inside & (x < 0.0)
        damped = approaching if self.impact.config.damping_gate else x < 0.0
        uu = u * u
        damping = (self.impact.damping * (self._g1 * uu).sum(axis=1)) * damped
        rate = self.config.torque_rate
        if rate == "filter":  # the core differentiates τ itself
            return x / (1.0 + dt * damping)
        rate_gain = (k * (self._g2 * uu).sum(axis=1)) * (inside if rate == "model" else approaching)
        return x / (1.0 + dt * (damping + rate_gain))

    def update(
        self,
        R_world_imu: np.ndarray,
        angular_velocity_imu: np.ndarray,
        q_joints: np.ndarray,
        v_joints: np.ndarray,
        q_desired: np.ndarray,
    ) -> ArmComplianceState:
        """Advance one control period.

        Args:
            R_world_imu: (3, 3) IMU orientation.
            angular_velocity_imu: (3,) [rad/s] gyro, imu frame.
            q_joints: (n_joints,) [rad] encoder positions.
            v_joints: (n_joints,) [rad/s] encoder velocities.
            q_desired: (6,) [rad] desired arm joint angles q^d (``joint_names`` order): the
                offsets are clamped so that ``q_desired + offsets`` stays in the joint range.

        Returns:
            The :class:`ArmComplianceState` of this tick.
        """
        robot = self.robot
        est = self.estimator
        cfg = self.config
        q = est.configuration(R_world_imu, q_joints)
        v = est.velocity(q, angular_velocity_imu, v_joints)
        h, hd = est.heights(q, v)
        h_meas = h
        if cfg.lead_time > 0.0:  # Eq. (32) on the anticipated height (lead_time)
            h = h + cfg.lead_time * np.minimum(hd, 0.0)
        u = self._u
        for i, side in enumerate(SIDES):
            u[i] = robot.arm_joint_torques(q, side, self._unit, self._v_idx[i])  # J_z,iᵀ (30)
        inside = h < self.impact.rest_height
        rate = hd
        if cfg.enabled and cfg.integration == "implicit":
            rate = self._end_of_period_rate(h, hd, inside, u)
        force = self.impact.force(h, rate)
        tau = (u * force[:, None]).reshape(6)
        if not self.config.enabled:
            return ArmComplianceState(self._zero6.copy(), h_meas, hd, force, tau.copy())
        qd = np.asarray(q_desired, dtype=float)
        if qd.shape != (6,):
            raise ParameterError("q_desired", qd.shape, "must have shape (6,)")
        np.subtract(self._q_lo, qd, out=self._lo)
        np.minimum(self._lo, 0.0, out=self._lo)
        np.maximum(self._lo, -self._limit, out=self._lo)
        np.subtract(self._q_hi, qd, out=self._hi)
        np.maximum(self._hi, 0.0, out=self._hi)
        np.minimum(self._hi, self._limit, out=self._hi)
        if self._stroke is not None:
            np.maximum(self._lo, -self._stroke, out=self._lo)
            np.minimum(self._hi, self._stroke, out=self._hi)
        self.controller.set_dp_bounds(self._lo, self._hi)
        if cfg.torque_rate != "filter":
            tau_dot = (u * self._rate(inside, rate)[:, None]).reshape(6)
            dq = self.controller.step(tau, 0.0, tau_dot, 0.0)
        else:
            # f^d = 0 is constant, so its estimated rate is 0: pass it (same result, skips
            # the f^d half of the rate filter).
            dq = self.controller.step(tau, 0.0, None, 0.0)
        return ArmComplianceState(dq, h_meas, hd, force, tau.copy())
