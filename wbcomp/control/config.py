"""Configuration of compliance axes and the Table I presets of the paper.

A :class:`ComplianceAxisConfig` holds everything one axis of the controller needs:
the viscoelastic design model (Eq. (7)), the LQR weights (Eq. (12)), the limits on
``Δp``/``Δṗ`` and the derivative filter used when ``ḟ`` is not measured. Several
axes make one :class:`~wbcomp.control.compliance.ComplianceController` via
``ComplianceController.from_axes``.

Table I (LQR weights used on BHR-6P)
-------------------------------------
Table I prints ``Q = diag(1, 1, 4, 1, 1)`` for all controllers, five weights, while the
compliance state ``x = [f, ḟ, p, ṗ]`` of Eq. (7) has four (the five-entry output
``Y = [γ, ξ, x_c, ẋ_c, ẍ_c]`` belongs to the CoM stabilizer, Eq. (28)). wbcomp reads the
compliance weight as its first four entries, ``Q = diag(w_Δf, w_Δḟ, w_Δp, w_Δṗ) =
diag(1, 1, 4, 1)`` (:data:`TABLE_I_Q`); it stays configurable. ``R`` is 500 for the
ankle position (z), 20 for ankle pitch and roll, 100 for every arm joint.

Design models (the paper gives none)
------------------------------------
The paper prints no design model: it gives the LQR weights of Table I only. The models
used here come from elsewhere, each labelled:

* **roll/pitch and arm joints** (:data:`BHR6P_TORQUE_MODEL`): ``k1 = 1000``, ``b = 100``,
  ``k2 = 500`` ([N·m/rad], [N·m·s/rad]) are the torque-channel model of **the public BHR
  code base** (a public code base of the BHR robot line), not numbers of the paper.
* **ankle z** (:data:`ANKLE_Z_MODEL`): no source gives one; **wbcomp's estimate** is
  ``k1 = 1500 N/m``, ``b = 300 N·s/m``, ``k2 = 750 N/m``. With ``R = 500`` this gives a
  static compliance ``-κ1/κ3 ≈ 2.1e-4 m/N``: two feet sharing a 50 kg robot with one of
  them on a 2.5 cm obstacle settle with ±1.25 cm of foot offset at about ±60 N of force
  error, inside the ±0.02 m clamp (the behaviour of the paper's Fig. 7(a)), and a foot
  that stops carrying load returns to its nominal height with the free poles
  ``-4.2 ± 1.6j`` rad/s (from 12 mm to within 1 mm in about 0.8 s after a lift-off). The
  torque channel's numbers in linear units (``k1 = 1000, b = 100, k2 = 500``) give
  1.1e-4 m/N but free poles of -2.7 and -5.3 rad/s (1.1-1.2 s to recover); a model 10x
  stiffer gives ``≈ 2.6e-5 m/N`` and cannot absorb the obstacle within the clamp.
* **identified**: ``wbcomp identify`` fits ``(k1, k2, b)`` on a plant (built-in plant:
  z 1.709e6 / 2.178e6 N/m, 2.570e4 N·s/m; roll 7077 / 9656 N·m/rad, 102.7 N·m·s/rad; pitch
  2.03e4 / 2.69e4 N·m/rad, 299 N·m·s/rad). These are the sole's contact, 12-1900x stiffer
  than the models above; with Table I's R the sampled loop of Eq. (18) with its ḟ term
  is unstable at T = 4 ms on them (spectral radius 291, 5.3, 16.7; on the MuJoCo plant's
  models 56, 2.1, 7.0). The walking controller's ``paper`` and ``paper_mujoco`` presets
  (:mod:`wbcomp.walking.paper_preset`) design on them.

The design models set the compliance: the static compliance ``-κ1/κ3`` of the LQR design
scales roughly with the inverse of the model's stiffness, so a model of the real contact
gives a controller that hardly yields (4e-9 m/N on the identified z model).

Limits: ``Δp_z`` ±0.02 m and roll/pitch ±5° (in radians) are the clamps of **the public
BHR code base** (the paper prints none). The velocity limits, the arm's ``Δq`` limit (a
quarter turn; narrow it at run time to the joint range with
``ComplianceController.set_dp_bounds``) and the derivative filter settings (cutoff 30 Hz,
amplitude, rate and derivative clamps) are **wbcomp's estimates**.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Annotated, ClassVar

import numpy as np

from ..config import ConfigBase, NonNegative, Positive, PositiveOrInf
from ..exceptions import NameLookupError, ParameterError
from .gains import Gains, lqr_gains
from .viscoelastic import ViscoelasticModel

#: Table I (the paper) state weight read as the 4-state ``diag(w_Δf, w_Δḟ, w_Δp, w_Δṗ)``.
TABLE_I_Q: tuple[float, float, float, float] = (1.0, 1.0, 4.0, 1.0)
#: Table I (the paper) input weights.
TABLE_I_R: Mapping[str, float] = MappingProxyType(
    {"ankle_z": 500.0, "ankle_roll": 20.0, "ankle_pitch": 20.0, "arm_joint": 100.0}
)
#: Torque-channel design model of the public BHR code base (not in the paper):
#: k1 [N·m/rad], k2 [N·m/rad], b [N·m·s/rad].
BHR6P_TORQUE_MODEL = ViscoelasticModel(k1=1000.0, k2=500.0, b=100.0)
#: Ankle z design model, wbcomp's estimate: k1 [N/m], k2 [N/m], b [N·s/m].
ANKLE_Z_MODEL = ViscoelasticModel(k1=1500.0, k2=750.0, b=300.0)


def _is_real(value: object) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)


def _as_float(name: str, value: object) -> float:
    if not _is_real(value):
        raise ParameterError(name, value, "must be a real number")
    return float(value)  # type: ignore[arg-type]


def _limit(name: str, value: object, allow_inf: bool) -> float:
    value = _as_float(name, value)
    if math.isnan(value) or value <= 0.0 or (not allow_inf and math.isinf(value)):
        rule = "must be > 0 (inf = no limit)" if allow_inf else "must be finite and > 0"
        raise ParameterError(name, value, rule)
    return value


@dataclass(frozen=True)
class DerivativeFilterConfig(ConfigBase):
    """Settings of the :class:`~wbcomp.control.filters.ForwardDifference` estimate of ``ḟ``.

    From a mapping (YAML) with :meth:`~wbcomp.config.ConfigBase.from_dict`, e.g.
    ``{"cutoff": 20.0, "rate_limit": 1e5}`` (``.inf`` in YAML for no limit).

    Attributes:
        cutoff: Low-pass cutoff [Hz] (``inf``: no low-pass).
        amplitude_limit: Clamp on the force sample [N] or [N·m] (``inf``: none).
        rate_limit: Clamp on the force's rate of change [N/s] or [N·m/s] (``inf``: none).
        derivative_limit: Clamp on the estimate [N/s] or [N·m/s] (``inf``: none).

    Raises:
        ParameterError: If a value is not a number > 0 or ``inf`` (built in code).
    """

    default_path: ClassVar[str] = "derivative"

    cutoff: Annotated[float, PositiveOrInf] = 30.0
    amplitude_limit: Annotated[float, PositiveOrInf] = math.inf
    rate_limit: Annotated[float, PositiveOrInf] = math.inf
    derivative_limit: Annotated[float, PositiveOrInf] = math.inf

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, _limit(f.name, getattr(self, f.name), True))


@functools.lru_cache(maxsize=64)
def _lqr_gains_cached(k1: float, k2: float, b: float, Q: tuple[float, ...], R: float) -> Gains:
    """:func:`lqr_gains` memoised on the design (a controller often has equal axes)."""
    return lqr_gains(ViscoelasticModel(k1, k2, b), Q, R)


@dataclass(frozen=True)
class ComplianceAxisConfig(ConfigBase):
    """One compliance axis: design model, LQR weights, limits, ``ḟ`` filter.

    Linear axes use [N], [m]; angular axes ([``angular=True``]) use [N·m], [rad].

    From a mapping (YAML) with :meth:`~wbcomp.config.ConfigBase.from_dict`: the optional
    key ``preset`` (one of :data:`PRESETS`) starts from that preset and the other keys
    change it, e.g. ``{"preset": "ankle_z", "R": 300}``; without a preset, ``k1, k2, b,
    R, dp_limit, dp_dot_limit`` are required. Errors name the dotted path
    (``compliance.R``).

    Attributes:
        k1: Parallel stiffness of the design model [N/m] or [N·m/rad].
        k2: Series stiffness [N/m] or [N·m/rad].
        b: Parallel viscosity [N·s/m] or [N·m·s/rad].
        R: LQR input weight on ``Δp̈`` (Eq. (12)), > 0.
        dp_limit: Symmetric clamp on ``Δp`` [m] or [rad], finite > 0.
        dp_dot_limit: Symmetric clamp on ``Δṗ`` [m/s] or [rad/s], finite > 0.
        Q: Diagonal LQR state weight ``(w_Δf, w_Δḟ, w_Δp, w_Δṗ)`` (Eq. (12)), each ≥ 0.
        angular: Whether the axis is angular (units only; the maths is the same).
        derivative: Filter estimating ``ḟ`` and ``ḟ^d`` when they are not given.

    Raises:
        ParameterError: If a value is out of range.
    """

    default_path: ClassVar[str] = "compliance"
    #: Named starting points of ``from_dict``'s ``preset`` key (:data:`PRESETS`).
    presets: ClassVar[Mapping[str, ComplianceAxisConfig]]

    k1: Annotated[float, Positive]
    k2: Annotated[float, Positive]
    b: Annotated[float, Positive]
    R: Annotated[float, Positive]
    dp_limit: Annotated[float, Positive]
    dp_dot_limit: Annotated[float, Positive]
    Q: Annotated[tuple[float, float, float, float], NonNegative] = TABLE_I_Q
    angular: bool = False
    derivative: DerivativeFilterConfig = field(default_factory=DerivativeFilterConfig)

    def __post_init__(self) -> None:
        m = self.model()  # validates k1, k2, b
        object.__setattr__(self, "k1", m.k1)
        object.__setattr__(self, "k2", m.k2)
        object.__setattr__(self, "b", m.b)
        r = _as_float("R", self.R)
        if not math.isfinite(r) or r <= 0.0:
            raise ParameterError("R", self.R, "must be finite and > 0")
        object.__setattr__(self, "R", r)
        object.__setattr__(self, "dp_limit", _limit("dp_limit", self.dp_limit, False))
        object.__setattr__(self, "dp_dot_limit", _limit("dp_dot_limit", self.dp_dot_limit, False))
        if not isinstance(self.Q, list | tuple | np.ndarray):
            raise ParameterError("Q", self.Q, "must be a sequence of 4 weights")
        q = tuple(_as_float("Q", w) for w in self.Q)
        if len(q) != 4 or not all(math.isfinite(w) and w >= 0.0 for w in q):
            raise ParameterError("Q", self.Q, "must be 4 finite weights >= 0 (diagonal)")
        object.__setattr__(self, "Q", q)
        if not isinstance(self.angular, bool):
            raise ParameterError("angular", self.angular, "must be a bool")
        if not isinstance(self.derivative, DerivativeFilterConfig):
            raise ParameterError("derivative", self.derivative, "must be a DerivativeFilterConfig")

    def model(self) -> ViscoelasticModel:
        """The viscoelastic design model of Eq. (7)."""
        return ViscoelasticModel(self.k1, self.k2, self.b)

    def gains(self) -> Gains:
        """LQR gains of this axis (Eqs. (12)-(14)).

        The Riccati solution is cached per distinct design (model, ``Q``, ``R``); every
        call returns fresh arrays, so callers may modify them.
        """
        g = _lqr_gains_cached(self.k1, self.k2, self.b, self.Q, self.R)
        return Gains(g.kappa.copy(), g.poles.copy(), None if g.P is None else g.P.copy())


def _torque_axis(
    R: float, dp_limit: float, dp_dot_limit: float, filt: DerivativeFilterConfig
) -> ComplianceAxisConfig:
    m = BHR6P_TORQUE_MODEL
    return ComplianceAxisConfig(
        m.k1, m.k2, m.b, R, dp_limit, dp_dot_limit, angular=True, derivative=filt
    )


#: Table I presets: ``ankle_z`` (foot height, N/m), ``ankle_roll`` and ``ankle_pitch``
#: (foot orientation, rad), ``arm_joint`` (one arm joint, rad): R from Table I (the paper),
#: models and ±0.02 m / ±5° clamps from the public BHR code base (z model: wbcomp's
#: estimate), velocity limits and ḟ filters wbcomp's estimates. See the module docstring.
PRESETS: Mapping[str, ComplianceAxisConfig] = MappingProxyType(
    {
        "ankle_z": ComplianceAxisConfig(
            ANKLE_Z_MODEL.k1,
            ANKLE_Z_MODEL.k2,
            ANKLE_Z_MODEL.b,
            R=TABLE_I_R["ankle_z"],
            dp_limit=0.02,
            dp_dot_limit=0.25,
            derivative=DerivativeFilterConfig(
                cutoff=30.0, amplitude_limit=3000.0, rate_limit=1e5, derivative_limit=1e5
            ),
        ),
        "ankle_roll": _torque_axis(
            TABLE_I_R["ankle_roll"],
            math.radians(5.0),
            2.0,
            DerivativeFilterConfig(
                cutoff=30.0, amplitude_limit=300.0, rate_limit=1e4, derivative_limit=1e4
            ),
        ),
        "ankle_pitch": _torque_axis(
            TABLE_I_R["ankle_pitch"],
            math.radians(5.0),
            2.0,
            DerivativeFilterConfig(
                cutoff=30.0, amplitude_limit=300.0, rate_limit=1e4, derivative_limit=1e4
            ),
        ),
        "arm_joint": _torque_axis(
            TABLE_I_R["arm_joint"],
            math.pi / 2.0,
            5.0,
            DerivativeFilterConfig(
                cutoff=30.0, amplitude_limit=1e4, rate_limit=1e6, derivative_limit=1e6
            ),
        ),
    }
)


ComplianceAxisConfig.presets = PRESETS


def table_i_presets() -> dict[str, ComplianceAxisConfig]:
    """A fresh dict of the Table I presets (see :data:`PRESETS`)."""
    return dict(PRESETS)


def get_preset(name: str) -> ComplianceAxisConfig:
    """The preset ``name``.

    Raises:
        NameLookupError: If ``name`` is not a preset; the message lists the valid ones.
    """
    try:
        return PRESETS[name]
    except KeyError:
        raise NameLookupError("compliance preset", name, PRESETS) from None
