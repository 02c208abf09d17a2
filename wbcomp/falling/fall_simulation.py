"""Simulation of the reduced fall models: the simulated fall and its samples.

The models and their laws (equations of motion, impact maps) are
:mod:`wbcomp.falling.pendulum`. :func:`simulate` runs phase 1 (the toe pivot) until the knee
or the chest touches the ground, applies the knee impact map and runs phase 2 (the knee
pivot) until the chest touches (:mod:`wbcomp.falling.fall_integrator`: θ only, scalar
``math``); everything else along the fall (kinematics, ground reaction, torques) is
computed afterwards, vectorised (:class:`FallSimulation`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..exceptions import ParameterError
from .fall_integrator import FallIntegrator, Trace, integrate
from .pendulum import FallModel, Point
from .profiles import ViaPointProfile

__all__ = ["FallEvents", "FallSimulation", "simulate"]


class FallEvents(NamedTuple):
    """Contacts and impact estimates of one simulated fall.

    Attributes:
        knee_time: [s] knee touchdown time, NaN if none (single model, or chest first).
        chest_time: [s] chest touchdown time, NaN if the fall did not end in the horizon.
        knee_speed: [m/s] downward speed of the knee contact point at touchdown (0 if none).
        knee_impulse: [N·s] vertical impulse absorbed by the knees.
        knee_force: [N] estimated peak knee force sqrt(k Π v).
        chest_speed: [m/s] downward chest speed at touchdown.
        chest_effective_mass: [kg] effective mass at the chest contact.
        chest_force: [N] estimated peak chest force v sqrt(k m_eff).
        knee_position: (x, z) [m] knee contact point at touchdown (NaN if none).
        knee_joint_position: (x, z) [m] knee axis at touchdown: the phase-2 pivot.
        lower_leg_angle: [rad] lower-leg angle β_c at touchdown (NaN if none).
    """

    knee_time: float
    chest_time: float
    knee_speed: float
    knee_impulse: float
    knee_force: float
    chest_speed: float
    chest_effective_mass: float
    chest_force: float
    knee_position: Point
    knee_joint_position: Point
    lower_leg_angle: float


@dataclass(frozen=True)
class FallSimulation:
    """Sampled reduced-model fall.

    Attributes:
        t: (n,) [s] sample times (fixed step, plus the event times; the knee touchdown
            appears twice, before and after the impact).
        phase: (n,) 1 (toe pivot) or 2 (knee pivot).
        angle: (n,) [rad] θ (phase 1, toe→mass) or θ₂ (phase 2, knee axis→mass).
        rate: (n,) [rad/s] its rate.
        length: (n,) [m] pivot-mass distance (l, then b).
        flywheel: (n,) [rad] ψ.
        flywheel_rate: (n,) [rad/s] ψ̇.
        thigh_angle: (n,) [rad] φ, absolute angle of the knee-axis→mass line.
        lower_leg_angle: (n,) [rad] β, absolute angle of the toe→knee-axis segment (θ + α in
            phase 1, held in phase 2).
        torso_pitch: (n,) [rad] torso pitch from the vertical (the flywheel's absolute angle
            plus the standing torso pitch).
        knee_angle: (n,) [rad] κ, interior knee angle.
        knee_rate: (n,) [rad/s] its rate.
        knee_x, knee_z: (n,) [m] knee contact point.
        chest_z: (n,) [m] chest contact point height.
        head_z: (n,) [m] height of the lowest point of the head.
        hip_z: (n,) [m] height of the hip axis.
        shoulder_z: (n,) [m] height of the shoulder axis.
        normal_force: (n,) [N] vertical ground reaction at the pivot.
        flywheel_torque: (n,) [N·m] I θ̈_f.
        knee_torque: (n,) [N·m] knee torque (both knees) F_leg·dl/dκ holding the leg in phase
            1 (0 in phase 2).
        events: contacts and impact estimates.
        two_phase: whether the knee event was modelled.
    """

    t: np.ndarray
    phase: np.ndarray
    angle: np.ndarray
    rate: np.ndarray
    length: np.ndarray
    flywheel: np.ndarray
    flywheel_rate: np.ndarray
    thigh_angle: np.ndarray
    lower_leg_angle: np.ndarray
    torso_pitch: np.ndarray
    knee_angle: np.ndarray
    knee_rate: np.ndarray
    knee_x: np.ndarray
    knee_z: np.ndarray
    chest_z: np.ndarray
    head_z: np.ndarray
    hip_z: np.ndarray
    shoulder_z: np.ndarray
    normal_force: np.ndarray
    flywheel_torque: np.ndarray
    knee_torque: np.ndarray
    events: FallEvents
    two_phase: bool

    @property
    def ended(self) -> bool:
        """Whether the chest reached the ground within the horizon."""
        return bool(np.isfinite(self.events.chest_time))


def _leg_angles(model: FallModel, length: np.ndarray) -> dict[str, np.ndarray]:
    """Vectorised α, α', γ, γ', γ'' of the leg triangle for toe-mass distances ``length``."""
    a, b = model.lower_leg_length, model.thigh_length
    lv = np.asarray(length, dtype=float)
    l2 = lv * lv
    ca = np.clip((a * a + l2 - b * b) / (2 * a * lv), -1.0, 1.0)
    dca = 1.0 / (2 * a) - (a * a - b * b) / (2 * a * l2)
    cg = np.clip((b * b + l2 - a * a) / (2 * b * lv), -1.0, 1.0)
    dcg = 1.0 / (2 * b) - (b * b - a * a) / (2 * b * l2)
    ddcg = (b * b - a * a) / (b * l2 * lv)
    s2 = np.maximum(1e-12, 1.0 - cg * cg)
    sg = np.sqrt(s2)
    return {
        "alpha": np.arccos(ca),
        "dalpha": -dca / np.sqrt(np.maximum(1e-12, 1.0 - ca * ca)),
        "gamma": np.arccos(cg),
        "dgamma": -dcg / sg,
        "ddgamma": -ddcg / sg - cg * dcg * dcg / (s2 * sg),
    }


def simulate(
    model: FallModel,
    leg: ViaPointProfile,
    flywheel: ViaPointProfile,
    initial_angle: float,
    initial_rate: float,
    *,
    two_phase: bool = True,
    telescopic: bool | None = None,
    dt: float = 1e-3,
    horizon: float = 2.0,
) -> FallSimulation:
    """Simulate the reduced-model fall until the chest touches the ground (or the horizon).

    Args:
        model: reduced-model parameters.
        leg: profile of the toe-mass distance l(t) [m] in phase 1 (ignored by the single
            model, which keeps l at ``leg.start``).
        flywheel: profile of the flywheel angle ψ(t) [rad].
        initial_angle: θ(0) [rad] of the toe→mass line.
        initial_rate: θ̇(0) [rad/s].
        two_phase: model the knee touchdown and phase 2 (False: a single model).
        telescopic: the leg follows ``leg`` until the knees touch (TIPF); False holds it at
            ``leg.start`` (the fixed-length IPF); None: ``two_phase``.
        dt: [s] RK4 step.
        horizon: [s] longest simulated time.

    Returns:
        The sampled :class:`FallSimulation`.
    """
    if not (dt > 0.0 and horizon > dt):
        raise ParameterError("dt/horizon", (dt, horizon), "need 0 < dt < horizon")
    telescopic = two_phase if telescopic is None else telescopic
    integ = FallIntegrator(model, leg, flywheel, two_phase, telescopic)
    trace = Trace()
    knee, chest = integrate(
        integ, trace, float(initial_angle), float(initial_rate), dt, math.ceil(horizon / dt)
    )
    events = FallEvents(
        knee_time=knee.time,
        chest_time=chest.time,
        knee_speed=knee.speed,
        knee_impulse=knee.impulse,
        knee_force=knee.force,
        chest_speed=chest.speed,
        chest_effective_mass=chest.effective_mass,
        chest_force=chest.force,
        knee_position=knee.position,
        knee_joint_position=knee.joint_position,
        lower_leg_angle=knee.lower_leg_angle,
    )
    return _sampled(
        model, leg, flywheel, (two_phase, telescopic), np.array(trace.t),
        np.array(trace.phase, dtype=int),
        np.array(trace.angle), np.array(trace.rate), events,
    )  # fmt: skip


def _rot_v(angle: np.ndarray, v: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    c, s = np.cos(angle), np.sin(angle)
    return v[0] * c + v[1] * s, -v[0] * s + v[1] * c


def _sampled(
    model: FallModel,
    leg: ViaPointProfile,
    flywheel: ViaPointProfile,
    flags: tuple[bool, bool],
    t: np.ndarray,
    phase: np.ndarray,
    th: np.ndarray,
    thd: np.ndarray,
    events: FallEvents,
) -> FallSimulation:
    """Vectorised kinematics, ground reaction, torques and rates along a simulated fall.

    ``flags``: (two_phase, telescopic) of :func:`simulate`.
    """
    two_phase, telescopic = flags
    m, g, inertia = model.mass, model.gravity, model.inertia
    a, b = model.lower_leg_length, model.thigh_length
    geo = model.geometry
    if telescopic:
        lv, ld, ldd = leg.evaluate(t)
    else:
        lv, ld, ldd = np.full(t.shape, leg.start), np.zeros(t.shape), np.zeros(t.shape)
    psi, psid, psidd = flywheel.evaluate(t)
    p1 = phase == 1
    ang = _leg_angles(model, np.where(p1, lv, model.stand_length))
    gdd = ang["ddgamma"] * ld * ld + ang["dgamma"] * ldd
    s, c = np.sin(th), np.cos(th)
    rho = np.where(p1, lv, b)
    rhod = np.where(p1, ld, 0.0)
    thdd = model.pitch_acceleration(rho, rhod, s, thd, np.where(p1, psidd - gdd, psidd))
    rhodd = np.where(p1, ldd, 0.0)
    zdd = rhodd * c - 2.0 * rhod * thd * s - rho * thdd * s - rho * thd * thd * c
    thigh = np.where(p1, th - ang["gamma"], th)
    thigh_dd = np.where(p1, thdd - gdd, thdd)
    beta = np.where(p1, th + ang["alpha"], events.lower_leg_angle)
    jz = np.where(p1, geo.toe[1] + a * np.cos(beta), events.knee_joint_position[1])
    kx, kz = _rot_v(
        beta - model.stand_lower_leg_angle, (geo.knee[0] - geo.toe[0], geo.knee[1] - geo.toe[1])
    )
    knee_angle = np.where(
        p1, math.pi - ang["alpha"] - ang["gamma"], th + math.pi - events.lower_leg_angle
    )
    knee_rate = np.where(p1, -(ang["dalpha"] + ang["dgamma"]) * ld, thd)
    leg_force = m * (ldd - lv * thd * thd + g * c)
    knee_torque = np.where(p1, leg_force * a * b * np.sin(knee_angle) / lv, 0.0)
    d = thigh - model.stand_thigh_angle
    w = model.waist_share
    _, hz = _rot_v(d, (geo.hip[0] - geo.knee_joint[0], geo.hip[1] - geo.knee_joint[1]))
    _, wz = _rot_v(d + (1 - w) * psi, (geo.waist[0] - geo.hip[0], geo.waist[1] - geo.hip[1]))
    _, cz = _rot_v(d + psi, (geo.chest[0] - geo.waist[0], geo.chest[1] - geo.waist[1]))
    _, headz = _rot_v(d + psi, (geo.head[0] - geo.waist[0], geo.head[1] - geo.waist[1]))
    _, shz = _rot_v(d + psi, (geo.shoulder[0] - geo.waist[0], geo.shoulder[1] - geo.waist[1]))
    return FallSimulation(
        t=t,
        phase=phase,
        angle=th,
        rate=thd,
        length=rho,
        flywheel=psi,
        flywheel_rate=psid,
        thigh_angle=thigh,
        lower_leg_angle=beta,
        torso_pitch=model.torso_stand_pitch + d + psi,
        knee_angle=knee_angle,
        knee_rate=knee_rate,
        knee_x=geo.toe[0] + kx,
        knee_z=geo.toe[1] + kz,
        chest_z=jz + hz + wz + cz,
        head_z=jz + hz + wz + headz - model.head_radius,
        hip_z=jz + hz,
        shoulder_z=jz + hz + wz + shz,
        normal_force=m * (g + zdd),
        flywheel_torque=inertia * (thigh_dd + psidd),
        knee_torque=knee_torque,
        events=events,
        two_phase=two_phase,
    )
