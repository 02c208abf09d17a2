"""Simulation of the reduced fall models: RK4 integration, touchdown events, sampled fall.

The models and their laws (equations of motion, impact maps) are
:mod:`wbcomp.falling.pendulum`; this module integrates them. :func:`simulate` runs phase 1
(the toe pivot) until the knee or the chest touches the ground, applies the knee impact map
and runs phase 2 (the knee pivot) until the chest touches. The loop integrates θ only, with
scalar ``math``, and locates each touchdown inside its step (Illinois regula falsi);
everything else along the fall (kinematics, ground reaction, torques) is computed
afterwards, vectorised (:class:`FallSimulation`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..exceptions import ParameterError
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


class _Integrator:
    """Fixed-step RK4 of the two phases with event localisation (Illinois regula falsi).

    The loop only integrates θ and evaluates the two event functions (knee and chest
    heights) with scalar ``math``; everything else is computed afterwards, vectorised.
    """

    def __init__(
        self, model: FallModel, leg: ViaPointProfile, flywheel: ViaPointProfile, two_phase: bool
    ) -> None:
        self.m = model
        self.leg = leg
        self.fly = flywheel
        self.two_phase = two_phase
        self.phase = 1
        g = model.geometry
        self.toe = g.toe
        self.joint: Point = g.knee_joint  # phase-2 pivot (set at the knee touchdown)
        self.b = model.thigh_length
        self.a = model.lower_leg_length
        self.beta_s = model.stand_lower_leg_angle
        self._kt = (g.knee[0] - g.toe[0], g.knee[1] - g.toe[1])
        self._hj = (g.hip[0] - g.knee_joint[0], g.hip[1] - g.knee_joint[1])
        self._wh = (g.waist[0] - g.hip[0], g.waist[1] - g.hip[1])
        self._cw = (g.chest[0] - g.waist[0], g.chest[1] - g.waist[1])
        self._phi_s = model.stand_thigh_angle

    def inputs(self, t: float) -> tuple[float, float, float, float, float, float]:
        if self.two_phase:
            lv, ld, ldd = self.leg.at(t)
        else:
            lv, ld, ldd = self.leg.start, 0.0, 0.0
        pv, pd, pdd = self.fly.at(t)
        return lv, ld, ldd, pv, pd, pdd

    def accel(self, th: float, thd: float, u: tuple[float, ...]) -> float:
        """θ̈ [rad/s²] of the current phase (:meth:`FallModel.pitch_acceleration`)."""
        lv, ld, ldd, _, _, pdd = u
        if self.phase == 2:
            return self.m.pitch_acceleration(self.b, 0.0, math.sin(th), thd, pdd)
        if ld == 0.0 and ldd == 0.0:
            gdd = 0.0
        else:
            g1, g2 = self.m._gamma_derivatives(lv)
            gdd = g2 * ld * ld + g1 * ldd
        return self.m.pitch_acceleration(lv, ld, math.sin(th), thd, pdd - gdd)

    def step(
        self, th: float, thd: float, h: float, u0: tuple, uh: tuple, u1: tuple
    ) -> tuple[float, float]:
        k1v = self.accel(th, thd, u0)
        k1x = thd
        k2x = thd + 0.5 * h * k1v
        k2v = self.accel(th + 0.5 * h * k1x, k2x, uh)
        k3x = thd + 0.5 * h * k2v
        k3v = self.accel(th + 0.5 * h * k2x, k3x, uh)
        k4x = thd + h * k3v
        k4v = self.accel(th + h * k3x, k4x, u1)
        return (
            th + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x),
            thd + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v),
        )

    def events(self, th: float, u: tuple[float, ...]) -> tuple[float, float]:
        """(knee contact height, or +1 when not tracked; chest height) [m]."""
        lv, psi = u[0], u[3]
        if self.phase == 1:
            beta = th + self.m.alpha(lv)
            jz = self.toe[1] + self.a * math.cos(beta)
            thigh = th - self.m.gamma(lv)
            if self.two_phase:
                d = beta - self.beta_s
                knee = self.toe[1] - self._kt[0] * math.sin(d) + self._kt[1] * math.cos(d)
            else:
                knee = 1.0
        else:
            _jx, jz = self.joint
            thigh = th
            knee = 1.0
        d = thigh - self._phi_s
        w = self.m.waist_share
        z = jz
        for angle, (vx, vz) in ((d, self._hj), (d + (1 - w) * psi, self._wh), (d + psi, self._cw)):
            z += -vx * math.sin(angle) + vz * math.cos(angle)
        return knee, z

    def full_state(self, th: float, thd: float, u: tuple[float, ...]) -> dict[str, float]:
        """Kinematics needed by the impact maps at one state."""
        m = self.m
        lv, ld, _, pv, pd, _ = u
        tx, tz = self.toe
        if self.phase == 1:
            beta = th + m.alpha(lv)
            betad = thd + m._alpha_rate(lv, ld)
            g1, _ = m._gamma_derivatives(lv)
            jx, jz = tx + self.a * math.sin(beta), tz + self.a * math.cos(beta)
            jvx = self.a * betad * math.cos(beta)
            jvz = -self.a * betad * math.sin(beta)
            kx, kz = m.knee_contact(beta)
            kvx, kvz = betad * (kz - tz), -betad * (kx - tx)
            thigh, thigh_d = th - m.gamma(lv), thd - g1 * ld
            rho, rhod = lv, ld
            px, pz = tx, tz
        else:
            jx, jz = self.joint
            jvx = jvz = kvx = kvz = 0.0
            beta = self.contact_beta
            kx, kz = m.knee_contact(beta)
            thigh, thigh_d = th, thd
            rho, rhod = self.b, 0.0
            px, pz = jx, jz
        s, c = math.sin(th), math.cos(th)
        d = thigh - self._phi_s
        cx, cz, cvx, cvz = m._chest(jx, jz, d, pv, jvx, jvz, thigh_d, pd)
        return {
            "beta": beta, "joint_x": jx, "joint_z": jz, "knee_x": kx, "knee_z": kz,
            "knee_vx": kvx, "knee_vz": kvz, "thigh": thigh, "thigh_d": thigh_d, "rho": rho,
            "chest_x": cx, "chest_z": cz, "chest_vx": cvx, "chest_vz": cvz,
            "mass_x": px + rho * s, "mass_z": pz + rho * c,
            "mass_vx": rhod * s + rho * thd * c, "mass_vz": rhod * c - rho * thd * s,
            "pivot_x": px,
        }  # fmt: skip

    contact_beta = math.nan

    def locate(
        self, i: int, t: float, th: float, thd: float, h: float, f0: float, f1: float, u0: tuple
    ) -> float:
        """Step fraction s in (0, h] where event ``i`` crosses zero (Illinois regula falsi)."""
        lo, hi, flo, fhi = 0.0, h, f0, f1
        side = 0
        s = hi
        for _ in range(60):
            s = (lo * fhi - hi * flo) / (fhi - flo)
            us = self.inputs(t + s)
            ths, _ = self.step(th, thd, s, u0, self.inputs(t + 0.5 * s), us)
            fs = self.events(ths, us)[i]
            if abs(fs) < 1e-13 or (hi - lo) < 1e-14:
                break
            if fs > 0.0:
                lo, flo = s, fs
                if side == -1:
                    fhi *= 0.5
                side = -1
            else:
                hi, fhi = s, fs
                if side == 1:
                    flo *= 0.5
                side = 1
        return s


class _Knee(NamedTuple):
    """The knee touchdown (the end of phase 1); see :class:`FallEvents`."""

    time: float = math.nan
    speed: float = 0.0
    impulse: float = 0.0
    force: float = 0.0
    position: Point = (math.nan, math.nan)
    joint_position: Point = (math.nan, math.nan)
    lower_leg_angle: float = math.nan


class _Chest(NamedTuple):
    """The chest touchdown (the end of the fall); see :class:`FallEvents`."""

    time: float = math.nan
    speed: float = 0.0
    effective_mass: float = 0.0
    force: float = 0.0


@dataclass
class _Trace:
    """Samples recorded along the integration: time, phase, θ, θ̇."""

    t: list[float] = field(default_factory=list)
    phase: list[int] = field(default_factory=list)
    angle: list[float] = field(default_factory=list)
    rate: list[float] = field(default_factory=list)

    def record(self, t: float, phase: int, th: float, thd: float) -> None:
        self.t.append(t)
        self.phase.append(phase)
        self.angle.append(th)
        self.rate.append(thd)


def simulate(
    model: FallModel,
    leg: ViaPointProfile,
    flywheel: ViaPointProfile,
    initial_angle: float,
    initial_rate: float,
    *,
    two_phase: bool = True,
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
        two_phase: model the knee touchdown and phase 2 (False: the single model).
        dt: [s] RK4 step.
        horizon: [s] longest simulated time.

    Returns:
        The sampled :class:`FallSimulation`.
    """
    if not (dt > 0.0 and horizon > dt):
        raise ParameterError("dt/horizon", (dt, horizon), "need 0 < dt < horizon")
    integ = _Integrator(model, leg, flywheel, two_phase)
    trace = _Trace()
    knee, chest = _integrate(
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
        model, leg, flywheel, two_phase, np.array(trace.t), np.array(trace.phase, dtype=int),
        np.array(trace.angle), np.array(trace.rate), events,
    )  # fmt: skip


def _integrate(
    integ: _Integrator, trace: _Trace, th: float, thd: float, dt: float, n_steps: int
) -> tuple[_Knee, _Chest]:
    """RK4 steps of ``dt`` until the chest touches down; the knee impact map on the way.

    Returns:
        (knee touchdown, chest touchdown), each all-NaN times if it did not happen.
    """
    knee = _Knee()
    t = 0.0
    u0 = integ.inputs(t)
    ev0 = integ.events(th, u0)
    trace.record(t, integ.phase, th, thd)
    k = 0
    while k < n_steps:
        h = dt
        u1 = integ.inputs(t + h)
        th1, thd1 = integ.step(th, thd, h, u0, integ.inputs(t + 0.5 * h), u1)
        ev1 = integ.events(th1, u1)
        if not ((ev0[0] > 0.0 >= ev1[0]) or (ev0[1] > 0.0 >= ev1[1])):
            t, th, thd, u0, ev0 = t + h, th1, thd1, u1, ev1
            trace.record(t, integ.phase, th, thd)
            k += 1
            continue
        which, s = _earliest_crossing(integ, t, th, thd, h, ev0, ev1, u0)
        us = integ.inputs(t + s)
        th, thd = integ.step(th, thd, s, u0, integ.inputs(t + 0.5 * s), us)
        t, u0 = t + s, us
        trace.record(t, integ.phase, th, thd)
        st = integ.full_state(th, thd, us)
        if which == 1:  # chest touchdown: the fall ends
            return knee, _chest_touchdown(integ.m, t, st)
        knee, th, thd = _knee_touchdown(integ, t, st)
        ev0 = integ.events(th, u0)
        trace.record(t, integ.phase, th, thd)
    return knee, _Chest()


def _earliest_crossing(
    integ: _Integrator,
    t: float,
    th: float,
    thd: float,
    h: float,
    ev0: tuple[float, float],
    ev1: tuple[float, float],
    u0: tuple,
) -> tuple[int, float]:
    """(event index, step fraction [s]) of the first event crossing zero inside this step."""
    which, s = -1, math.inf
    for i in (0, 1):
        if ev0[i] > 0.0 >= ev1[i]:
            si = integ.locate(i, t, th, thd, h, ev0[i], ev1[i], u0)
            if si < s:
                which, s = i, si
    return which, s


def _chest_touchdown(model: FallModel, t: float, st: dict[str, float]) -> _Chest:
    """Speed, effective mass and peak force of the chest touchdown at ``t``."""
    speed = max(-st["chest_vz"], 0.0)
    meff = model.effective_mass(st["rho"], st["chest_x"] - st["pivot_x"])
    return _Chest(t, speed, meff, model.chest_force(speed, meff))


def _knee_touchdown(
    integ: _Integrator, t: float, st: dict[str, float]
) -> tuple[_Knee, float, float]:
    """Apply the knee impact map and switch ``integ`` to phase 2 (the knee pivot).

    Returns:
        (the knee touchdown, θ₂ and θ̇₂ after the impact).
    """
    model = integ.m
    speed = max(-st["knee_vz"], 0.0)
    rate_after, impulse = model.knee_impact(
        (st["mass_x"] - st["joint_x"], st["mass_z"] - st["joint_z"]),
        (st["mass_vx"], st["mass_vz"]),
        st["thigh"],
        st["thigh_d"],
    )
    touchdown = _Knee(
        t,
        speed,
        impulse,
        model.knee_force(impulse, speed),
        (st["knee_x"], st["knee_z"]),
        (st["joint_x"], st["joint_z"]),
        st["beta"],
    )
    integ.contact_beta = st["beta"]
    integ.phase = 2
    integ.joint = (st["joint_x"], st["joint_z"])
    return touchdown, st["thigh"], rate_after


def _rot_v(angle: np.ndarray, v: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    c, s = np.cos(angle), np.sin(angle)
    return v[0] * c + v[1] * s, -v[0] * s + v[1] * c


def _sampled(
    model: FallModel,
    leg: ViaPointProfile,
    flywheel: ViaPointProfile,
    two_phase: bool,
    t: np.ndarray,
    phase: np.ndarray,
    th: np.ndarray,
    thd: np.ndarray,
    events: FallEvents,
) -> FallSimulation:
    """Vectorised kinematics, ground reaction, torques and rates along a simulated fall."""
    m, g, inertia = model.mass, model.gravity, model.inertia
    a, b = model.lower_leg_length, model.thigh_length
    geo = model.geometry
    if two_phase:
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
