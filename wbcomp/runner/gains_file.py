"""Gains files: identified contact models and the LQR gains they give, as YAML.

Written by ``wbcomp identify``, read by :func:`load_gains_file`. One entry per compliance
axis, named as the Table I presets (``ankle_z``, ``ankle_roll``, ``ankle_pitch``,
``arm_joint``)::

    robot: bhr6p
    plant: builtin
    dt: 0.004
    axes:
      ankle_z:
        source: identified (z chirp 0.2-20 Hz on the builtin plant)
        model: {k1: 1.7e6, k2: 2.2e6, b: 2.4e4}     # [N/m], [N/m], [N·s/m]
        Q: [1.0, 1.0, 4.0, 1.0]                     # Table I (the paper)
        R: 500.0                                    # Table I (the paper)
        kappa: [-2.7e-4, -4.4e-2, 4.3e4, 6.7e2]     # Eqs. (12)-(14)
        poles: [[-1.0, 0.0], ...]                   # [1/s] (re, im), informative
        fit: {nrmse: 0.002, r2: 0.99999, rel_std: [1.8e-4, 2.6e-4, 4.6e-4]}

On load the gains are recomputed from ``model``, ``Q`` and ``R`` and must match
``kappa`` (a hand-edited model with stale gains is an error, not a silent mismatch).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import yaml

from ..config import ConfigBase, NonNegative, Positive
from ..control.config import PRESETS, ComplianceAxisConfig
from ..control.gains import Gains
from ..control.identification import FitResult
from ..exceptions import ConfigError

__all__ = ["GainsFile", "IdentifiedAxis", "identified_axis", "load_gains_file", "write_gains_file"]

#: Relative tolerance between the stored and the recomputed gains.
KAPPA_RTOL = 1e-6


@dataclass(frozen=True)
class ModelEntry(ConfigBase):
    """``(k1, k2, b)`` of Eq. (5): [N/m] and [N·s/m], or [N·m/rad] and [N·m·s/rad]."""

    k1: Annotated[float, Positive]
    k2: Annotated[float, Positive]
    b: Annotated[float, Positive]


@dataclass(frozen=True)
class FitEntry(ConfigBase):
    """Fit quality: NRMSE, R², relative standard errors of (k1, k2, b) (``None``: unidentified)."""

    nrmse: Annotated[float, NonNegative] | None = None
    r2: float | None = None
    rel_std: tuple[float | None, float | None, float | None] = (None, None, None)


@dataclass(frozen=True)
class IdentifiedAxis(ConfigBase):
    """One axis of a gains file.

    Attributes:
        source: Where the model comes from (identified on which plant, or another source).
        model: The viscoelastic model.
        Q: Diagonal LQR state weight (Eq. (12)).
        R: LQR input weight (Eq. (12)).
        kappa: Gains ``[κ1, κ2, κ3, κ4]`` (Eqs. (12)-(14)).
        poles: Closed-loop poles ``[re, im]`` [1/s] (informative).
        fit: Fit quality (empty unless identified).
    """

    source: str
    model: ModelEntry
    Q: tuple[float, float, float, float]
    R: Annotated[float, Positive]
    kappa: tuple[float, float, float, float]
    poles: tuple[tuple[float, float], ...] = ()
    fit: FitEntry = field(default_factory=FitEntry)

    def config(self, base: ComplianceAxisConfig) -> ComplianceAxisConfig:
        """This axis as a controller axis: ``base``'s limits and filter, this model, Q, R.

        Args:
            base: The axis to start from (e.g. the preset of the same name).
        """
        m = self.model
        return dataclasses.replace(base, k1=m.k1, k2=m.k2, b=m.b, Q=self.Q, R=self.R)

    def gains(self) -> Gains:
        """The stored gains as :class:`~wbcomp.control.gains.Gains` (``P`` not stored)."""
        poles = np.array([complex(re, im) for re, im in self.poles], dtype=complex)
        return Gains(np.array(self.kappa, dtype=float), poles, None)


@dataclass(frozen=True)
class GainsFile(ConfigBase):
    """A gains file (see the module docstring).

    Attributes:
        robot: Robot name.
        plant: The plant the models were identified on.
        dt: [s] control period of the stability analysis.
        axes: Preset name -> identified axis.
        stability: Spectral radii of the sampled loops (informative).
    """

    robot: str
    plant: str
    dt: Annotated[float, Positive]
    axes: dict[str, IdentifiedAxis] = field(default_factory=dict)
    stability: dict[str, Any] = field(default_factory=dict)

    def axis_config(self, name: str) -> ComplianceAxisConfig:
        """Axis ``name`` as a controller axis (the preset's limits, the identified model).

        Raises:
            ConfigError: ``name`` is not in the file.
        """
        if name not in self.axes:
            raise ConfigError("axes", f"no axis {name!r}; the file has {', '.join(self.axes)}")
        return self.axes[name].config(PRESETS[name])


def identified_axis(
    name: str, fit: FitResult, source: str, base: ComplianceAxisConfig | None = None
) -> IdentifiedAxis:
    """The gains-file entry of a fit: the model, ``base``'s (the preset's) Q and R, the LQR gains.

    Raises:
        ConfigError: ``name`` is not a Table I preset.
    """
    if name not in PRESETS:
        raise ConfigError("axes", f"unknown axis {name!r}; valid: {', '.join(PRESETS)}")
    base = base if base is not None else PRESETS[name]
    m = fit.model
    cfg = dataclasses.replace(base, k1=m.k1, k2=m.k2, b=m.b)
    g = cfg.gains()
    rel = tuple(None if not math.isfinite(s) else float(s) for s in fit.rel_std)
    return IdentifiedAxis(
        source=source,
        model=ModelEntry(m.k1, m.k2, m.b),
        Q=cfg.Q,
        R=cfg.R,
        kappa=(float(g.kappa[0]), float(g.kappa[1]), float(g.kappa[2]), float(g.kappa[3])),
        poles=tuple((float(z.real), float(z.imag)) for z in g.poles),
        fit=FitEntry(float(fit.nrmse), float(fit.r2), (rel[0], rel[1], rel[2])),
    )


def write_gains_file(path: str | Path, gains_file: GainsFile) -> None:
    """Write ``gains_file`` as YAML."""
    text = yaml.safe_dump(gains_file.to_dict(), sort_keys=False, default_flow_style=None)
    header = "# wbcomp gains file: identified contact models and their LQR gains\n"
    Path(path).write_text(header + text)


def load_gains_file(path: str | Path) -> GainsFile:
    """Read and check a gains file; ``.axes[name].config()`` gives a controller axis.

    Raises:
        ConfigError: Unreadable file, unknown axis name, a bad field (its dotted path
            named), or stored gains that differ from the LQR of the stored model.
    """
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError("<root>", f"cannot read a gains file: {exc}", str(path)) from exc
    out = GainsFile.from_dict(data, "", str(path))
    for name, axis in out.axes.items():
        where = f"axes.{name}"
        if name not in PRESETS:
            raise ConfigError(where, f"unknown axis; valid: {', '.join(PRESETS)}", str(path))
        try:
            g = out.axis_config(name).gains()
        except ValueError as exc:
            raise ConfigError(where, str(exc), str(path)) from exc
        if not np.allclose(axis.kappa, g.kappa, rtol=KAPPA_RTOL, atol=0.0):
            raise ConfigError(
                f"{where}.kappa",
                f"differs from the LQR of model, Q, R ({np.array2string(g.kappa, precision=6)})",
                str(path),
            )
    return out
