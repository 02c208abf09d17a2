r"""Reduced models of the forward fall: telescopic / fixed-length inverted pendulum with flywheel.

After the paper's ref. [19] (Li et al., ROMANSY 2018), the falling robot is modelled in the
sagittal plane (x forward, z up; angles from the vertical, positive for a forward pitch,
i.e. a rotation about +y; ``u(φ) = (sin φ, cos φ)``). Derivation (wbcomp's; ref. [19] gives the
two models, not these equations):

Phase 1, telescopic inverted pendulum with flywheel (TIPF), until the knees touch.
    A point mass m sits at distance l from the pivot T, the front edge of the soles (the
    robot tips over its toes), at angle θ from the vertical. The leg is the robot's: a rigid
    lower leg T→J (toe edge to the knee joint axis J, the ankle joint being held) of length
    a and a rigid thigh J→C (knee axis to the mass point C, a point fixed in the thigh: the
    standing CoM) of length b. Folding the knee changes l; by the law of cosines the angle
    at T between T→C and T→J is α(l) = acos((a² + l² − b²)/(2al)) and the angle at C between
    C→T and C→J is γ(l) = acos((b² + l² − a²)/(2bl)); the interior knee angle is
    κ = π − α − γ, the lower leg has the angle β = θ + α and the thigh line J→C the angle
    φ = θ − γ. The flywheel (inertia I, the body's pitch inertia about its CoM) is the upper
    body; its angle relative to the thigh line is the prescribed ψ(t) (ψ = 0 standing), so
    its absolute angle is θ_f = φ − φ_s + ψ (φ_s: thigh-line angle standing).
    Angular momentum about T: H = m l² θ̇ + I θ̇_f; gravity's moment about T is m g l sin θ and
    Ḣ equals it, so with l(t) and ψ(t) prescribed:

        (m l² + I) θ̈ = m g l sin θ − 2 m l l̇ θ̇ − I (ψ̈ − γ̈),    γ̈ = γ''(l) l̇² + γ'(l) l̈.

    The knee contact point K (front of the knee pad) is fixed in the lower leg, so
    K = T + R(β − β_s)(K_s − T); phase 1 ends when its height reaches the ground.

Knee impact (inelastic: the pad sticks, the massless lower leg stops on the ground).
    The impulse reaches the thigh through the knee axis J, so the thigh + mass + flywheel
    angular momentum about J is conserved, ψ̇ being continuous (position-controlled hip):

        (m b² + I) φ̇⁺ = m (r_JC × v_C⁻) + I φ̇⁻,    r × v = r_z v_x − r_x v_z.

    The knees absorb the vertical impulse Π_z = m (v_Cz⁺ − v_Cz⁻).

Phase 2, inverted pendulum with flywheel of fixed length b pivoting on the (now fixed) knee
axis, angle θ₂ = φ of J→C, until the chest contact point touches the ground:

        (m b² + I) θ̈₂ = m g b sin θ₂ − I ψ̈;   the knee extends as κ = θ₂ + π − β_c.

The single model (for comparison) is phase 1 with l held at its standing value and no knee
event: one inverted pendulum with flywheel from the toes to the chest contact.

Impact measures. A contact point hitting a pad of stiffness k with vertical speed v and
effective mass m_eff sees the peak force F = v·sqrt(k·m_eff) (undamped spring). For the
chest, m_eff = J_p / x² (J_p = m ρ² + I the inertia about the pivot, ρ the pivot-mass
distance, x the horizontal pivot-chest distance; the flywheel is locked by the
position-controlled joints at the instant of impact), capped at m. For the knees,
m_eff = Π_z / v_knee, so F_knee = sqrt(k·Π_z·v_knee).

The integration of these models (RK4, event location, the impact maps applied at the
events) and the sampled fall are :mod:`wbcomp.falling.fall_simulation`.

Unilateral contact is checked through the vertical ground reaction N = m (g + z̈_C) >= 0
(the pivot must not lift off); the knee torque holding the leg in phase 1 is
F_leg·dl/dκ with the leg force F_leg = m (l̈ − l θ̇² + g cos θ) and dl/dκ = a b sin κ / l.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TypeVar

import numpy as np

from ..exceptions import ParameterError

GRAVITY = 9.81
"""[m/s²] gravitational acceleration used by the reduced models."""


Point = tuple[float, float]
#: A scalar or an array of samples (the dynamics accept both).
FloatOrArray = TypeVar("FloatOrArray", float, np.ndarray)


@dataclass(frozen=True)
class SagittalGeometry:
    """Sagittal-plane points of the robot in its standing posture, [m], as (x, z) pairs.

    x is forwards, z up, the soles at z = 0. ``toe``: the soles' front edge (pivot of phase
    1); ``knee_joint``: knee axis; ``knee``: knee contact point (front of the knee pad, fixed
    in the lower leg); ``mass``: the model's mass point (standing CoM, fixed in the thigh);
    ``hip``, ``waist``: hip and waist pitch axes; ``chest``: chest contact point,
    ``head``: head centre and ``shoulder``: shoulder pitch axis (all fixed in the torso).
    Defaults: the BHR-6P model of ``robots/bhr6p`` (left leg plane).
    """

    toe: Point = (0.135, 0.0)
    knee_joint: Point = (0.1129, 0.4141)
    knee: Point = (0.1557, 0.3624)
    mass: Point = (0.0, 0.7861)
    hip: Point = (-0.0112, 0.7198)
    waist: Point = (-0.0432, 0.9343)
    chest: Point = (0.0668, 1.1543)
    head: Point = (-0.0432, 1.4343)
    shoulder: Point = (-0.0432, 1.2343)

    def __post_init__(self) -> None:
        for name in (
            "toe", "knee_joint", "knee", "mass", "hip", "waist", "chest", "head", "shoulder"
        ):  # fmt: skip
            p = getattr(self, name)
            if len(p) != 2 or not all(isinstance(v, float | int) and math.isfinite(v) for v in p):
                raise ParameterError(name, p, "must be a finite (x, z) pair")
        if abs(self.toe[1]) > 1e-6:
            raise ParameterError("toe", self.toe, "must be on the ground (z = 0)")


def _angle(dx: float, dz: float) -> float:
    """Angle from the vertical, positive forwards, of the vector (dx, dz)."""
    return math.atan2(dx, dz)


def _dist(p: Point, q: Point) -> float:
    return math.hypot(p[0] - q[0], p[1] - q[1])


def _rot(angle: float, x: float, z: float) -> tuple[float, float]:
    """Rotate (x, z) by ``angle`` about +y (positive: z towards x)."""
    c, s = math.cos(angle), math.sin(angle)
    return x * c + z * s, -x * s + z * c


@dataclass(frozen=True)
class FallModel:
    """Parameters of the reduced fall models (TIPF phase 1, IPF phase 2).

    Sources: the two models are the paper's (after its ref. [19]). The defaults are those
    :class:`~wbcomp.falling.wholebody.WholeBodyFallMap` reads off wbcomp's BHR-6P model
    (``robots/bhr6p``: geometry, inertia, joint ranges, rate and torque limits, pad
    stiffnesses; the 50 kg mass is the paper's); ``waist_share``, ``head_radius``,
    ``hip_clearance`` and the limits' use as constraints are wbcomp's estimates.

    Attributes:
        geometry: standing-posture sagittal points.
        mass: m [kg].
        inertia: I [kg·m²], flywheel pitch inertia.
        leg_length_range: [m] (min, max) of the toe-mass distance l, from the knee range.
        flywheel_range: [rad] (min, max) of the flywheel angle ψ relative to the thigh line
            (0 standing; positive = upper body pitching forwards).
        knee_angle_max: [rad] largest interior knee angle allowed (from the knee joint's
            extension limit; may exceed π in phase 2, where the leg triangle is not used).
        flywheel_torque_limit: [N·m] bound on |I θ̈_f|.
        flywheel_rate_limit: [rad/s] bound on |ψ̇|.
        knee_torque_limit: [N·m] bound on the (both knees') torque F_leg·dl/dκ in phase 1.
        knee_rate_limit: [rad/s] bound on the knee joint rate |κ̇|.
        waist_share: fraction of ψ realised by the waist joint (rest by the hips); sets where
            the chest rotates.
        torso_stand_pitch: [rad] torso pitch (from the vertical, forwards) standing.
        head_radius: [m] radius of the head around ``geometry.head``; the head must stay above
            the ground until the chest touches (the chest pad, not the head, lands).
        hip_clearance: [m] smallest height of the hip axis (thigh thickness): the thighs must
            not go through the ground.
        shoulder_clearance: [m] smallest height of the shoulder axis before the knees touch
            (the arm's reach: the hands cannot touch the ground before the knees, whatever
            the arm posture).
        chest_stiffness: [N/m] chest pad stiffness (impact-force estimate).
        knee_stiffness: [N/m] stiffness of both knee pads together.
        gravity: [m/s²].
    """

    geometry: SagittalGeometry = field(default_factory=SagittalGeometry)
    mass: float = 50.0
    inertia: float = 5.97
    leg_length_range: tuple[float, float] = (0.5026, 0.8034)
    flywheel_range: tuple[float, float] = (-0.625, 1.875)
    knee_angle_max: float = math.pi - 0.02
    flywheel_torque_limit: float = 300.0
    flywheel_rate_limit: float = 10.0
    knee_torque_limit: float = 400.0
    knee_rate_limit: float = 8.0
    waist_share: float = 0.4
    torso_stand_pitch: float = 0.0
    head_radius: float = 0.09
    hip_clearance: float = 0.06
    shoulder_clearance: float = 0.68
    chest_stiffness: float = 2.5e5
    knee_stiffness: float = 5.0e5
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        for name in (
            "mass", "inertia", "flywheel_torque_limit", "flywheel_rate_limit",
            "knee_torque_limit", "knee_rate_limit", "chest_stiffness", "knee_stiffness",
            "gravity",
        ):  # fmt: skip
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0.0):
                raise ParameterError(name, v, "must be finite and > 0")
        if not (math.isfinite(self.shoulder_clearance) and self.shoulder_clearance >= 0.0):
            raise ParameterError(
                "shoulder_clearance", self.shoulder_clearance, "must be finite and >= 0"
            )
        if not (math.isfinite(self.hip_clearance) and self.hip_clearance >= 0.0):
            raise ParameterError("hip_clearance", self.hip_clearance, "must be finite and >= 0")
        if not (math.isfinite(self.head_radius) and self.head_radius >= 0.0):
            raise ParameterError("head_radius", self.head_radius, "must be finite and >= 0")
        if not math.isfinite(self.torso_stand_pitch):
            raise ParameterError("torso_stand_pitch", self.torso_stand_pitch, "must be finite")
        if not 0.0 <= self.waist_share <= 1.0:
            raise ParameterError("waist_share", self.waist_share, "must be in [0, 1]")
        lo, hi = self.leg_length_range
        a, b = self.lower_leg_length, self.thigh_length
        if not (abs(a - b) < lo < hi < a + b):
            raise ParameterError(
                "leg_length_range",
                self.leg_length_range,
                f"must satisfy |a-b| < min < max < a+b with a={a:.4f}, b={b:.4f}",
            )
        if not (lo - 1e-9 <= self.stand_length <= hi + 1e-9):
            raise ParameterError(
                "leg_length_range",
                self.leg_length_range,
                f"must contain the standing length {self.stand_length:.4f}",
            )
        flo, fhi = self.flywheel_range
        if not (flo <= 0.0 <= fhi):
            raise ParameterError("flywheel_range", self.flywheel_range, "must contain 0")
        offset = self.stand_lower_leg_angle - self.stand_angle
        if abs(offset - self.alpha(self.stand_length)) > 1e-6:
            raise ParameterError(
                "geometry", self.geometry, "the knee axis must be in front of the toe-mass line"
            )

    # --- geometry ---------------------------------------------------------------------
    @property
    def lower_leg_length(self) -> float:
        """A [m], toe edge to knee axis."""
        return _dist(self.geometry.knee_joint, self.geometry.toe)

    @property
    def thigh_length(self) -> float:
        """B [m], knee axis to mass point (phase-2 pendulum length)."""
        return _dist(self.geometry.mass, self.geometry.knee_joint)

    @property
    def stand_length(self) -> float:
        """[m] toe-mass distance standing."""
        return _dist(self.geometry.mass, self.geometry.toe)

    @property
    def stand_angle(self) -> float:
        """θ_s [rad], angle of the toe→mass line standing (negative: mass behind the toes)."""
        g = self.geometry
        return _angle(g.mass[0] - g.toe[0], g.mass[1] - g.toe[1])

    @property
    def stand_lower_leg_angle(self) -> float:
        """β_s [rad], angle of the toe→knee-axis segment standing."""
        g = self.geometry
        return _angle(g.knee_joint[0] - g.toe[0], g.knee_joint[1] - g.toe[1])

    @property
    def stand_thigh_angle(self) -> float:
        """φ_s [rad], angle of the knee-axis→mass line standing."""
        g = self.geometry
        return _angle(g.mass[0] - g.knee_joint[0], g.mass[1] - g.knee_joint[1])

    def alpha(self, length: float) -> float:
        """α(l) [rad], angle at the toe between toe→mass and toe→knee axis."""
        a, b = self.lower_leg_length, self.thigh_length
        c = (a * a + length * length - b * b) / (2 * a * length)
        return math.acos(max(-1.0, min(1.0, c)))

    def gamma(self, length: float) -> float:
        """γ(l) [rad], angle at the mass point between mass→toe and mass→knee axis."""
        a, b = self.lower_leg_length, self.thigh_length
        c = (b * b + length * length - a * a) / (2 * b * length)
        return math.acos(max(-1.0, min(1.0, c)))

    def knee_angle(self, length: float) -> float:
        """κ(l) [rad], interior knee angle (π = straight) for the toe-mass distance l."""
        return math.pi - self.alpha(length) - self.gamma(length)

    def length_from_knee_angle(self, knee_angle: float) -> float:
        """Toe-mass distance l [m] for the interior knee angle κ [rad]."""
        a, b = self.lower_leg_length, self.thigh_length
        return math.sqrt(a * a + b * b - 2.0 * a * b * math.cos(knee_angle))

    def _alpha_rate(self, length: float, rate: float) -> float:
        a, b = self.lower_leg_length, self.thigh_length
        c = (a * a + length * length - b * b) / (2 * a * length)
        dc = 1.0 / (2 * a) - (a * a - b * b) / (2 * a * length * length)
        return -dc / math.sqrt(max(1e-12, 1.0 - c * c)) * rate

    def _gamma_derivatives(self, length: float) -> tuple[float, float]:
        """γ'(l), γ''(l)."""
        a, b = self.lower_leg_length, self.thigh_length
        l2 = length * length
        c = (b * b + l2 - a * a) / (2 * b * length)
        dc = 1.0 / (2 * b) - (b * b - a * a) / (2 * b * l2)
        ddc = (b * b - a * a) / (b * l2 * length)
        s2 = max(1e-12, 1.0 - c * c)
        s = math.sqrt(s2)
        return -dc / s, -ddc / s - c * dc * dc / (s2 * s)

    def knee_contact(self, lower_leg_angle: float) -> Point:
        """Knee contact point (x, z) [m] for the lower-leg angle β [rad] (toe on the pivot)."""
        g = self.geometry
        x, z = _rot(
            lower_leg_angle - self.stand_lower_leg_angle, g.knee[0] - g.toe[0], g.knee[1] - g.toe[1]
        )
        return g.toe[0] + x, g.toe[1] + z

    def points(
        self, knee_joint: Point, thigh_angle: float, flywheel: float, lower_leg_angle: float
    ) -> dict[str, Point]:
        """Positions of the model points.

        Args:
            knee_joint: (x, z) [m] knee axis.
            thigh_angle: φ [rad], absolute angle of the knee-axis→mass line.
            flywheel: ψ [rad].
            lower_leg_angle: β [rad], absolute angle of the toe→knee-axis segment.

        Returns:
            ``{"knee_joint", "knee", "mass", "hip", "waist", "chest", "head"}`` → (x, z) [m]
            (``head``: the head centre).
        """
        g = self.geometry
        d = thigh_angle - self.stand_thigh_angle
        jx, jz = knee_joint
        mx, mz = _rot(d, g.mass[0] - g.knee_joint[0], g.mass[1] - g.knee_joint[1])
        hx, hz = _rot(d, g.hip[0] - g.knee_joint[0], g.hip[1] - g.knee_joint[1])
        hx, hz = jx + hx, jz + hz
        w = self.waist_share
        wx, wz = _rot(d + (1.0 - w) * flywheel, g.waist[0] - g.hip[0], g.waist[1] - g.hip[1])
        wx, wz = hx + wx, hz + wz
        cx, cz = _rot(d + flywheel, g.chest[0] - g.waist[0], g.chest[1] - g.waist[1])
        ex, ez = _rot(d + flywheel, g.head[0] - g.waist[0], g.head[1] - g.waist[1])
        kx, kz = _rot(
            lower_leg_angle - self.stand_lower_leg_angle,
            g.knee[0] - g.knee_joint[0],
            g.knee[1] - g.knee_joint[1],
        )
        return {
            "knee_joint": (jx, jz),
            "knee": (jx + kx, jz + kz),
            "mass": (jx + mx, jz + mz),
            "hip": (hx, hz),
            "waist": (wx, wz),
            "chest": (wx + cx, wz + cz),
            "head": (wx + ex, wz + ez),
        }

    def _chest(
        self,
        jx: float,
        jz: float,
        d: float,
        psi: float,
        jvx: float,
        jvz: float,
        dd: float,
        psid: float,
    ) -> tuple[float, float, float, float]:
        """Chest point position and velocity (x, z, vx, vz).

        ``j*``: knee axis position and velocity; ``d``, ``dd``: thigh rotation w.r.t.
        standing and its rate; ``psi``, ``psid``: flywheel angle and rate.
        """  # fmt: skip
        g = self.geometry
        w = self.waist_share
        hx, hz = _rot(d, g.hip[0] - g.knee_joint[0], g.hip[1] - g.knee_joint[1])
        wx, wz = _rot(d + (1.0 - w) * psi, g.waist[0] - g.hip[0], g.waist[1] - g.hip[1])
        cx, cz = _rot(d + psi, g.chest[0] - g.waist[0], g.chest[1] - g.waist[1])
        r1, r2, r3 = dd, dd + (1.0 - w) * psid, dd + psid
        # d/dt R(β) r = β̇ (z, -x) of the rotated vector
        vx = jvx + r1 * hz + r2 * wz + r3 * cz
        vz = jvz - r1 * hx - r2 * wx - r3 * cx
        return jx + hx + wx + cx, jz + hz + wz + cz, vx, vz

    def effective_mass(self, pivot_distance: float, lever: float) -> float:
        """Effective vertical mass [kg] at a point at horizontal distance ``lever`` from the pivot.

        Args:
            pivot_distance: ρ [m], distance from the pivot to the mass point.
            lever: x [m], horizontal distance from the pivot to the contact point.
        """
        inertia = self.mass * pivot_distance * pivot_distance + self.inertia
        if lever * lever * self.mass <= inertia:
            return self.mass
        return inertia / (lever * lever)

    # --- dynamics -----------------------------------------------------------------------
    def pitch_acceleration(
        self,
        length: FloatOrArray,
        length_rate: FloatOrArray,
        sin_angle: FloatOrArray,
        rate: FloatOrArray,
        flywheel_acceleration: FloatOrArray,
    ) -> FloatOrArray:
        """θ̈ [rad/s²] of the pendulum with flywheel (floats or arrays alike).

        Phase 1: ``(m l² + I) θ̈ = m g l sin θ − 2 m l l̇ θ̇ − I (ψ̈ − γ̈)``; phase 2 is the
        same law with ``l = b``, ``l̇ = 0`` and ``γ̈ = 0``.

        Args:
            length: l [m], pivot-mass distance.
            length_rate: l̇ [m/s].
            sin_angle: sin θ of the pivot→mass line.
            rate: θ̇ [rad/s].
            flywheel_acceleration: ψ̈ − γ̈ [rad/s²], the flywheel's acceleration relative
                to the pivot→mass line.
        """
        m, g, inertia = self.mass, self.gravity, self.inertia
        torque = (
            m * g * length * sin_angle
            - 2.0 * m * length * length_rate * rate
            - inertia * flywheel_acceleration
        )
        return torque / (m * length * length + inertia)

    def knee_impact(
        self, r_joint_mass: Point, mass_velocity: Point, thigh_angle: float, thigh_rate: float
    ) -> tuple[float, float]:
        """Inelastic knee touchdown: the thigh rate after it and the knees' vertical impulse.

        Angular momentum about the knee axis J is conserved:
        ``(m b² + I) φ̇⁺ = m (r_JC × v_C⁻) + I φ̇⁻`` with ``r × v = r_z v_x − r_x v_z``;
        the knees absorb ``Π_z = m (v_Cz⁺ − v_Cz⁻)``.

        Args:
            r_joint_mass: (x, z) [m] knee axis → mass point.
            mass_velocity: (vx, vz) [m/s] of the mass point before the impact.
            thigh_angle: φ [rad] at the impact.
            thigh_rate: φ̇⁻ [rad/s] before the impact.

        Returns:
            (φ̇⁺ [rad/s], Π_z [N·s] >= 0).
        """
        b, m, inertia = self.thigh_length, self.mass, self.inertia
        rx, rz = r_joint_mass
        cross = rz * mass_velocity[0] - rx * mass_velocity[1]
        rate_after = (m * cross + inertia * thigh_rate) / (m * b * b + inertia)
        vz_after = -b * rate_after * math.sin(thigh_angle)
        return rate_after, max(m * (vz_after - mass_velocity[1]), 0.0)

    def knee_force(self, impulse: float, speed: float) -> float:
        """[N] peak knee force ``sqrt(k Π_z v)`` of a touchdown at ``speed`` [m/s]."""
        return math.sqrt(self.knee_stiffness * impulse * speed)

    def chest_force(self, speed: float, effective_mass: float) -> float:
        """[N] peak chest force ``v sqrt(k m_eff)`` (undamped pad) at ``speed`` [m/s]."""
        return speed * math.sqrt(self.chest_stiffness * effective_mass)
