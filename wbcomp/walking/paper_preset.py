"""The ``paper`` presets of the walking controller: the printed laws of Sec. III alone.

With ``preset: paper`` (or ``paper_table_i``) in the walking controller's configuration, the
controller runs Eqs. (16)-(29) as printed and nothing else:

* Eq. (18) with its ḟ term, no rate deadband, no rate-error clamp and no lead
  (``rate_deadband: [0, 0, 0]``, ``rate_error_limit: inf``, ``rate_lead_time: [0, 0, 0]``);
* f^d and τ^d from the pattern (``desired_force: pattern``), plus the posture feedback's
  Δτ^d split by Eq. (19);
* no foot damping, no DCM term in the desired CoP, no bound on the z offsets of a foot
  landed early (``damping: null``, ``dcm_cop_gain: [0, 0]``, ``landed_height_limit: null``),
  no clamp of the desired CoP to the sole and no guard on the z offsets' difference
  (``cop_margin: null``, ``tilt_guard: false``);
* the plain polynomial swing of the pattern (Sec. III-B; ``landing: {horizontal_end: 1,
  horizontal_start: 0, rise_end: null, fall_start: null}``), not the rise-hold-fall profile;
* no landing adapter, CoM height adaptation, swing leveling, sole conformation, swing
  ankle relief, step adjustment or multi-body correction of the CoM reference (all
  ``off``).

The CoM stabilizer (Eq. (27)) and the posture feedback (Eq. (19) with ref. [15]) stay: they
are the paper's. Their clamps, the ḟ filters of the axes and the estimator's thresholds are
wbcomp's estimates the printed laws need to run at all, and are not changed.

Design models (the presets differ only there):

* ``paper``: the contact models **identified** on the built-in plant (``wbcomp identify``:
  z k1 = 1.709e6, k2 = 2.178e6 N/m, b = 2.570e4 N·s/m; roll 7077 / 9656 N·m/rad, 102.7
  N·m·s/rad; pitch 2.029e4 / 2.693e4 N·m/rad, 298.8 N·m·s/rad), Table I's Q and R scaled
  by the smallest power of ten for which the sampled loop of Eq. (18) with its ḟ term is
  stable at T = 4 ms on that model, ḟ exact and by forward difference
  (:func:`wbcomp.control.analysis.discrete_loop_matrix`, ``discrete_loop_matrix_filtered``):
  R = 500 x 1e5 (z), 20 x 100 (roll), 20 x 100 (pitch). With Table I's R itself the loop's
  spectral radius is 291 (z), 5.3 (roll) and 16.7 (pitch), and the z gains are refused
  by the controller (Eq. (16) alone diverges: T κ4 = 2.82 > 2). Scaling R is the design
  choice of wbcomp; the paper gives R for its (unpublished) models only.
* ``paper_mujoco``: the same on the contact models **identified** on the MuJoCo plant
  (``wbcomp identify --backend mujoco --set f_end=10 --set taper=0.5 --set lead=0.2``:
  the torque-driven servos in series with the sole, :data:`IDENTIFIED_MUJOCO`), R scaled
  so that the loop is stable with ḟ exact and with ḟ by difference
  (:data:`PAPER_R_SCALE_MUJOCO`: 1e4 z, 10 roll, 100 pitch; with Table I's R the spectral
  radius is 187 z, 4.0 roll, 5.8 pitch with ḟ exact, 132, 1.8 and 2.7 by difference).
* ``paper_table_i``: Table I's Q and R on the design models wbcomp uses by default: the
  torque-channel model of the public BHR code base (k1 = 1000, k2 = 500 N·m/rad, b = 100
  N·m·s/rad) for roll and pitch, and wbcomp's estimate for z (k1 = 1500, k2 = 750 N/m,
  b = 300 N·s/m).

Every field stays settable after the preset (``{preset: paper, ankle_compliance:
{desired_force: measured_total}}`` is the preset plus the f^d scaling).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING, Literal

from ..control.viscoelastic import ViscoelasticModel
from ..exceptions import ParameterError
from .ankle import AnkleComplianceConfig

if TYPE_CHECKING:
    from .controller_config import WalkingControllerConfig

__all__ = [
    "IDENTIFIED_BUILTIN",
    "IDENTIFIED_MUJOCO",
    "PAPER_PRESETS",
    "PAPER_R_SCALE",
    "PAPER_R_SCALE_MUJOCO",
    "apply_paper_preset",
]

#: Contact models identified on the built-in plant by ``wbcomp identify`` (chirp 0.2-20 Hz,
#: 8 s, left foot; fit NRMSE 0.13 % z, 0.41 % roll, 0.37 % pitch): [N/m, N·s/m] for z,
#: [N·m/rad, N·m·s/rad] for roll and pitch (identified).
IDENTIFIED_BUILTIN: Mapping[str, ViscoelasticModel] = MappingProxyType(
    {
        "z": ViscoelasticModel(k1=1.709e6, k2=2.177517e6, b=2.569892e4),
        "roll": ViscoelasticModel(k1=7076.584, k2=9655.925, b=102.7148),
        "pitch": ViscoelasticModel(k1=20287.17, k2=26933.85, b=298.8249),
    }
)

#: Factor on Table I's R per axis of the ``paper`` preset: the smallest power of ten for
#: which Eq. (18) with its ḟ term, exact and by forward difference (30 Hz), is stable at
#: T = 4 ms on the identified model (wbcomp's design; spectral radius 0.996 for each).
PAPER_R_SCALE: Mapping[str, float] = MappingProxyType({"z": 1e5, "roll": 100.0, "pitch": 100.0})

#: Contact models identified on the MuJoCo plant by ``wbcomp identify --backend mujoco``
#: (``--set f_end=10 --set taper=0.5 --set lead=0.2``: chirp 0.2-10 Hz, 8 s, tapered over
#: 0.5 s, left foot; fit NRMSE 6.3 % z, 8.8 % roll, 16 % pitch; the servos' rate feedback
#: and the ribbed soles in the plant): [N/m, N·s/m] for z, [N·m/rad, N·m·s/rad] for roll
#: and pitch (identified).
IDENTIFIED_MUJOCO: Mapping[str, ViscoelasticModel] = MappingProxyType(
    {
        "z": ViscoelasticModel(k1=561830.0, k2=1.858761e6, b=11526.60),
        "roll": ViscoelasticModel(k1=3204.509, k2=8252.486, b=74.51680),
        "pitch": ViscoelasticModel(k1=4403.753, k2=9856.573, b=139.1416),
    }
)

#: Factor on Table I's R per axis of the ``paper_mujoco`` preset: the smallest power of
#: ten for which Eq. (18) with its ḟ term, exact and by forward difference (30 Hz), is
#: stable at T = 4 ms on :data:`IDENTIFIED_MUJOCO` (wbcomp's design; spectral radius 0.996).
PAPER_R_SCALE_MUJOCO: Mapping[str, float] = MappingProxyType(
    {"z": 1e4, "roll": 10.0, "pitch": 100.0}
)

#: Names of the paper presets.
PaperPreset = Literal["paper", "paper_table_i", "paper_mujoco"]
#: Preset names accepted by ``controller.config.preset`` besides ``"wbcomp"``.
PAPER_PRESETS: tuple[PaperPreset, ...] = ("paper", "paper_table_i", "paper_mujoco")
#: Identified design models and R factors of each preset that designs on a plant's models.
_DESIGN: Mapping[str, tuple[Mapping[str, ViscoelasticModel], Mapping[str, float]]] = {
    "paper": (IDENTIFIED_BUILTIN, PAPER_R_SCALE),
    "paper_mujoco": (IDENTIFIED_MUJOCO, PAPER_R_SCALE_MUJOCO),
}


def _printed_ankle(ankle: AnkleComplianceConfig, name: str) -> AnkleComplianceConfig:
    """The ankle compliance of the printed Eq. (18) (see the module docstring)."""
    axes = {}
    for axis_name in ("z", "roll", "pitch"):
        axis = getattr(ankle, axis_name)
        if name in _DESIGN:
            models, scale = _DESIGN[name]
            m = models[axis_name]
            axis = dataclasses.replace(axis, k1=m.k1, k2=m.k2, b=m.b, R=axis.R * scale[axis_name])
        axes[axis_name] = axis
    return dataclasses.replace(
        ankle,
        rate_deadband=(0.0, 0.0, 0.0),
        rate_error_limit=(math.inf, math.inf, math.inf),
        rate_lead_time=(0.0, 0.0, 0.0),
        desired_force="pattern",
        damping=None,
        dcm_cop_gain=(0.0, 0.0),
        landed_height_limit=None,
        cop_margin=None,
        tilt_guard=False,
        **axes,
    )


def apply_paper_preset(config: WalkingControllerConfig, name: str) -> WalkingControllerConfig:
    """``config`` with the printed laws only (``name``: one of :data:`PAPER_PRESETS`).

    Raises:
        ParameterError: ``name`` is not a paper preset.
    """
    if name not in PAPER_PRESETS:
        raise ParameterError("preset", name, f"must be one of {', '.join(PAPER_PRESETS)}")
    return dataclasses.replace(
        config,
        preset=name,
        ankle_compliance=_printed_ankle(config.ankle_compliance, name),
        landing=dataclasses.replace(
            config.landing,
            enabled=False,
            horizontal_end=1.0,
            horizontal_start=0.0,
            rise_end=None,
            fall_start=None,
        ),
        leveling=dataclasses.replace(config.leveling, enabled=False),
        com_height=dataclasses.replace(config.com_height, enabled=False),
        conformation=dataclasses.replace(config.conformation, enabled=False),
        swing_ankle=dataclasses.replace(config.swing_ankle, enabled=False),
        step_adjustment=dataclasses.replace(config.step_adjustment, enabled=False),
        step_timing=dataclasses.replace(config.step_timing, enabled=False),
        dynamics_filter=dataclasses.replace(config.dynamics_filter, enabled=False),
    )
