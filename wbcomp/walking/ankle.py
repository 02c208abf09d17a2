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
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ..control import (
    PRESETS,
    ComplianceAxisConfig,
    ComplianceController,
    DerivativeFilterConfig,
    ForwardDifference,
)
from ..exceptions import ConfigError, ParameterError
from .posture import left_share

__all__ = ["AXES", "AnkleCompliance", "AnkleComplianceConfig", "AnkleOutput", "default_axes"]

#: Axis names of one foot, in the order of every per-foot (.., 3) array here.
AXES = ("z", "roll", "pitch")

DesiredForce = Literal["measured_total", "pattern"]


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


def _axis_dict(axis: ComplianceAxisConfig) -> dict[str, Any]:
    d = {f.name: getattr(axis, f.name) for f in dataclasses.fields(axis)}
    d["Q"] = list(axis.Q)
    d["derivative"] = {
        f.name: getattr(axis.derivative, f.name) for f in dataclasses.fields(DerivativeFilterConfig)
    }
    return d


def _triple(name: str, value: Any, allow_inf: bool) -> tuple[float, float, float]:
    if isinstance(value, int | float) and not isinstance(value, bool):
        value = (value, value, value)
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise ConfigError(name, f"must be a number or a list [z, roll, pitch], got {value!r}")
    out = []
    for v in value:
        ok = isinstance(v, int | float) and not isinstance(v, bool) and v >= 0
        if not ok or math.isnan(v) or (math.isinf(v) and not allow_inf):
            rule = "numbers >= 0 (inf allowed)" if allow_inf else "finite numbers >= 0"
            raise ConfigError(name, f"must hold {rule}, got {value!r}")
        out.append(float(v))
    return (out[0], out[1], out[2])


@dataclass(frozen=True)
class AnkleComplianceConfig:
    """Configuration of the ankle compliance of both feet.

    Attributes:
        enabled: Run the compliance (``False``: offsets stay zero; the ablation switch).
        z: Vertical axis, force f_z [N] -> sole height Δp_z [m] (Table I ``ankle_z``:
            R = 500, ±0.02 m; see :func:`default_axes`).
        roll: Roll axis, torque τ_r [N·m] -> Δθ_r [rad] (Table I ``ankle_roll``: R = 20, ±5°).
        pitch: Pitch axis, torque τ_p [N·m] -> Δθ_p [rad] (Table I ``ankle_pitch``).
        rate_deadband: Deadband of the force-rate error ḟ - ḟ^d per axis ``[z, roll,
            pitch]`` [N/s, N·m/s, N·m/s] (see the module docstring, *force-rate term*).
        rate_error_limit: Clamp of the force-rate error after the deadband, per axis
            [N/s, N·m/s, N·m/s] (``inf``: none).
        desired_force: ``"measured_total"`` or ``"pattern"`` (see the module docstring).
        min_total_force: [N] below this total measured vertical force the Eq. (19) split
            is half-half, and the ``measured_total`` reference is zero.
        wrench_cutoff: [Hz] first-order low-pass on the measured ``[f_z, τ_r, τ_p]`` before
            Eq. (18) (an anti-aliasing filter of the F/T sensors); ``None``: unfiltered.
        landed_force_limit: [N] a foot that touched the ground before its planned
            touch-down has its desired f_z follow its measured one only up to this value
            (``inf``: all of it). Above it the z axis of Eq. (18) sees the excess, so the
            impact of a swing foot on an unknown obstacle is absorbed (the foot yields)
            instead of being treated as load it should carry.
        cop_limit: ``(x, y)`` [m] the desired torques (pattern + Eq. (19) share) are
            clipped to ``|τ_p^d| <= x f_z^d`` and ``|τ_r^d| <= y f_z^d``: the desired
            centre of pressure stays inside a rectangle of half-sizes x, y about the sole
            centre (``None``: not clipped). A posture correction asking for more than the
            sole can give would otherwise keep the foot rolled onto its edge.
        damping: [N·m·s/rad] foot damping control on roll and pitch (Kajita et al.,
            the paper's ref. [4]), in parallel with Eq. (18): a loaded foot turns at
            ``Δθ̇ = (τ - τ^d) / damping`` on top of its Eq. (18) offset, so that a sole
            resting on an edge or a corner rotates until its centre of pressure is where
            it is wanted (``None``: off, Eq. (18) alone). Eq. (18) with the Table I gains
            is stiff at rest: its static compliance ``-κ1/κ3`` is 1.75e-4 rad/(N·m), so the
            torque a sole can produce on an edge (~65 N·m) turns it by 0.65°, while a sole
            bridging from a 2.5 cm box edge to the ground needs 5-8°. Not in the paper. The
            damping state and the sum with the Eq. (18) offset are clamped to the roll/pitch
            limits (anti-windup in the saturated direction); a foot whose F/T sample is
            rejected (non-finite) only leaks. The sampled loop on a flat foot is stable for
            ``T k_rot / damping`` well below 2 (k_rot, the sole's rotational contact
            stiffness, is about 6e3 N·m/rad for BHR-6P: damping above ~15).
        damping_leak_time: [s] time constant with which that extra rotation returns to
            zero (always, and alone on an unloaded foot).
        damping_min_force: [N] measured f_z above which a foot counts as loaded for it.
        damping_edge_hold: ``(x, y)`` [m] while a loaded foot's measured centre of pressure
            is at least this far from its sole centre along x (pitch) or y (roll), the
            damping state of that axis does not leak (``None``: it always leaks). The leak
            returns the extra rotation of a foot standing flat to the plan's orientation; a
            foot whose CoP sits at its sole's edge is resting on that edge (its toe row on
            an obstacle edge, or its heel once it has turned down from it), and turning it
            back to the plan there turns the robot instead, by the support's inclination.
            ``[0.12, 0.065]`` is 1.5 cm inside the BHR-6P sole's edges (0.135 m and 0.08 m
            from the centre, about which the torques are taken with ``torque_reference:
            sole``). Off by default: with it ``walk_uneven`` tilts 3.8° instead of 4.2° and
            the sweep is unchanged (17/24 upright), but one fault of the campaign (a -20 N
            F/T bias) then makes it fall (19/20; docs/walking.md, *Session 4*).
        dcm_cop_gain: ``(along, across)`` [-] the desired centre of pressure of the feet is
            moved by this gain times the estimated DCM error ξ - ξ^d (in the heading frame:
            along the walking direction, and to its left), as the torque ``Δτ = (F Δc_y,
            -F Δc_x)`` (F the total measured vertical force) added to the posture
            feedback's Δτ^d before the Eq. (19) split. With the pattern's torques alone
            the ankle wants the pattern's CoP whatever the DCM does: when the DCM falls
            behind its reference (a sole landed with its toes on an obstacle edge, the
            robot rotated back about that edge), the CoP the recovery needs (at the heel)
            reads as a torque error, and Eq. (18) with the foot damping term rotates the
            ankle back towards the plan; a sole that cannot turn further then turns the
            whole robot back instead. Gain 1 is the neutral capture-point law: with the
            CoP moved by the DCM error, ξ̇ - ξ̇^d = ω (ξ - ξ^d - Δc) = 0, the DCM error
            stops growing (> 1: it decays). ``(0, 0)``: off, the paper's desired torques.
            Across the heading it is off by default: the lateral DCM estimate carries the
            stance-foot slip on an edge (docs/walking.md), and on ``walk_uneven`` a
            lateral gain of 1 ended the walk 0.23 m off the plan instead of 0.11 m. Not in
            the paper (a DCM-tracking reference for the ankle torques).
        dcm_cop_limit: [m] clamp of each component of that CoP shift Δc (0.1 m: inside the
            0.135 m from the sole centre to its heel and toe edges, so that a spike of the
            DCM estimate at an impact does not ask for a CoP far outside the sole).

    YAML (``ankle_compliance:`` in the walking controller's configuration; an axis mapping
    overrides fields of the default axis, its ``derivative`` mapping fields of the default
    filter)::

        ankle_compliance: {z: {R: 300}, desired_force: pattern, rate_deadband: 0}
        ankle_compliance: off
    """

    enabled: bool = True
    z: ComplianceAxisConfig = field(default_factory=lambda: default_axes()["z"])
    roll: ComplianceAxisConfig = field(default_factory=lambda: default_axes()["roll"])
    pitch: ComplianceAxisConfig = field(default_factory=lambda: default_axes()["pitch"])
    rate_deadband: tuple[float, float, float] = (1.5e5, 2000.0, 2000.0)
    rate_error_limit: tuple[float, float, float] = (1000.0, 100.0, 100.0)
    desired_force: DesiredForce = "measured_total"
    min_total_force: float = 10.0
    wrench_cutoff: float | None = None
    landed_force_limit: float = 100.0
    cop_limit: tuple[float, float] | None = None
    damping: float | None = 400.0
    damping_leak_time: float = 1.0
    damping_min_force: float = 100.0
    damping_edge_hold: tuple[float, float] | None = None
    dcm_cop_gain: tuple[float, float] = (1.0, 0.0)
    dcm_cop_limit: float = 0.1

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool):
            raise ConfigError("enabled", f"must be true or false, got {self.enabled!r}")
        for name in AXES:
            if not isinstance(getattr(self, name), ComplianceAxisConfig):
                raise ConfigError(name, "must be a ComplianceAxisConfig")
        object.__setattr__(
            self, "rate_deadband", _triple("rate_deadband", self.rate_deadband, False)
        )
        object.__setattr__(
            self, "rate_error_limit", _triple("rate_error_limit", self.rate_error_limit, True)
        )
        if self.desired_force not in ("measured_total", "pattern"):
            raise ConfigError(
                "desired_force",
                f"must be 'measured_total' or 'pattern', got {self.desired_force!r}",
            )
        v = self.min_total_force
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0:
            raise ConfigError("min_total_force", f"must be a finite number > 0, got {v!r}")
        v = self.landed_force_limit
        if isinstance(v, bool) or not isinstance(v, int | float) or not 0 < v <= math.inf:
            raise ConfigError("landed_force_limit", f"must be a number > 0 [N], got {v!r}")
        for name in ("damping", "damping_leak_time", "damping_min_force"):
            v = getattr(self, name)
            if name == "damping" and v is None:
                continue
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0 < v < math.inf:
                unit = {"damping": "[N·m·s/rad], or null for off", "damping_leak_time": "[s]"}
                raise ConfigError(
                    name, f"must be a finite number > 0 {unit.get(name, '[N]')}, got {v!r}"
                )
        e = self.damping_edge_hold
        if e is not None:
            ok = (
                isinstance(e, list | tuple)
                and len(e) == 2
                and all(
                    not isinstance(x, bool) and isinstance(x, int | float) and 0 < x < math.inf
                    for x in e
                )
            )
            if not ok:
                raise ConfigError("damping_edge_hold", f"must be null or [x, y] > 0 [m], got {e!r}")
            object.__setattr__(self, "damping_edge_hold", (float(e[0]), float(e[1])))
        g = self.dcm_cop_gain
        ok = (
            isinstance(g, list | tuple)
            and len(g) == 2
            and all(
                not isinstance(x, bool) and isinstance(x, int | float) and 0 <= x < math.inf
                for x in g
            )
        )
        if not ok:
            raise ConfigError("dcm_cop_gain", f"must be [along, across] >= 0 [-], got {g!r}")
        object.__setattr__(self, "dcm_cop_gain", (float(g[0]), float(g[1])))
        v = self.dcm_cop_limit
        if isinstance(v, bool) or not isinstance(v, int | float) or not 0 < v < math.inf:
            raise ConfigError("dcm_cop_limit", f"must be a finite number > 0 [m], got {v!r}")
        c = self.cop_limit
        if c is not None:
            ok = (
                isinstance(c, list | tuple)
                and len(c) == 2
                and all(
                    not isinstance(x, bool) and isinstance(x, int | float) and 0 < x < math.inf
                    for x in c
                )
            )
            if not ok:
                raise ConfigError("cop_limit", f"must be null or [x, y] > 0 [m], got {c!r}")
            object.__setattr__(self, "cop_limit", (float(c[0]), float(c[1])))
        w = self.wrench_cutoff
        if w is not None and (
            isinstance(w, bool) or not isinstance(w, int | float) or not 0 < w < math.inf
        ):
            raise ConfigError("wrench_cutoff", f"must be null or a finite number > 0, got {w!r}")

    @classmethod
    def from_dict(
        cls, d: Mapping[str, Any] | bool | None, path: str = "ankle_compliance"
    ) -> AnkleComplianceConfig:
        """Build from YAML: a mapping of the fields, or just ``on`` / ``off``.

        Raises:
            ConfigError: Unknown key, wrong type or invalid value, naming the dotted path.
        """
        if d is None:
            return cls()
        if isinstance(d, bool):
            return cls(enabled=d)
        if not isinstance(d, Mapping):
            raise ConfigError(path, f"must be on, off or a mapping, got {d!r}")
        names = tuple(f.name for f in dataclasses.fields(cls))
        defaults = default_axes()
        kwargs: dict[str, Any] = {}
        for key, value in d.items():
            if key not in names:
                raise ConfigError(f"{path}.{key}", f"unknown key; valid keys: {', '.join(names)}")
            if key in AXES:
                if not isinstance(value, Mapping):
                    raise ConfigError(f"{path}.{key}", f"must be a mapping, got {value!r}")
                if "preset" in value:
                    merged = dict(value)
                else:
                    merged = _axis_dict(defaults[key])
                    for k, v in value.items():
                        if k == "derivative" and isinstance(v, Mapping):
                            merged["derivative"] = {**merged["derivative"], **v}
                        else:
                            merged[k] = v
                kwargs[key] = ComplianceAxisConfig.from_dict(merged, f"{path}.{key}")
            else:
                kwargs[key] = value
        try:
            return cls(**kwargs)
        except ConfigError as err:
            raise ConfigError(f"{path}.{err.path}", err.rule) from None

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

    Example::

        ankle = AnkleCompliance(AnkleComplianceConfig(), dt=0.004)
        out = ankle.update(measured, pattern_fz, pattern_torque, delta_tau)
        T_lsole = offset_sole_pose(T_lsole_des, out.offset[0, 1], out.offset[0, 2],
                                   out.offset[0, 0])
    """

    def __init__(self, config: AnkleComplianceConfig | None = None, dt: float = 0.004) -> None:
        self.config = config if config is not None else AnkleComplianceConfig()
        c = self.config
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
        cut = c.wrench_cutoff
        self._alpha = 1.0 if cut is None else -math.expm1(-2.0 * math.pi * cut * self.dt)
        self._measured = np.zeros((2, 3))
        self._feed = np.zeros((2, 3))
        self._feed6 = self._feed.reshape(6)  # views: per-foot buffers as the 6 axes
        self._started = False
        self._dp = np.zeros(6)
        self._damp = np.zeros((2, 2))
        self._damp_step = np.zeros((2, 2))
        self._damp_total = np.zeros((2, 2))
        self._damp_frozen = np.zeros((2, 2), dtype=bool)  # feet without a load or a sample
        hold = c.damping_edge_hold
        # CoP half-extents [y (roll), x (pitch)] beyond which the damping state does not leak
        self._edge = None if hold is None else np.array([hold[1], hold[0]])
        self._cop_abs = np.zeros((2, 2))
        self._fz_pos = np.zeros(2)
        self._leaking = np.zeros((2, 2), dtype=bool)
        self._damp_gain = 0.0 if c.damping is None else self.dt / c.damping
        self._damp_leak = math.exp(-self.dt / c.damping_leak_time)
        self._limits2 = np.array([axes[1].dp_limit, axes[2].dp_limit])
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
        bufs = (self._dp, self._damp, self._desired, self._share, self._measured, self._err)
        for buf in (*bufs, self._dcm_tau):
            buf.fill(0.0)
        self._started = False

    def update(
        self,
        measured: np.ndarray,
        pattern_fz: np.ndarray,
        pattern_torque: np.ndarray,
        delta_tau: np.ndarray | None = None,
        landed: np.ndarray | None = None,
        dcm_error: np.ndarray | None = None,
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
                touch-down (:class:`~wbcomp.walking.swing.LandingAdapter`): until then
                their desired f_z is their measured one (they are treated as landed: not
                pushed away for carrying load the pattern gives the other foot) and the
                other foot's desired f_z is reduced by the same amount.
            dcm_error: Estimated DCM error ξ - ξ^d ``[along, across]`` the heading (2,) [m]
                (``None``: no DCM torque, e.g. while the robot is hoisted); see
                ``dcm_cop_gain``. A non-finite component counts as zero.

        Returns:
            Offsets, desired wrench, Eq. (19) shares and the force-rate error (buffers
            reused every tick).

        Raises:
            ParameterError: Wrong input shapes.
        """
        m = np.asarray(measured, dtype=float)
        if m.shape != (2, 3):
            raise ParameterError("measured", m.shape, "must have shape (2, 3)")
        self._filter_wrench(m)
        self._desired_wrench(pattern_fz, pattern_torque, landed)
        self._split_torque(self._posture_torque(delta_tau, dcm_error))
        if self.config.cop_limit is not None:
            self._limit_cop()
        if not self.config.enabled:
            return self.output
        with np.errstate(over="ignore", invalid="ignore"):  # NaN inputs are held
            rate_des = self._rate_error()
            self.controller.step(self._feed6, self._desired6, self._f_dot, rate_des, out=self._dp)
        if self.config.damping is not None:
            self._damping(m, self._measured, self._desired)
        return self.output

    def _filter_wrench(self, m: np.ndarray) -> None:
        """Low-pass the measured wrench (``wrench_cutoff``) into the input of Eq. (18).

        A rejected (non-finite) sample is passed on as NaN so that the compliance
        controller holds its input and counts it.
        """
        filt, feed, ok = self._measured, self._feed, np.isfinite(m)
        if self._started and self._alpha < 1.0:
            filt[ok] += self._alpha * (m - filt)[ok]
        else:
            np.copyto(filt, m, where=ok)
            self._started = bool(ok.all())
        feed[:] = np.where(ok, filt, np.nan)

    def _desired_wrench(
        self, pattern_fz: np.ndarray, pattern_torque: np.ndarray, landed: np.ndarray | None
    ) -> None:
        """The pattern's desired ``[f_z, τ_r, τ_p]``, scaled (``desired_force``), landed feet."""
        des, filt, cfg = self._desired, self._measured, self.config
        des[:, 0] = pattern_fz
        des[:, 1:] = pattern_torque
        if cfg.desired_force == "measured_total":
            total = float(np.maximum(filt[:, 0], 0.0).sum())
            planned = float(des[0, 0] + des[1, 0])
            scale = total / planned if total >= cfg.min_total_force and planned > 1e-9 else 0.0
            des *= scale
        if landed is not None and (landed[0] or landed[1]):
            fz_landed = np.where(landed, np.clip(filt[:, 0], 0.0, cfg.landed_force_limit), 0.0)
            rest = float(des[~landed, 0].sum())
            if rest > 1e-9:
                des[~landed, 0] *= max(rest - float(fz_landed.sum()), 0.0) / rest
            des[landed, 0] = fz_landed[landed]

    def _posture_torque(
        self, delta_tau: np.ndarray | None, dcm_error: np.ndarray | None
    ) -> np.ndarray | None:
        """Δτ^d to split by Eq. (19): the posture's plus the DCM torque (``dcm_cop_gain``).

        The desired CoP is moved by gain x DCM error (clamped): ``Δτ = (F Δc_y, -F Δc_x)``.
        """
        cfg, dcm_tau = self.config, self._dcm_tau
        gains = np.array(cfg.dcm_cop_gain)
        if dcm_error is None or not (gains > 0.0).any():
            dcm_tau.fill(0.0)
            return delta_tau
        e = np.asarray(dcm_error, dtype=float)
        shift = np.where(
            np.isfinite(e), np.clip(gains * e, -cfg.dcm_cop_limit, cfg.dcm_cop_limit), 0.0
        )
        total = float(np.maximum(self._measured[:, 0], 0.0).sum())
        dcm_tau[:] = (total * shift[1], -total * shift[0])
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

    def _limit_cop(self) -> None:
        """Desired CoP inside the sole: ``|τ_r| <= y f_z``, ``|τ_p| <= x f_z`` (``cop_limit``)."""
        des, (x, y) = self._desired, self.config.cop_limit  # type: ignore[misc]
        fz_pos = np.maximum(des[:, 0], 0.0)
        np.clip(des[:, 1], -y * fz_pos, y * fz_pos, out=des[:, 1])
        np.clip(des[:, 2], -x * fz_pos, x * fz_pos, out=des[:, 2])

    def _rate_error(self) -> np.ndarray:
        """ḟ - ḟ^d by the limiting filters, then the deadband and clamp; returns ḟ^d.

        Writes the error to ``_err`` and the ḟ fed to Eq. (18) (ḟ^d + error) to ``_f_dot``.
        """
        rates = self._rates.update(np.concatenate((self._feed6, self._desired6)))
        rate_des = rates[6:]
        e = rates[:6] - rate_des
        self._err[:] = np.copysign(np.clip(np.abs(e) - self._deadband, 0.0, self._rate_limit), e)
        self._f_dot[:] = rate_des + self._err
        return rate_des.copy()

    def _damping(self, m: np.ndarray, filt: np.ndarray, des: np.ndarray) -> None:
        """Foot damping control on roll/pitch: Δθ̇ = (τ - τ^d)/D on loaded feet, leaking.

        The damping state is clamped to the roll/pitch limits on its own and the output
        ``Δθ_Eq.(18) + Δθ_damping`` to the same limits; the state does not grow further
        in the direction of a saturated output (anti-windup), and a foot whose F/T sample
        was rejected this tick (non-finite) only leaks. With ``damping_edge_hold`` an axis
        of a loaded foot whose CoP is at its sole's edge does not leak.
        """
        frozen = self._damp_frozen  # unloaded, or this tick's sample rejected
        frozen[:, 0] = ~np.isfinite(m).all(axis=1) | ~(filt[:, 0] > self.config.damping_min_force)
        frozen[:, 1] = frozen[:, 0]
        damp, step, lim, tot = self._damp, self._damp_step, self._limits2, self._damp_total
        if self._edge is None:
            damp *= self._damp_leak
        else:  # no leak on an axis whose CoP is at the sole's edge (damping_edge_hold)
            cop, fz, leaking = self._cop_abs, self._fz_pos, self._leaking
            np.maximum(filt[:, 0], 1.0, out=fz)
            np.abs(filt[:, 1:], out=cop)  # |τ_r| = f |c_y|, |τ_p| = f |c_x| (sole centre)
            cop /= fz[:, None]
            np.less(cop, self._edge, out=leaking)
            leaking |= frozen
            np.multiply(damp, self._damp_leak, out=damp, where=leaking)
        np.subtract(filt[:, 1:], des[:, 1:], out=step)
        step *= self._damp_gain
        np.copyto(step, 0.0, where=frozen)
        np.copyto(step, 0.0, where=~np.isfinite(step))
        dp = self._dp.reshape(2, 3)[:, 1:]
        np.add(dp, damp, out=tot)
        np.copyto(step, 0.0, where=((tot >= lim) & (step > 0.0)) | ((tot <= -lim) & (step < 0.0)))
        damp += step
        np.clip(damp, -lim, lim, out=damp)
        np.add(dp, damp, out=tot)
        np.clip(tot, -lim, lim, out=dp)
