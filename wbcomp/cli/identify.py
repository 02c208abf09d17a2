"""``wbcomp identify``: contact models identified on the plant, and the gains they give.

For each axis: run the excitation experiment (:mod:`wbcomp.runner.excitation`) or read a
recorded series (``--from-log``), fit ``(k1, k2, b)`` of Eq. (5)
(:mod:`wbcomp.control.identification`), design the LQR gains with Table I's Q and R
(Eqs. (12)-(14)), compare with the models wbcomp uses today, and check the sampled loop
of Eq. (18) with its ḟ term (:func:`~wbcomp.control.analysis.discrete_loop_matrix`,
:func:`~wbcomp.control.analysis.discrete_loop_matrix_filtered`). Writes ``gains.yaml``
(:mod:`wbcomp.runner.gains_file`), one ``<axis>.csv`` record and one ``<axis>.png`` plot
of model vs data per axis.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import click
import numpy as np

from ..control.analysis import discrete_loop_matrix, discrete_loop_matrix_filtered
from ..control.compliance import free_space_stable
from ..control.config import PRESETS, ComplianceAxisConfig
from ..control.identification import FitResult, Record, fit_viscoelastic, load_record, save_record
from ..control.viscoelastic import ViscoelasticModel
from ..runner.gains_file import GainsFile, IdentifiedAxis, identified_axis, write_gains_file

#: Command-line axis -> (Table I preset, what p is, unit of p, unit of f).
AXES = {
    "z": ("ankle_z", "sole height", "m", "N"),
    "roll": ("ankle_roll", "sole roll", "rad", "N·m"),
    "pitch": ("ankle_pitch", "sole pitch", "rad", "N·m"),
    "arm": ("arm_joint", "shoulder pitch", "rad", "N·m"),
}
#: Where a task's controller configuration takes each axis' model.
TASK_KEY = {
    "ankle_z": "ankle_compliance.z",
    "ankle_roll": "ankle_compliance.roll",
    "ankle_pitch": "ankle_compliance.pitch",
    "arm_joint": "arm_compliance.axis",
}
#: Source of the model each preset uses today.
TODAY_SOURCE = {
    "ankle_z": "wbcomp's estimate",
    "ankle_roll": "the public BHR code base",
    "ankle_pitch": "the public BHR code base",
    "arm_joint": "the public BHR code base",
}


class LoopRadii(NamedTuple):
    """Spectral radii of the sampled loop of Eq. (18) (< 1: stable).

    Attributes:
        exact: ḟ exact (:func:`discrete_loop_matrix`).
        difference: ḟ by forward difference and the axis' low-pass.
        no_rate: without the ḟ term (κ2 = 0; what the rate deadband leaves).
    """

    exact: float
    difference: float
    no_rate: float


def loop_radii(plant: ViscoelasticModel, kappa: np.ndarray, dt: float, cutoff: float) -> LoopRadii:
    """Spectral radii of the sampled loop of gains ``kappa`` on ``plant`` (period ``dt`` [s])."""

    def radius(M: np.ndarray) -> float:
        return float(np.max(np.abs(np.linalg.eigvals(M))))

    no_rate = np.array(kappa, dtype=float)
    no_rate[1] = 0.0
    return LoopRadii(
        radius(discrete_loop_matrix(plant, kappa, dt)),
        radius(discrete_loop_matrix_filtered(plant, kappa, dt, cutoff)),
        radius(discrete_loop_matrix(plant, no_rate, dt)),
    )


def _units(axis: str) -> tuple[str, str]:
    _, _, p, f = AXES[axis]
    return f"{f}/{p}", f"{f}·s/{p}"


def _model_line(label: str, m: ViscoelasticModel, axis: str, extra: str = "") -> str:
    k, b = _units(axis)
    return (
        f"  {label:<13}k1 = {m.k1:.4g}, k2 = {m.k2:.4g} {k}, b = {m.b:.4g} {b}"
        f"  (static {m.static_stiffness:.4g} {k}, relaxation {m.relaxation_rate:.4g} 1/s){extra}"
    )


def _kappa(k: Sequence[float] | np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.4e}" for v in k) + "]"


def _block(axis: str, fit: FitResult, entry: IdentifiedAxis, dt: float) -> tuple[str, dict]:
    """The report of one axis and its stability numbers."""
    name, what, p_unit, f_unit = AXES[axis]
    today: ComplianceAxisConfig = PRESETS[name]
    m, m0 = fit.model, today.model()
    g0 = today.gains().kappa
    kappa = np.array(entry.kappa)
    cutoff = today.derivative.cutoff
    rows = {
        "today_gains_on_today_model": loop_radii(m0, g0, dt, cutoff),
        "today_gains_on_identified": loop_radii(m, g0, dt, cutoff),
        "identified_gains_on_identified": loop_radii(m, kappa, dt, cutoff),
    }
    rel = ", ".join(f"{s * 100:.2g} %" for s in fit.rel_std)
    bound = f"; on a search bound: {', '.join(fit.at_bound)}" if fit.at_bound else ""
    q = ", ".join(f"{w:g}" for w in entry.Q)
    lines = [
        f"{axis} -> {name}: p = {what} [{p_unit}], f [{f_unit}],"
        f" {fit.record.t.size} samples at {fit.record.period * 1e3:.3g} ms",
        _model_line("identified", m, axis),
        f"  {'fit':<13}NRMSE {fit.nrmse * 100:.3g} %, R² {fit.r2:.6f};"
        f" rel. std of (k1, k2, b): {rel}{bound}",
        _model_line("today", m0, axis, f"  [{TODAY_SOURCE[name]}]"),
        f"  {'ratio':<13}static stiffness identified / today:"
        f" {m.static_stiffness / m0.static_stiffness:.4g}x",
        f"  gains (Q = diag({q}), R = {entry.R:g}: Table I, the paper)",
        f"    identified  κ = {_kappa(kappa)}",
        f"    today       κ = {_kappa(g0)}",
        f"  sampled loop of Eq. (18), T = {dt * 1e3:g} ms, spectral radius (< 1: stable)",
        f"    {'':<34}{'exact ḟ':>10}{f'ḟ by diff. ({cutoff:g} Hz)':>24}{'no ḟ term':>12}",
    ]
    for label, r in rows.items():
        text = label.replace("_", " ")
        lines.append(f"    {text:<34}{r.exact:>10.4g}{r.difference:>24.4g}{r.no_rate:>12.4g}")
    alone = bool(free_space_stable(kappa, dt))
    lines += [
        "  controller alone (free space, Eq. (16)) with the identified gains: "
        + ("stable" if alone else "UNSTABLE (ComplianceController refuses these gains)"),
        f"  in a task   controller.config.{TASK_KEY[name]}:"
        f" {{k1: {m.k1:.6g}, k2: {m.k2:.6g}, b: {m.b:.6g}}}",
    ]
    stability = {k: dict(r._asdict()) for k, r in rows.items()}
    return "\n".join(lines), stability


def _plot(path: Path, axis: str, fit: FitResult) -> None:
    """Model vs data of one axis (matplotlib, Agg): p(t), f(t) with the model, residual."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    _, what, p_unit, f_unit = AXES[axis]
    rec = fit.record
    fig = Figure(figsize=(11, 7), layout="constrained")
    FigureCanvasAgg(fig)
    ax_p, ax_f, ax_r = fig.subplots(3, 1, sharex=True)
    ax_p.plot(rec.t, rec.p, lw=0.8)
    ax_p.set(ylabel=f"p [{p_unit}]", title=f"{axis}: {what}, commanded")
    ax_f.plot(rec.t, rec.f, lw=0.8, label="measured")
    ax_f.plot(rec.t, fit.f_model, lw=0.8, ls="--", label="model, Eq. (5)")
    m = fit.model
    ax_f.set(
        ylabel=f"f [{f_unit}]",
        title=f"k1 = {m.k1:.4g}, k2 = {m.k2:.4g}, b = {m.b:.4g}; NRMSE {fit.nrmse * 100:.3g} %",
    )
    ax_f.legend(fontsize=8)
    ax_r.plot(rec.t, rec.f - fit.f_model, lw=0.8, color="C3")
    ax_r.set(xlabel="t [s]", ylabel=f"residual [{f_unit}]")
    for ax in (ax_p, ax_f, ax_r):
        ax.grid(True, alpha=0.3)
    fig.savefig(str(path), dpi=110)


def _experiment(
    robot: Any, axis: str, side: str, overrides: Sequence[str]
) -> tuple[Record, str, float]:
    """Run the excitation of ``axis`` on the plant ``sim.backend``: record, source, period [s]."""
    from ..runner.excitation import ExcitationConfig, run_excitation
    from ..runner.task import apply_overrides

    base = ExcitationConfig(axis=axis, side=side)  # type: ignore[arg-type]
    cfg = ExcitationConfig.from_dict(apply_overrides(base.to_dict(), list(overrides)), "", "--set")
    record = run_excitation(robot, cfg)
    f0, f1 = cfg.f_start, cfg.f_end
    signal = f"chirp {f0:g}-{f1:g} Hz" if cfg.signal == "chirp" else f"steps at {f0:g} Hz"
    plant = cfg.sim.backend
    source = f"identified ({axis}, {side}, {signal}, {cfg.duration:g} s, {plant} plant)"
    return record, source, cfg.sim.dt


@click.command("identify")
@click.option(
    "--axis",
    "-a",
    "axes",
    multiple=True,
    type=click.Choice(list(AXES)),
    help="Axes to identify (repeatable); default: all. With --from-log: the log's axis.",
)
@click.option("--robot", default="bhr6p", show_default=True, help="Robot name.")
@click.option("--side", type=click.Choice(["left", "right"]), default="left", show_default=True)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("identify"),
    show_default=True,
    help="Folder for gains.yaml, the records (<axis>.csv) and the plots (<axis>.png).",
)
@click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="Override an excitation setting (repeatable), e.g. signal=steps, duration=12.",
)
@click.option(
    "--backend",
    type=click.Choice(["builtin", "mujoco"]),
    default="builtin",
    show_default=True,
    help="The plant the excitation runs on: the built-in simulator or MuJoCo.",
)
@click.option(
    "--from-log",
    "log_file",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    default=None,
    help="Fit a recorded series (CSV with columns t,p,f or NPZ) instead of running the plant.",
)
@click.option(
    "--dt",
    type=click.FloatRange(min=0.0, min_open=True),
    default=None,
    help="Control period T [s] of the loop analysis (default: the record's period).",
)
def identify(
    axes: tuple[str, ...],
    robot: str,
    side: str,
    out_dir: Path,
    overrides: tuple[str, ...],
    backend: str,
    log_file: Path | None,
    dt: float | None,
) -> None:
    """Identify (k1, k2, b) of Eq. (5) per axis and write their LQR gains (Table I's Q, R).

    Prints the identified models with their fit errors next to the models wbcomp uses
    today (k1 = 1000, k2 = 500, b = 100 from the public BHR code base; the ankle z model,
    wbcomp's estimate), the gains each gives, and the spectral radius of the sampled
    loop of Eq. (18) with and without its ḟ term.
    """
    if log_file is not None and len(axes) != 1:
        raise click.UsageError("--from-log needs exactly one --axis (the log's axis)")
    names = list(axes) if axes else list(AXES)
    overrides = (f"sim.backend={backend}", *overrides)
    out_dir.mkdir(parents=True, exist_ok=True)
    loaded = None
    if log_file is None:
        from ..robot import load_robot

        loaded = load_robot(robot)
    entries: dict[str, IdentifiedAxis] = {}
    stability: dict[str, Any] = {}
    blocks = []
    period = None
    for axis in names:
        if log_file is not None:
            record, source = load_record(log_file), f"identified ({axis}, log {log_file.name})"
            period = float(f"{record.period:.12g}")
        else:
            record, source, period = _experiment(loaded, axis, side, overrides)
        fit = fit_viscoelastic(record)
        period = dt if dt is not None else period
        name = AXES[axis][0]
        entries[name] = identified_axis(name, fit, source)
        text, stability[name] = _block(axis, fit, entries[name], period)
        blocks.append(text)
        save_record(out_dir / f"{axis}.csv", record)
        _plot(out_dir / f"{axis}.png", axis, fit)
    plant = backend if log_file is None else f"log {log_file.name}"
    assert period is not None  # at least one axis ran
    gains_file = GainsFile(robot, plant, period, entries, stability)
    write_gains_file(out_dir / "gains.yaml", gains_file)
    click.echo("\n\n".join(blocks))
    click.echo(f"\nwrote {out_dir / 'gains.yaml'} and the records and plots in {out_dir}")


__all__ = ["AXES", "TASK_KEY", "TODAY_SOURCE", "LoopRadii", "identify", "loop_radii"]
