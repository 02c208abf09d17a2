"""Ankle compliance of both feet: Eqs. (18)-(21) on the compliance core (paper Sec. III-A).

Per foot, three viscoelastic axes (Fig. 4): the sole height p_z driven by the vertical
force f_z, the roll angle θ_r driven by the roll torque τ_r and the pitch angle θ_p driven
by the pitch torque τ_p. The six axes run in **one** vectorised
:class:`~wbcomp.control.ComplianceController` (order ``[l_z, l_roll, l_pitch, r_z, r_roll,
r_pitch]``), with the Table I presets ``ankle_z`` (R = 500) and ``ankle_roll`` /
``ankle_pitch`` (R = 20), their clamps (±0.02 m, ±5°) and the controller's forward-difference
limiting filters for ḟ, ḟ^d, τ̇, τ̇^d::

    Δp̈ = -κ1 (f - f^d) - κ2 (ḟ - ḟ^d) - κ3 Δp - κ4 Δṗ       (Eq. (18), per axis)
    Δṗ += T Δp̈ ;  Δp += T Δṗ                                 (Eq. (20))

The desired roll/pitch torques are the pattern's plus the posture feedback Δτ^d split
between the feet in proportion to the *measured* vertical forces (Eq. (19),
:func:`~wbcomp.walking.posture.distribute_torque`). The offsets are applied to the planned
sole poses by :func:`~wbcomp.ik.offset_sole_pose` (Eq. (21)).

**Signs** (see :mod:`wbcomp.control.compliance`): f is the wrench of the ground *on the
foot*, which is what the ankle F/T sensor reports (the wrench the foot exerts on the robot
above it, the foot being massless), expressed in the sole frame about the sensor point, the
same point and frame as the pattern's desired torques (:mod:`wbcomp.walking.wrench`). An
excess of vertical force raises the foot (Δz > 0); an excess of pitch torque (τ_p - τ_p^d >
0, CoP behind the desired one) pitches the toes down (Δθ_p > 0); likewise for roll.

**Desired force when the robot is not where the pattern thinks** (``desired_force``). With
``"pattern"`` the desired f_z and torques are the pattern's, as in the paper. With
``"measured_total"`` (default) the pattern's *distribution* is kept but scaled to the
measured total vertical force: f_z,i^d = α_i Σ f_z and τ_i^d scaled alike (same desired
CoPs). Walking, the two differ by the error in m(g + z̈_c) only; but a hoisted robot
(Fig. 7(a)) has no ground force, and with the pattern's m g / 2 per foot the offsets would
sit on their -0.02 m clamp instead of returning to zero when the robot is lifted. With the
scaled reference, a foot touching an obstacle first takes the whole load while wanting half
of it: it yields (Δz > 0) and the other foot reaches down (Δz < 0), as in Fig. 7(a)-2/3.

**Force-rate term** (κ2 (ḟ - ḟ^d) of Eq. (18)). ḟ and ḟ^d are forward differences through
the axes' :class:`~wbcomp.control.ForwardDifference` limiting filters, as in the paper. The
Table I gains were designed on soft models (k2 = 500 N/m or N·m/rad); against the stiff
sole contact of the simulator (about 1e6 N/m per foot) the term closes a loop of gain
T |κ2| K ≈ 100 per 4 ms tick, which no first-order filter above ~0.3 Hz tames: the feet
chatter at 125 Hz. Low-passing it further makes ḟ a slow memory of past load changes
(a 12 mm offset swing after a lift-off). What works is a *deadband and clamp on the rate
error*: e_ḟ ← sign(e) min(max(|e| - D, 0), L). Normal loading (weight transfer ~3e3 N/s,
body sway of a few N·m/s) stays inside the deadband, so the loop is the (stable) κ1/κ3/κ4
one; an impact (a foot hitting an obstacle: ~1 kN in one tick, filtered ≥ 2e5 N/s) passes
and makes the foot yield at once. With the clamp L the residual limit cycle has a rate
amplitude ≈ 0.36 · (T |κ2| K / 2) · L, kept below D by the defaults (z: D = 1.5e5 N/s,
L = 1e3 N/s; roll/pitch: D = 2e3 N·m/s, L = 100 N·m/s). ``rate_deadband: 0`` and
``rate_error_limit: .inf`` give the plain Eq. (18).

**Force-rate lead** (``rate_lead_time`` t). Inside the deadband the z axis of Eq. (18) is a
spring-mass loop through the sole's contact stiffness K: ``Δp̈ + κ4 Δṗ + (κ3 + |κ1| K) Δp``
driven by the force error, 10 Hz with a damping ratio of 0.065 on BHR-6P's nominal sole
(K ≈ 1e6 N/m) and 13 Hz, 0.05 on a sole 1.6 times as stiff; the servo's lag and one or two
periods of latency then make it oscillate (the robustness study's stiff-sole plants,
``docs/walking.md``). The rate error also enters in full, scaled to give the term
``κ1 t (ḟ - ḟ^d)``, i.e. the force error led by t: through the contact it damps the loop by
|κ1| t K, which grows with K as the loop's stiffness term does (ζ ≈ 0.4 at K ≈ 1e6 N/m
with t = 10 ms). Its gain is t κ1/κ2 of the printed κ2 term's (1/750 on z, 1/1500 on roll
and pitch), so the chatter that the printed term causes on a stiff sole stays away
(``rate_lead_time: 0``, the default: off; ``docs/walking.md`` has what it gains across the
plant ensemble and why it stays off).

**Leg-length difference** (``tilt_guard``). With both feet on the ground, a difference s =
Δp_z,l - Δp_z,r of the z offsets does not move the feet: it tilts the whole robot by about
s / w (w the feet's lateral distance) towards the retracted foot, which moves the CoM, by
h s / w at CoM height h, over that foot and loads it by F h s / w² more (F the total
vertical force). The z axes answer an excess load by retracting the foot further: for
Eq. (18)'s static compliance -κ1/κ3 (2.1e-4 m/N with the Table I z axis) the loop gain
2 (-κ1/κ3) F h / w² is about 6 for BHR-6P and 12 for Talos, so the split is held only
while the posture feedback keeps the torso upright; once it saturates, the offsets run to
their clamps and the robot falls onto the retracted foot. The guard removes that positive
feedback: while both feet carry more than ``damping_min_force``, a tick of Eq. (18) that
would grow s in the sense of the measured torso roll keeps the mean of the two z offsets
(and of their rates) and holds s.

**Sole capacity** (``cop_margin``). Eq. (18)'s roll and pitch axes, with the foot damping,
turn a loaded sole until its measured torque is the desired one. A desired torque beyond
f_z times the distance from the torque reference point to a sole edge cannot be carried
flat: the sole turns onto that edge and keeps turning, the robot leans with it, and the
posture feedback, seeing the larger tilt, asks for more. On Talos (sole edges 0.069 m to
the side of its ankle, 90 kg) the posture feedback's Δτ^d alone asks for 6-7 cm of lateral
shift in single support on ``walk_rough``, and the stance sole stands on its outer edge
for 0.8 s at a time while the torso rolls to 6°. The desired CoP of each foot is therefore
kept inside its sole rectangle less ``cop_margin`` (``sole_bounds`` given), the torques
about a reference point above the sole being taken as f_z times the CoP's lever (the
shear's moment about the reference height neglected).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Annotated, Literal

import numpy as np

from ..config import ConfigBase, NonNegative, Positive, fail
from ..control import (
    PRESETS,
    ComplianceAxisConfig,
    ComplianceController,
    ForwardDifference,
)
from ..exceptions import ParameterError
from ._kernels import foot_damping_step
from .config import mass_ratio
from .posture import left_share

__all__ = ["AXES", "AnkleCompliance", "AnkleComplianceConfig", "AnkleOutput", "default_axes"]

#: Axis names of one foot, in the order of every per-foot (.., 3) array here.
AXES = ("z", "roll", "pitch")


def default_axes() -> dict[str, ComplianceAxisConfig]:
    """The Table I axes (``ankle_z``, ``ankle_roll``, ``ankle_pitch``) used by default.

    LQR weights, design models and clamps are the presets'. Only the z axis' force-rate
    filter differs: its sample rate limit and derivative clamp are raised to 1e6 N/s so
    that impacts (a foot hitting an obstacle changes f_z by ~1 kN in one 4 ms tick) reach
    the rate-error deadband of :class:`AnkleComplianceConfig` instead of being clipped.
    """
    z = PRESETS["ankle_z"]
    z = dataclasses.replace(
        z,
        derivative=dataclasses.replace(z.derivative, rate_limit=1e6, derivative_limit=1e6),
    )
    return {"z": z, "roll": PRESETS["ankle_roll"], "pitch": PRESETS["ankle_pitch"]}


@dataclass(frozen=True)
class AnkleComplianceConfig(ConfigBase):
    """Configuration of the ankle compliance of both feet.

    Attributes:
        enabled: Run the compliance (``False``: offsets stay zero; the ablation switch).
        z: Vertical axis, force f_z [N] -> sole height Δp_z [m] (preset ``ankle_z``: Q and
            R = 500 from Table I, the paper; the design model k1 = 1500, k2 = 750 N/m,
            b = 300 N·s/m, wbcomp's estimate; the ±0.02 m clamp from the public BHR code
            base; see :func:`default_axes`).
        roll: Roll axis, torque τ_r [N·m] -> Δθ_r [rad] (preset ``ankle_roll``: R = 20 from
            Table I; the model k1 = 1000, k2 = 500 N·m/rad, b = 100 N·m·s/rad and the ±5°
            clamp from the public BHR code base).
        pitch: Pitch axis, torque τ_p [N·m] -> Δθ_p [rad] (preset ``ankle_pitch``: as roll).
        rate_deadband: Deadband of the force-rate error ḟ - ḟ^d per axis ``[z, roll,
            pitch]`` [N/s, N·m/s, N·m/s] (see the module docstring, *force-rate term*;
            wbcomp's estimate).
        rate_error_limit: Clamp of the force-rate error after the deadband, per axis
            [N/s, N·m/s, N·m/s] (wbcomp's estimate; ``inf`` in code: none).
        rate_lead_time: [s] per axis ``[z, roll, pitch]``: the force-rate error also
            enters Eq. (18) in full, scaled so that its term is ``κ1 t (ḟ - ḟ^d)`` beside
            ``κ1 (f - f^d)`` (see the module docstring, *force-rate lead*). 0 (the default):
            the deadband and clamp alone; 0.01 is the measured setting (wbcomp's estimate).
        desired_force: ``"measured_total"`` (not in the paper, wbcomp's addition) or
            ``"pattern"`` (the paper's; see the module docstring).
        min_total_force: [N] below this total measured vertical force the Eq. (19) split
            is half-half, and the ``measured_total`` reference is zero (wbcomp's estimate).
        landed_force_limit: [N] a foot that touched the ground before its planned
            touch-down has its desired f_z follow its measured one only up to this value.
            Above it the z axis of Eq. (18) sees the excess, so the impact of a swing foot
            on an unknown obstacle is absorbed (the foot yields) instead of being treated
            as load it should carry (wbcomp's estimate).
        landed_height_limit: [m] while a foot is landed early (it touched unknown
            terrain before its planned touch-down), the z offsets of both feet are kept
            within ±this (``None``: the ±0.02 m clamp alone). The foot is already held at
            the height it touched (:class:`~wbcomp.walking.landing.LandingAdapter`); a
            yield on top of that only lifts it off the obstacle: the 1-2 kN of a swing
            foot meeting a 2.5 cm box at 0.27 m/s give Eq. (18)'s z axes a velocity that
            carries the offsets to ±15 mm after the impact is over, the landed foot
            hovers above the box for 0.3 s and meets it a second time when its planned
            double support begins (wbcomp's estimate, from the built-in plant's
            robustness study). Off (``None``) by default, with
            ``landing.touch_height: commanded`` and ``com_height: off``: together they
            fail MuJoCo's nominal ``walk_uneven`` (``docs/studies.md``).
        damping: [N·m·s/rad] foot damping control on roll and pitch (Kajita et al.,
            the paper's ref. [4]), in parallel with Eq. (18): a loaded foot turns at
            ``Δθ̇ = (τ - τ^d) / damping`` on top of its Eq. (18) offset, so that a sole
            resting on an edge or a corner rotates until its centre of pressure is where
            it is wanted (``None``: off, Eq. (18) alone). Eq. (18) with the Table I gains
            is stiff at rest: its static compliance ``-κ1/κ3`` is 1.75e-4 rad/(N·m), so the
            torque a sole can produce on an edge (~65 N·m) turns it by 0.65°, while a sole
            bridging from a 2.5 cm box edge to the ground needs 5-8°. Not in the paper
            (wbcomp's estimate). The damping state and the sum with the Eq. (18) offset
            are clamped to the roll/pitch limits (anti-windup in the saturated direction);
            a foot whose F/T sample is rejected (non-finite) only leaks. The sampled loop
            on a flat foot is stable for ``T k_rot / damping`` well below 2 (k_rot, the
            sole's rotational contact stiffness, is about 6e3 N·m/rad for BHR-6P:
            damping above ~15). The default 200 turns a sole whose heel lands on a box's
            far edge onto the ground in time to take its CoP forward: on the robustness
            study's 4 cm cells it holds more than 400 does, on both plants and on its
            held-out positions (``docs/walking.md``); a slower foot lets the robot pitch
            over the edge instead. The price is a faster loop on stiff soles: the
            study's stiffest built-in plant draws oscillate more while standing. Given for
            a robot of ``reference_mass`` and applied scaled by m / ``reference_mass``
            (:meth:`for_mass`).
        damping_leak_time: [s] time constant with which that extra rotation returns to
            zero (always, and alone on an unloaded foot; wbcomp's estimate).
        damping_min_force: [N] measured f_z above which a foot counts as loaded for it
            (wbcomp's estimate).
        dcm_cop_gain: ``(along, across)`` [-] the desired centre of pressure of the feet is
            moved by this gain times the estimated DCM error ξ - ξ^d (in the heading frame:
            along the walking direction, and to its left), as the torque ``Δτ = (F Δc_y,
            -F Δc_x)`` (F the total measured vertical force) added to the posture
            feedback's Δτ^d before the Eq. (19) split. With the pattern's torques alone
            the ankle wants the pattern's CoP whatever the DCM does: when the DCM falls
            behind its reference (a sole landed with its toes on an obstacle edge), the
            CoP the recovery needs reads as a torque error that turns the ankle back
            towards the plan. Gain 1 is the neutral capture-point law: with the CoP moved
            by the DCM error, ξ̇ - ξ̇^d = ω (ξ - ξ^d - Δc) = 0. ``(0, 0)``: off, the
            paper's desired torques. Across the heading it is off by default: the lateral
            DCM estimate carries the stance-foot slip on an edge. Not in the paper
            (wbcomp's estimate).
        dcm_cop_limit: [m] clamp of each component of that CoP shift Δc (0.1 m: inside the
            0.135 m from the sole centre to its heel and toe edges; wbcomp's estimate).
        tilt_guard: While both feet are loaded, the difference of the two z offsets
            Δp_z,l - Δp_z,r is not let grow in the sense that tilts the torso further
            the way it already leans (``False``: Eq. (18) alone; see the module
            docstring, *leg-length difference*). Not in the paper (wbcomp's choice).
        cop_margin: [m] each foot's desired torques (the pattern's, the Eq. (19) share and
            the DCM torque) are clamped so that the centre of pressure they ask for,
            ``(-τ_p, τ_r) / f_z`` at the measured f_z, stays at least this far inside the
            sole rectangle (the ``sole_bounds`` the ankle is built with; ``None``: no
            clamp). See the module docstring, *sole capacity*. 0.02 m, the walking
            metrics' ZMP margin (not in the paper; wbcomp's choice).
        reference_mass: [kg] mass of the robot that ``damping`` is given for (BHR-6P's
            50 kg). The walking controller applies it scaled by m / ``reference_mass``
            (m: ``walking.mass``; :meth:`for_mass`): a CoP error then turns a sole at the
            same rate on every robot, the torque error growing with the load (wbcomp's
            choice).

    The printed Eq. (18) alone (no rate deadband, pattern f^d, no damping, no CoP term) is
    the walking controller's ``preset: paper`` (:mod:`~wbcomp.walking.paper_preset`).

    YAML (``ankle_compliance:`` in the walking controller's configuration; an axis mapping
    changes fields of the default axis, its ``derivative`` mapping fields of the default
    filter)::

        ankle_compliance: {z: {R: 300}, desired_force: pattern, rate_deadband: [0, 0, 0]}
        ankle_compliance: off
    """

    enabled: bool = True
    z: ComplianceAxisConfig = field(default_factory=lambda: default_axes()["z"])
    roll: ComplianceAxisConfig = field(default_factory=lambda: default_axes()["roll"])
    pitch: ComplianceAxisConfig = field(default_factory=lambda: default_axes()["pitch"])
    rate_deadband: tuple[float, float, float] = (1.5e5, 2000.0, 2000.0)
    rate_error_limit: tuple[float, float, float] = (1000.0, 100.0, 100.0)
    rate_lead_time: tuple[float, float, float] = (0.0, 0.0, 0.0)
    desired_force: Literal["measured_total", "pattern"] = "measured_total"
    min_total_force: Annotated[float, Positive] = 10.0
    landed_force_limit: Annotated[float, Positive] = 100.0
    landed_height_limit: Annotated[float, Positive] | None = None
    damping: Annotated[float, Positive] | None = 200.0
    damping_leak_time: Annotated[float, Positive] = 1.0
    damping_min_force: Annotated[float, Positive] = 100.0
    dcm_cop_gain: tuple[float, float] = (1.0, 0.0)
    dcm_cop_limit: Annotated[float, Positive] = 0.1
    cop_margin: Annotated[float, NonNegative] | None = 0.02
    tilt_guard: bool = True
    reference_mass: Annotated[float, Positive] = 50.0

    def _validate(self, path: str) -> None:
        for name in ("rate_deadband", "rate_error_limit", "rate_lead_time", "dcm_cop_gain"):
            if any(not v >= 0.0 for v in getattr(self, name)):
                fail(f"{path}.{name}" if path else name, "expected numbers >= 0")

    def for_mass(self, mass: float) -> AnkleComplianceConfig:
        """This configuration with ``damping`` scaled to a robot of ``mass`` [kg].

        Returns:
            A copy with ``damping`` multiplied by ``mass / reference_mass`` and
            ``reference_mass = mass`` (the same law again).

        Raises:
            ConfigError: ``mass`` is not a finite number > 0.
        """
        s = mass_ratio(mass, self.reference_mass)
        damping = None if self.damping is None else self.damping * s
        return dataclasses.replace(self, damping=damping, reference_mass=float(mass))

    def axes(self) -> list[ComplianceAxisConfig]:
        """The six axis configurations, order ``[l_z, l_roll, l_pitch, r_z, r_roll, r_pitch]``."""
        return [self.z, self.roll, self.pitch] * 2


@dataclass(eq=False)
class AnkleOutput:
    """Result of one ankle-compliance tick (buffers overwritten by the next tick).

    Attributes:
        offset: ``[Δp_z, Δθ_r, Δθ_p]`` per foot (2, 3) [m, rad, rad]: Eq. (20), plus the
            foot damping term on roll/pitch when ``damping`` is set (the sum clamped).
        desired: Desired ``[f_z, τ_r, τ_p]`` per foot after Eq. (19) (2, 3) [N, N·m, N·m].
        delta_tau: Eq. (19) share of the posture torque (and of the DCM torque, see
            ``dcm_cop_gain``) per foot (2, 2) [N·m].
        dcm_torque: The DCM torque ``[Δτ_r, Δτ_p]`` before the split (2,) [N·m] (``dcm_cop_gain``).
        rate_error: Force-rate error fed to Eq. (18) after the deadband and clamp, per
            foot (2, 3) [N/s, N·m/s, N·m/s].
    """

    offset: np.ndarray
    desired: np.ndarray
    delta_tau: np.ndarray
    rate_error: np.ndarray
    dcm_torque: np.ndarray = field(default_factory=lambda: np.zeros(2))


class AnkleCompliance:
    """Eqs. (18)-(20) for both ankles, six axes in one vectorised compliance controller.

    With ``config.damping`` set (the default), the foot damping control of the paper's
    ref. [4] is added on roll and pitch of the loaded feet (see
    :class:`AnkleComplianceConfig`); ``controller`` then holds the Eq. (18) part only and
    :attr:`output` the sum.

    Args:
        config: Axes, force-rate filtering, reference policy and Eq. (19) threshold.
        dt: Control period T [s].
        sole_bounds: ``(x_min, x_max, y_min, y_max)`` of each sole rectangle (2, 4) [m],
            left then right, in the sole frame about the torque reference point, for
            ``cop_margin`` (``None``: no clamp).

    Example::

        ankle = AnkleCompliance(AnkleComplianceConfig(), dt=0.004)
        out = ankle.update(measured, pattern_fz, pattern_torque, delta_tau)
        T_lsole = offset_sole_pose(T_lsole_des, out.offset[0, 1], out.offset[0, 2],
                                   out.offset[0, 0])
    """

    def __init__(
        self,
        config: AnkleComplianceConfig | None = None,
        dt: float = 0.004,
        sole_bounds: np.ndarray | None = None,
    ) -> None:
        self.config = config if config is not None else AnkleComplianceConfig()
        c = self.config
        self._cop_box = self._cop_bounds(sole_bounds)
        axes = c.axes()
        names = [f"{side}_{axis}" for side in ("left", "right") for axis in AXES]
        #: The six-axis compliance controller (order ``[l_z, l_roll, l_pitch, r_z, ...]``).
        self.controller = ComplianceController.from_axes(axes, dt, names=names)
        self.dt = float(dt)
        filters = [a.derivative for a in axes]
        # one filter over 12 channels: measured [f_z, τ_r, τ_p] x 2, then desired x 2
        self._rates = ForwardDifference.from_configs(filters * 2, self.dt)
        self._deadband = np.array(c.rate_deadband * 2)
        self._rate_limit = np.array(c.rate_error_limit * 2)
        kappa = self.controller.kappa  # the rate error scaled by t κ1/κ2: κ2 e' = t κ1 e
        self._lead = np.array(c.rate_lead_time * 2) * np.abs(kappa[:, 0] / kappa[:, 1])
        self._lead_on = bool(np.any(self._lead != 0.0))
        self._measured = np.zeros((2, 3))
        self._feed = np.zeros((2, 3))
        self._feed6 = self._feed.reshape(6)  # views: per-foot buffers as the 6 axes
        self._dp = np.zeros(6)
        self._damp = np.zeros((2, 2))
        self._damp_gain = 0.0 if c.damping is None else self.dt / c.damping
        self._damp_leak = math.exp(-self.dt / c.damping_leak_time)
        self._limits2 = np.array([axes[1].dp_limit, axes[2].dp_limit])
        self._z_clamp = float(axes[0].dp_limit)
        self._z_bounded = False
        self._desired = np.zeros((2, 3))
        self._desired6 = self._desired.reshape(6)
        self._share = np.zeros((2, 2))
        self._err = np.zeros(6)
        self._f_dot = np.zeros(6)
        self._dcm_tau = np.zeros(2)
        self.output = AnkleOutput(
            self._dp.reshape(2, 3),
            self._desired,
            self._share,
            self._err.reshape(2, 3),
            self._dcm_tau,
        )

    @property
    def offset(self) -> np.ndarray:
        """Current offsets ``[Δp_z, Δθ_r, Δθ_p]`` per foot (2, 3) (a copy)."""
        return self._dp.reshape(2, 3).copy()

    @property
    def limits(self) -> np.ndarray:
        """Offset clamps per axis ``[z, roll, pitch]`` (3,) [m, rad, rad]."""
        return self.controller.dp_limit[:3].copy()

    @property
    def measured(self) -> np.ndarray:
        """The (filtered) measured ``[f_z, τ_r, τ_p]`` per foot fed to Eq. (18) (2, 3)."""
        return self._measured

    def reset(self) -> None:
        """Zero the offsets and forget the filters."""
        self.controller.reset()
        self._rates.reset()
        self._bound_landed(None)
        bufs = (self._dp, self._damp, self._desired, self._share, self._measured, self._err)
        for buf in (*bufs, self._dcm_tau):
            buf.fill(0.0)

    def update(
        self,
        measured: np.ndarray,
        pattern_fz: np.ndarray,
        pattern_torque: np.ndarray,
        delta_tau: np.ndarray | None = None,
        landed: np.ndarray | None = None,
        dcm_error: np.ndarray | None = None,
        tilt: np.ndarray | None = None,
    ) -> AnkleOutput:
        """One control tick.

        Args:
            measured: Measured ``[f_z, τ_r, τ_p]`` per foot, (2, 3) [N, N·m, N·m]: ground
                wrench on the foot, sole frame, about the torque reference point.
            pattern_fz: The pattern's desired vertical force per foot (2,) [N].
            pattern_torque: The pattern's desired ``[τ_r, τ_p]`` per foot (2, 2) [N·m],
                about the same reference point.
            delta_tau: Posture-feedback modification ``[Δτ_r^d, Δτ_p^d]`` (2,) [N·m]
                (``None``: zero), split by Eq. (19).
            landed: Feet (2,) bool that touched the ground before their planned
                touch-down (:class:`~wbcomp.walking.landing.LandingAdapter`): until then
                their desired f_z is their measured one (they are treated as landed: not
                pushed away for carrying load the pattern gives the other foot) and the
                other foot's desired f_z is reduced by the same amount.
            dcm_error: Estimated DCM error ξ - ξ^d ``[along, across]`` the heading (2,) [m]
                (``None``: no DCM torque, e.g. while the robot is hoisted); see
                ``dcm_cop_gain``. A non-finite component counts as zero.
            tilt: Measured torso ``[roll, pitch]`` in the heading frame (2,) [rad] for
                ``tilt_guard`` (``None``: no guard).

        Returns:
            Offsets, desired wrench, Eq. (19) shares and the force-rate error (buffers
            reused every tick).

        Raises:
            ParameterError: Wrong input shapes.
        """
        m = np.asarray(measured, dtype=float)
        if m.shape != (2, 3):
            raise ParameterError("measured", m.shape, "must have shape (2, 3)")
        self._hold_wrench(m)
        fz = self._measured[:, 0]
        total = max(float(fz[0]), 0.0) + max(float(fz[1]), 0.0)  # measured total f_z [N]
        self._desired_wrench(pattern_fz, pattern_torque, landed, total)
        self._split_torque(self._posture_torque(delta_tau, dcm_error, total))
        self._clamp_cop()
        if not self.config.enabled:
            return self.output
        rate_des = self._rate_error()
        self._bound_landed(landed)
        s_prev = float(self._dp[0] - self._dp[3])
        self.controller.step(self._feed6, self._desired6, self._f_dot, rate_des, out=self._dp)
        if tilt is not None and self.config.tilt_guard:
            self._guard_tilt(s_prev, float(tilt[0]))
        if self.config.damping is not None:
            self._damping(m)
        return self.output

    def _bound_landed(self, landed: np.ndarray | None) -> None:
        """The z offsets' bounds: ``±landed_height_limit`` while a foot is landed early."""
        y = self.config.landed_height_limit
        early = y is not None and landed is not None and bool(landed[0] or landed[1])
        if early == self._z_bounded:
            return
        self._z_bounded = early
        z = min(y, self._z_clamp) if early and y is not None else self._z_clamp
        lo, up = self.controller.bounds
        lo[0::3], up[0::3] = -z, z
        self.controller.set_dp_bounds(lo, up)

    def _guard_tilt(self, s_prev: float, roll: float) -> None:
        """``tilt_guard``: hold s = Δp_z,l - Δp_z,r if it grew towards the torso's lean.

        ``s_prev`` is last tick's s [m], ``roll`` the torso roll [rad] (> 0: leaning to
        the right, where the right foot is). A retracted left foot (s > 0) leans the robot
        to the left, so s growing while ``roll < 0`` (or falling while ``roll > 0``) is
        held. Only while both feet are loaded (``damping_min_force``).
        """
        fz = self._measured[:, 0]
        if not (math.isfinite(roll) and min(fz[0], fz[1]) > self.config.damping_min_force):
            return
        dp = self._dp
        if (float(dp[0] - dp[3]) - s_prev) * roll >= 0.0:
            return
        mean = 0.5 * float(dp[0] + dp[3])
        dp[0], dp[3] = mean + 0.5 * s_prev, mean - 0.5 * s_prev
        rate = self.controller.dp_dot
        rate[0] = rate[3] = 0.5 * float(rate[0] + rate[3])
        self.controller.set_state(dp, rate)  # before the damping adds to roll/pitch

    def _hold_wrench(self, m: np.ndarray) -> None:
        """The measured wrench as the input of Eq. (18), the last finite one held.

        A rejected (non-finite) sample is passed on as NaN so that the compliance
        controller holds its input and counts it.
        """
        ok = np.isfinite(m)
        np.copyto(self._measured, m, where=ok)
        np.copyto(self._feed, m)

    def _desired_wrench(
        self,
        pattern_fz: np.ndarray,
        pattern_torque: np.ndarray,
        landed: np.ndarray | None,
        total: float,
    ) -> None:
        """The pattern's desired ``[f_z, τ_r, τ_p]``, scaled (``desired_force``), landed feet.

        ``total`` is the measured total vertical force [N].
        """
        des, filt, cfg = self._desired, self._measured, self.config
        des[:, 0] = pattern_fz
        des[:, 1:] = pattern_torque
        if cfg.desired_force == "measured_total":
            planned = float(des[0, 0] + des[1, 0])
            scale = total / planned if total >= cfg.min_total_force and planned > 1e-9 else 0.0
            des *= scale
        if landed is not None and (landed[0] or landed[1]):
            fz_landed = np.where(
                landed, np.minimum(np.maximum(filt[:, 0], 0.0), cfg.landed_force_limit), 0.0
            )
            rest = float(des[~landed, 0].sum())
            if rest > 1e-9:
                des[~landed, 0] *= max(rest - float(fz_landed.sum()), 0.0) / rest
            des[landed, 0] = fz_landed[landed]

    def _posture_torque(
        self, delta_tau: np.ndarray | None, dcm_error: np.ndarray | None, total: float
    ) -> np.ndarray | None:
        """Δτ^d to split by Eq. (19): the posture's plus the DCM torque (``dcm_cop_gain``).

        The desired CoP is moved by gain x DCM error (each axis clamped, a non-finite one
        zero): ``Δτ = (F Δc_y, -F Δc_x)`` with F = ``total`` [N].
        """
        cfg, dcm_tau = self.config, self._dcm_tau
        if dcm_error is None or cfg.dcm_cop_gain == (0.0, 0.0):
            dcm_tau.fill(0.0)
            return delta_tau
        lim = cfg.dcm_cop_limit
        cx, cy = (
            min(max(g * float(e), -lim), lim) if math.isfinite(e) else 0.0
            for g, e in zip(cfg.dcm_cop_gain, dcm_error, strict=True)
        )
        dcm_tau[0], dcm_tau[1] = total * cy, -total * cx
        if delta_tau is None:
            return dcm_tau
        return np.asarray(delta_tau, dtype=float) + dcm_tau

    def _split_torque(self, delta_tau: np.ndarray | None) -> None:
        """Eq. (19): Δτ^d shared by the feet in proportion to their measured f_z."""
        share, des = self._share, self._desired
        if delta_tau is None:
            share.fill(0.0)
            return
        fz = self._measured[:, 0]
        left = left_share(float(fz[0]), float(fz[1]), self.config.min_total_force)
        d = np.asarray(delta_tau, dtype=float)
        share[0] = left * d
        share[1] = d - share[0]
        des[:, 1:] += share

    def _cop_bounds(self, sole_bounds: np.ndarray | None) -> np.ndarray | None:
        """``[[x_lo, x_hi, y_lo, y_hi]] x 2`` the desired CoP is kept in [m], or None."""
        margin = self.config.cop_margin
        if sole_bounds is None or margin is None:
            return None
        b = np.array(sole_bounds, dtype=float)
        if b.shape != (2, 4) or not np.all(np.isfinite(b)):
            raise ParameterError("sole_bounds", sole_bounds, "must be a finite (2, 4) array")
        b += np.array([margin, -margin, margin, -margin])
        if np.any(b[:, 0] > b[:, 1]) or np.any(b[:, 2] > b[:, 3]):
            raise ParameterError("cop_margin", margin, "leaves no sole area inside the margin")
        return b

    def _clamp_cop(self) -> None:
        """``cop_margin``: each foot's desired [τ_r, τ_p] inside its sole, at the measured f_z.

        τ_r = f_z c_y and τ_p = -f_z c_x for a CoP c about the torque reference point.
        """
        box = self._cop_box
        if box is None:
            return
        des, fz = self._desired, self._measured[:, 0]
        for i in range(2):
            f = max(float(fz[i]), 0.0)
            x_lo, x_hi, y_lo, y_hi = box[i].tolist()
            des[i, 1] = min(max(float(des[i, 1]), f * y_lo), f * y_hi)
            des[i, 2] = min(max(float(des[i, 2]), -f * x_hi), -f * x_lo)

    def _rate_error(self) -> np.ndarray:
        """ḟ - ḟ^d by the limiting filters, the deadband and clamp, plus its lead part.

        Writes the error to ``_err`` and the ḟ fed to Eq. (18) (ḟ^d + error) to ``_f_dot``.
        """
        rates = self._rates.update(np.concatenate((self._feed6, self._desired6)))
        rate_des = rates[6:]
        e = rates[:6] - rate_des
        self._err[:] = np.copysign(
            np.minimum(np.maximum(np.abs(e) - self._deadband, 0.0), self._rate_limit), e
        )
        if self._lead_on:
            self._err += self._lead * e
        self._f_dot[:] = rate_des + self._err
        return rate_des.copy()

    def _damping(self, m: np.ndarray) -> None:
        """Foot damping on roll/pitch of the loaded feet with a finite sample (ref. [4])."""
        filt = self._measured
        loaded = np.isfinite(m).all(axis=1) & (filt[:, 0] > self.config.damping_min_force)
        foot_damping_step(
            filt[:, 1:],
            self._desired[:, 1:],
            loaded,
            self._dp.reshape(2, 3),
            self._damp,
            self._limits2,
            self._damp_gain,
            self._damp_leak,
        )
