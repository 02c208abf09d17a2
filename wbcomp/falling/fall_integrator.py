"""Integration of the reduced fall models: RK4 steps, touchdown events, impact maps.

:func:`integrate` steps θ of the current phase with scalar ``math`` (fixed-step RK4 of
:meth:`~wbcomp.falling.pendulum.FallModel.pitch_acceleration`), locates each touchdown inside
its step (Illinois regula falsi), applies the knee impact map and switches to phase 2, and
stops at the chest touchdown. :func:`wbcomp.falling.fall_simulation.simulate` samples the
result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

from .pendulum import FallModel, Point
from .profiles import ViaPointProfile

__all__ = ["ChestTouchdown", "FallIntegrator", "KneeTouchdown", "Trace", "integrate"]


class FallIntegrator:
    """Fixed-step RK4 of the two phases with event localisation (Illinois regula falsi).

    The loop only integrates θ and evaluates the two event functions (knee and chest
    heights) with scalar ``math``; everything else is computed afterwards, vectorised.
    """

    def __init__(
        self,
        model: FallModel,
        leg: ViaPointProfile,
        flywheel: ViaPointProfile,
        two_phase: bool,
        telescopic: bool | None = None,
    ) -> None:
        self.m = model
        self.leg = leg
        self.fly = flywheel
        self.two_phase = two_phase
        # the leg follows its profile (TIPF); None: with the knee phase only
        self.telescopic = two_phase if telescopic is None else telescopic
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
        """(l, l̇, l̈, ψ, ψ̇, ψ̈) at ``t`` [s] (l held at its start unless telescopic)."""
        if self.telescopic:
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
        """One RK4 step of length ``h`` [s] from (θ, θ̇), inputs at its start, middle, end."""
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


class KneeTouchdown(NamedTuple):
    """The knee touchdown (the end of phase 1); see :class:`FallEvents`."""

    time: float = math.nan
    speed: float = 0.0
    impulse: float = 0.0
    force: float = 0.0
    position: Point = (math.nan, math.nan)
    joint_position: Point = (math.nan, math.nan)
    lower_leg_angle: float = math.nan


class ChestTouchdown(NamedTuple):
    """The chest touchdown (the end of the fall); see :class:`FallEvents`."""

    time: float = math.nan
    speed: float = 0.0
    effective_mass: float = 0.0
    force: float = 0.0


@dataclass
class Trace:
    """Samples recorded along the integration: time, phase, θ, θ̇."""

    t: list[float] = field(default_factory=list)
    phase: list[int] = field(default_factory=list)
    angle: list[float] = field(default_factory=list)
    rate: list[float] = field(default_factory=list)

    def record(self, t: float, phase: int, th: float, thd: float) -> None:
        """Append one sample."""
        self.t.append(t)
        self.phase.append(phase)
        self.angle.append(th)
        self.rate.append(thd)


def integrate(
    integ: FallIntegrator, trace: Trace, th: float, thd: float, dt: float, n_steps: int
) -> tuple[KneeTouchdown, ChestTouchdown]:
    """RK4 steps of ``dt`` until the chest touches down; the knee impact map on the way.

    Returns:
        (knee touchdown, chest touchdown), each all-NaN times if it did not happen.
    """
    knee = KneeTouchdown()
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
    return knee, ChestTouchdown()


def _earliest_crossing(
    integ: FallIntegrator,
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


def _chest_touchdown(model: FallModel, t: float, st: dict[str, float]) -> ChestTouchdown:
    """Speed, effective mass and peak force of the chest touchdown at ``t``."""
    speed = max(-st["chest_vz"], 0.0)
    meff = model.effective_mass(st["rho"], st["chest_x"] - st["pivot_x"])
    return ChestTouchdown(t, speed, meff, model.chest_force(speed, meff))


def _knee_touchdown(
    integ: FallIntegrator, t: float, st: dict[str, float]
) -> tuple[KneeTouchdown, float, float]:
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
    touchdown = KneeTouchdown(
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
