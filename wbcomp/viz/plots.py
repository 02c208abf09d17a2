"""Paper-style plots of a run: ``DIR/plots/*.png`` from the runner's log.

Every run with an output folder gets them (:func:`write_run_plots` is registered as the
runner's ``"plots"`` output writer) and ``wbcomp plot DIR`` redraws them from
``DIR/log.npz`` (:func:`plot_run_dir`). Which figures are drawn depends on the keys the
log holds, so any controller gets the figures its log supports:

``contact_forces.png``
    Norm of the total contact force on each body that touched something (soles, knees,
    hands, chest) and their sum [N]. Always drawn.
``torso_tilt.png``
    True torso roll, pitch and tilt [deg] from the ground truth, with the controller's IMU
    estimates (``torso_tilt``, ``fall/tilt``) when logged. Always drawn.
``feet.png`` (Fig. 7)
    Per foot: measured vs desired F_z [N], τ_r and τ_p [N·m] and the ankle compliance
    offsets Δz [mm], Δθ_r, Δθ_p [deg] (``ctrl/.../fz_des``, ``fz_meas``, ``tau_des``,
    ``tau_meas``, ``offset``); without them, the F/T sensor readings.
``com_dcm_vrp.png``
    CoM (true, estimated, desired, commanded), DCM and VRP (measured vs desired) and the
    measured ZMP along x and y [m], and the tracking errors [mm].
``hand_height.png`` (Fig. 8)
    Estimated hand heights (``arm/hand_height``, from the IMU and the encoders) vs the
    true heights of the hand frames above the ground and above the knees [m].
``arm_impact.png`` (Fig. 8)
    Virtual impact force of Eq. (32) (``arm/force``) vs the true hand contact force [N].
``arm_joints.png`` (Fig. 8)
    Arm joint compliance offsets Δq [deg] and the torques τ = Jᵀ F of Eq. (30) [N·m].

Controller keys are found by their last name, with or without a prefix (``ctrl/fz_des``
or ``ctrl/walking/fz_des`` of a wrapped controller). A series of the wrong shape is left
out; a figure without data is skipped (see :class:`PlotReport`). Rendering uses
matplotlib's Agg canvas directly (no pyplot, no global backend change), imported only
when a figure is drawn.

Example::

    from wbcomp.viz.plots import plot_run_dir
    report = plot_run_dir("runs/walk")          # runs/walk/plots/*.png from runs/walk/log.npz
    sorted(report.written)
"""

from __future__ import annotations

import json
import math
import warnings
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ..exceptions import ParameterError

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "PLOTS",
    "PlotReport",
    "PlotStyle",
    "RunLogView",
    "plot_run",
    "plot_run_dir",
    "write_run_plots",
]

SIDES = ("left", "right")
ARM_JOINTS = ("shoulder pitch", "shoulder roll", "elbow pitch")


@dataclass(frozen=True)
class PlotStyle:
    """Look of the figures.

    Attributes:
        dpi: Resolution [dots per inch].
        width: Figure width [in].
        row_height: Height of one row of axes [in].
        measured: Line style of measured / true signals.
        desired: Line style of desired / reference signals.
        line_width: Line width [pt].
    """

    dpi: float = 100.0
    width: float = 12.0
    row_height: float = 2.1
    measured: str = "-"
    desired: str = "--"
    line_width: float = 1.1

    def __post_init__(self) -> None:
        for name in ("dpi", "width", "row_height", "line_width"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(name, value, "must be finite and > 0")


class PlotReport(NamedTuple):
    """What :func:`plot_run` did.

    Attributes:
        written: Plot name -> PNG file.
        skipped: Plot name -> why it was not drawn (missing log keys).
        failed: Plot name -> error message (only when not ``strict``).
    """

    written: dict[str, Path]
    skipped: dict[str, str]
    failed: dict[str, str]


# ------------------------------------------------------------------------------ log access
class RunLogView:
    """Shape-checked access to the series of a run log (``log.npz`` as a mapping).

    Args:
        log: Key -> array (the runner's log; see :mod:`wbcomp.runner.log`).
        ground_height: [m] height of the flat ground (for heights above the ground).
        events: Extra name -> time [s] to mark on every figure (None: not happened).

    Raises:
        ParameterError: The log has no time vector ``t``.
    """

    def __init__(
        self,
        log: Mapping[str, Any],
        ground_height: float = 0.0,
        events: Mapping[str, float | None] | None = None,
    ) -> None:
        if "t" not in log:
            raise ParameterError("log", sorted(log)[:6], "has no 't' entry (not a run log?)")
        self.log = log
        self.t = np.asarray(log["t"], dtype=float).reshape(-1)
        self.n = self.t.size
        self.ground_height = float(ground_height)
        self._events = {k: float(v) for k, v in (events or {}).items() if v is not None}
        self._ctrl = sorted((k for k in log if k.startswith("ctrl/")), key=lambda k: (len(k), k))

    def get(self, key: str, shape: tuple[int, ...] = ()) -> np.ndarray | None:
        """Series ``key`` as floats of shape ``(n, *shape)``, or None if absent or misshapen."""
        if key not in self.log:
            return None
        try:
            arr = np.asarray(self.log[key], dtype=float)
        except (TypeError, ValueError):
            return None
        if arr.shape != (self.n, *shape):
            return None
        return arr

    def ctrl_key(self, name: str) -> str | None:
        """Log key of controller info ``name`` (``ctrl/name`` or ``ctrl/<prefix>/name``)."""
        suffix = "/" + name
        for key in self._ctrl:
            if key == "ctrl" + suffix or key.endswith(suffix):
                return key
        return None

    def ctrl(self, name: str, shape: tuple[int, ...] = ()) -> np.ndarray | None:
        """Controller series ``name`` of shape ``(n, *shape)``, or None."""
        key = self.ctrl_key(name)
        return None if key is None else self.get(key, shape)

    def bodies(self) -> list[str]:
        """Contact bodies with a logged force, in log order (``meta/body_names`` first)."""
        names = [str(b) for b in np.asarray(self.log.get("meta/body_names", [])).reshape(-1)]
        found = {k.split("/")[2] for k in self.log if k.startswith("gt/contact/")}
        return [b for b in names if b in found] + sorted(found - set(names))

    def events(self) -> dict[str, float]:
        """Times of events to mark on every figure [s]: ``"fall detected"`` and the extras."""
        out: dict[str, float] = {}
        detected = self.ctrl("fall/detected")
        if detected is not None:
            hits = np.flatnonzero(np.nan_to_num(detected) > 0.5)
            if hits.size:
                out["fall detected"] = float(self.t[hits[0]])
        out.update(self._events)
        return out


def _finite(*arrays: np.ndarray | None) -> bool:
    return any(a is not None and np.isfinite(a).any() for a in arrays)


# ------------------------------------------------------------------------------ drawing helpers
class _Canvas:
    """A figure of ``rows`` x ``cols`` axes sharing the time axis."""

    def __init__(self, style: PlotStyle, rows: int, cols: int, title: str) -> None:
        from matplotlib.figure import Figure

        self.style = style
        width, height = style.width, max(3.4, 1.0 + style.row_height * rows)
        self.fig: Figure = Figure(figsize=(width, height), dpi=style.dpi)
        # Fixed margins [in] (constrained layout would double the drawing time).
        left, right, top, bottom, gap_x, gap_y = 0.85, 0.2, 0.75, 0.5, 0.9, 0.25
        axis_w = (width - left - right - gap_x * (cols - 1)) / cols
        axis_h = (height - top - bottom - gap_y * (rows - 1)) / rows
        grid = self.fig.subplots(
            rows,
            cols,
            sharex=True,
            squeeze=False,
            gridspec_kw={
                "left": left / width,
                "right": 1 - right / width,
                "top": 1 - top / height,
                "bottom": bottom / height,
                "wspace": gap_x / axis_w,
                "hspace": gap_y / axis_h,
            },
        )
        self.axes: list[list[Axes]] = [list(r) for r in grid]
        self.fig.suptitle(title, fontsize=11, y=1 - 0.12 / height, va="top")
        for ax in grid[-1]:
            ax.set_xlabel("t [s]")
        for row in grid:
            for ax in row:
                ax.grid(True, alpha=0.3)
                ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4), useOffset=False)

    def line(
        self,
        ax: Axes,
        t: np.ndarray,
        y: np.ndarray | None,
        label: str,
        *,
        desired: bool = False,
        **kw: Any,
    ) -> None:
        if y is None or not np.isfinite(y).any():
            return
        s = self.style
        ax.plot(t, y, s.desired if desired else s.measured, lw=s.line_width, label=label, **kw)

    def finish(self, t: np.ndarray, events: Mapping[str, float]) -> Figure:
        for row in self.axes:
            for ax in row:
                for i, (name, te) in enumerate(events.items()):
                    ax.axvline(te, color=("k", "C3", "C5")[i % 3], lw=0.9, ls=":", label=name)
                if ax.lines:
                    ax.legend(fontsize=7, loc="best", ncols=2)
                if t.size > 1:
                    ax.set_xlim(t[0], t[-1])
        return self.fig


def _peak(y: np.ndarray | None) -> float:
    """Largest finite ``|y|`` (0 if none)."""
    if y is None or not np.isfinite(y).any():
        return 0.0
    return float(np.nanmax(np.abs(np.where(np.isfinite(y), y, np.nan))))


def _shade_swing(ax: Axes, t: np.ndarray, fz_des: np.ndarray | None) -> None:
    """Grey spans where a foot is planned in the air (desired F_z ≈ 0)."""
    if fz_des is None or t.size < 2:
        return
    air = np.nan_to_num(fz_des, nan=1.0) < 1.0
    if not air.any():
        return
    edges = np.flatnonzero(np.diff(np.concatenate([[0], air.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2], strict=True):
        ax.axvspan(t[a], t[min(b, t.size - 1)], color="0.85", alpha=0.5, lw=0)


def _torso_angles(R: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roll, pitch (heading frame, ZYX) and tilt [rad] of rotation matrices (n, 3, 3)."""
    r20, r21, r22 = R[:, 2, 0], R[:, 2, 1], R[:, 2, 2]
    roll = np.arctan2(r21, r22)
    pitch = np.arctan2(-r20, np.hypot(r21, r22))
    tilt = np.arccos(np.clip(r22, -1.0, 1.0))
    return roll, pitch, tilt


# ------------------------------------------------------------------------------ figures
PlotFunction = Callable[[RunLogView, PlotStyle, str], "Figure | str"]


def _contact_forces(lg: RunLogView, style: PlotStyle, title: str) -> Figure | str:
    forces: dict[str, np.ndarray] = {}
    for body in lg.bodies():
        f = lg.get(f"gt/contact/{body}/force", (3,))
        if f is not None:
            forces[body] = f
    if not forces:
        return "no gt/contact/<body>/force in the log"
    norms = {b: np.linalg.norm(f, axis=1) for b, f in forces.items()}
    idle = [b for b, v in norms.items() if not (np.nan_to_num(v) > 1.0).any()]
    total = np.linalg.norm(np.sum(list(forces.values()), axis=0), axis=1)
    # Impacts can be 10-50x the weight: then a second row zooms on the supporting forces.
    loaded = total[np.isfinite(total) & (total > 1.0)]
    typical = float(np.median(loaded)) if loaded.size else 0.0
    zoom = typical > 0.0 and _peak(total) > 4.0 * typical
    c = _Canvas(style, 2 if zoom else 1, 1, f"{title}contact forces by body")
    for r, row in enumerate(c.axes):
        ax = row[0]
        for b, v in norms.items():
            if b not in idle:
                c.line(ax, lg.t, v, b)
        c.line(ax, lg.t, total, "total", desired=True, color="k")
        ax.set_ylabel("|F| [N]" if r == 0 else "|F| [N] (zoom)")
        if r == 1:
            ax.set_ylim(0.0, 2.5 * typical)
    if idle:
        c.axes[0][0].set_title(f"no contact: {', '.join(idle)}", fontsize=8, loc="right")
    return c.finish(lg.t, lg.events())


def _torso_tilt(lg: RunLogView, style: PlotStyle, title: str) -> Figure | str:
    R = lg.get("gt/torso_orientation", (3, 3))
    est = lg.ctrl("torso_tilt", (2,))
    fall = lg.ctrl("fall/tilt")
    if R is None and est is None and fall is None:
        return "no gt/torso_orientation, ctrl/torso_tilt or ctrl/fall/tilt in the log"
    c = _Canvas(style, 1, 1, f"{title}torso tilt")
    ax = c.axes[0][0]
    deg = np.degrees
    if R is not None:
        roll, pitch, tilt = _torso_angles(R)
        c.line(ax, lg.t, deg(roll), "roll (true)", color="C0")
        c.line(ax, lg.t, deg(pitch), "pitch (true)", color="C1")
        c.line(ax, lg.t, deg(tilt), "tilt from vertical (true)", color="k", alpha=0.6)
    if est is not None:
        c.line(ax, lg.t, deg(est[:, 0]), "roll (IMU estimate)", desired=True, color="C0")
        c.line(ax, lg.t, deg(est[:, 1]), "pitch (IMU estimate)", desired=True, color="C1")
    if fall is not None:
        c.line(ax, lg.t, deg(fall), "forward pitch (fall detector)", desired=True, color="C3")
    ax.set_ylabel("angle [deg]")
    return c.finish(lg.t, lg.events())


def _feet(lg: RunLogView, style: PlotStyle, title: str) -> Figure | str:
    fz_des, fz_meas = lg.ctrl("fz_des", (2,)), lg.ctrl("fz_meas", (2,))
    tau_des, tau_meas = lg.ctrl("tau_des", (2, 2)), lg.ctrl("tau_meas", (2, 2))
    offset = lg.ctrl("offset", (2, 3))
    sensor_f = [lg.get(f"obs/ft/{s}/force", (3,)) for s in ("l_ft", "r_ft")]
    sensor_t = [lg.get(f"obs/ft/{s}/torque", (3,)) for s in ("l_ft", "r_ft")]
    from_ctrl = _finite(fz_des, fz_meas, tau_des, tau_meas, offset)
    if not from_ctrl and not _finite(*sensor_f, *sensor_t):
        return "no foot wrenches (ctrl/fz_meas, ctrl/tau_meas, obs/ft/...) in the log"
    rows = 3 + (2 if _finite(offset) else 0)
    what = "ankle wrenches and compliance offsets" if _finite(offset) else "foot wrenches"
    shade = ", grey: planned unloaded" if _finite(fz_des) else ""
    c = _Canvas(style, rows, 2, f"{title}{what} (measured solid, desired dashed{shade})")
    t = lg.t
    for i, side in enumerate(SIDES):
        col = [row[i] for row in c.axes]
        for ax in col:
            _shade_swing(ax, t, None if fz_des is None else fz_des[:, i])
        col[0].set_title(f"{side} foot", fontsize=10)
        if from_ctrl:
            c.line(col[0], t, None if fz_meas is None else fz_meas[:, i], r"$F_z$", color="C0")
            c.line(
                col[0],
                t,
                None if fz_des is None else fz_des[:, i],
                r"$F_z^d$",
                desired=True,
                color="C0",
            )
            for j, (ax, name) in enumerate(zip(col[1:3], ("r", "p"), strict=True)):
                c.line(
                    ax,
                    t,
                    None if tau_meas is None else tau_meas[:, i, j],
                    rf"$\tau_{name}$",
                    color="C1",
                )
                c.line(
                    ax,
                    t,
                    None if tau_des is None else tau_des[:, i, j],
                    rf"$\tau_{name}^d$",
                    desired=True,
                    color="C1",
                )
        else:
            f, tq = sensor_f[i], sensor_t[i]
            c.line(col[0], t, None if f is None else f[:, 2], r"$F_z$ (F/T sensor)", color="C0")
            c.line(
                col[1], t, None if tq is None else tq[:, 0], r"$\tau_x$ (F/T sensor)", color="C1"
            )
            c.line(
                col[2], t, None if tq is None else tq[:, 1], r"$\tau_y$ (F/T sensor)", color="C1"
            )
        col[0].set_ylabel(r"$F_z$ [N]")
        col[1].set_ylabel(r"$\tau_r$ [N·m]")
        col[2].set_ylabel(r"$\tau_p$ [N·m]")
        if offset is not None and rows == 5:
            c.line(col[3], t, 1e3 * offset[:, i, 0], r"$\Delta z$", color="C2")
            col[3].set_ylabel(r"$\Delta z$ [mm]")
            c.line(col[4], t, np.degrees(offset[:, i, 1]), r"$\Delta\theta_r$", color="C3")
            c.line(col[4], t, np.degrees(offset[:, i, 2]), r"$\Delta\theta_p$", color="C4")
            col[4].set_ylabel(r"$\Delta\theta$ [deg]")
    return c.finish(t, lg.events())


def _com_dcm_vrp(lg: RunLogView, style: PlotStyle, title: str) -> Figure | str:
    get = lg.ctrl
    com_des, com_cmd, com_meas = get("com_des", (3,)), get("com_cmd", (3,)), get("com_meas", (3,))
    dcm_des, dcm_meas = get("dcm_des", (3,)), get("dcm_meas", (3,))
    vrp_des, vrp_meas, zmp = get("vrp_des", (3,)), get("vrp_meas", (3,)), get("zmp_meas", (3,))
    if not _finite(com_des, com_cmd, dcm_des, dcm_meas, vrp_des, vrp_meas):
        return "no CoM/DCM/VRP references (ctrl/com_des, dcm_des, vrp_des...) in the log"
    com_true = lg.get("gt/com", (3,))
    c = _Canvas(style, 4, 2, f"{title}CoM, DCM and VRP (measured solid, desired dashed)")
    t = lg.t

    def col(a: np.ndarray | None, i: int) -> np.ndarray | None:
        return None if a is None else a[:, i]

    for i, axis in enumerate("xy"):
        ax_com, ax_dcm, ax_vrp, ax_err = (row[i] for row in c.axes)
        c.line(ax_com, t, col(com_true, i), "CoM (true)", color="k", alpha=0.6)
        c.line(ax_com, t, col(com_meas, i), "CoM (estimated)", color="C0")
        c.line(ax_com, t, col(com_des, i), r"CoM$^d$", desired=True, color="C0")
        c.line(ax_com, t, col(com_cmd, i), r"CoM$^*$ (stabilized)", desired=True, color="C2")
        c.line(ax_dcm, t, col(dcm_meas, i), "DCM", color="C1")
        c.line(ax_dcm, t, col(dcm_des, i), r"DCM$^d$", desired=True, color="C1")
        c.line(ax_vrp, t, col(vrp_meas, i), "VRP", color="C3")
        c.line(ax_vrp, t, col(vrp_des, i), r"VRP$^d$", desired=True, color="C3")
        c.line(ax_vrp, t, col(zmp, i), "ZMP (measured)", color="C4", alpha=0.7)
        for name, meas, des, colour in (
            ("DCM", dcm_meas, dcm_des, "C1"),
            ("VRP", vrp_meas, vrp_des, "C3"),
            ("CoM", com_meas, com_des, "C0"),
        ):
            if meas is not None and des is not None:
                c.line(
                    ax_err,
                    t,
                    1e3 * (meas[:, i] - des[:, i]),
                    rf"{name} $-$ {name}$^d$",
                    color=colour,
                )
        if com_cmd is not None and com_des is not None:
            c.line(
                ax_err,
                t,
                1e3 * (com_cmd[:, i] - com_des[:, i]),
                r"CoM offset $\Delta x_c$",
                desired=True,
                color="C2",
            )
        ax_com.set_title(f"{axis} (world)", fontsize=10)
        ax_com.set_ylabel(f"CoM {axis} [m]")
        ax_dcm.set_ylabel(f"DCM {axis} [m]")
        ax_vrp.set_ylabel(f"VRP/ZMP {axis} [m]")
        ax_err.set_ylabel("error [mm]")
    return c.finish(t, lg.events())


def _hand_heights_true(lg: RunLogView) -> tuple[list[np.ndarray | None], list[np.ndarray | None]]:
    knees = [lg.get(f"gt/frames/{k}", (3,)) for k in ("l_knee", "r_knee")]
    knee_z = None if any(k is None for k in knees) else 0.5 * (knees[0][:, 2] + knees[1][:, 2])  # type: ignore[index]
    above_knees: list[np.ndarray | None] = []
    above_ground: list[np.ndarray | None] = []
    for hand in ("l_hand", "r_hand"):
        p = lg.get(f"gt/frames/{hand}", (3,))
        above_knees.append(None if p is None or knee_z is None else p[:, 2] - knee_z)
        above_ground.append(None if p is None else p[:, 2] - lg.ground_height)
    return above_knees, above_ground


def _hand_height(lg: RunLogView, style: PlotStyle, title: str) -> Figure | str:
    est = lg.ctrl("arm/hand_height", (2,))
    if est is None or not np.isfinite(est).any():
        return "no arm compliance state (ctrl/arm/hand_height) in the log"
    rate = lg.ctrl("arm/hand_rate", (2,))
    above_knees, above_ground = _hand_heights_true(lg)
    rows = 2 if _finite(rate) else 1
    c = _Canvas(style, rows, 2, f"{title}hand height, estimated (IMU + encoders) vs true")
    t = lg.t
    for i, side in enumerate(SIDES):
        ax = c.axes[0][i]
        ax.set_title(f"{side} hand", fontsize=10)
        c.line(ax, t, above_ground[i], "true, above the ground", color="k", alpha=0.8)
        c.line(ax, t, above_knees[i], "true, above the knees", color="0.6", alpha=0.8)
        c.line(ax, t, est[:, i], "estimated (IMU + encoders)", desired=True, color="C0")
        ax.set_ylabel(r"$h_{hand}$ [m]")
        if rows == 2 and rate is not None:
            ax = c.axes[1][i]
            c.line(ax, t, rate[:, i], r"estimated $\dot h_{hand}$", desired=True, color="C1")
            ax.set_ylabel(r"$\dot h_{hand}$ [m/s]")
    return c.finish(t, lg.events())


def _arm_impact(lg: RunLogView, style: PlotStyle, title: str) -> Figure | str:
    force = lg.ctrl("arm/force", (2,))
    if force is None or not np.isfinite(force).any():
        return "no virtual impact force (ctrl/arm/force) in the log"
    c = _Canvas(style, 1, 2, f"{title}virtual impact force (Eq. 32) vs true hand contact force")
    t = lg.t
    for i, (side, body) in enumerate(zip(SIDES, ("l_hand", "r_hand"), strict=True)):
        ax = c.axes[0][i]
        ax.set_title(f"{side} hand", fontsize=10)
        true = lg.get(f"gt/contact/{body}/force", (3,))
        c.line(
            ax, t, None if true is None else true[:, 2], r"true contact $F_z$", color="k", alpha=0.7
        )
        c.line(ax, t, force[:, i], "virtual impact F (estimated)", desired=True, color="C3")
        ax.set_ylabel("force [N]")
        top_true = _peak(None if true is None else true[:, 2])
        top_est = _peak(force[:, i])
        if top_est > 20.0 * max(top_true, 1.0) or top_true > 20.0 * max(top_est, 1.0):
            ax.set_yscale("symlog", linthresh=100.0)  # both visible despite the scale gap
            ax.set_ylabel("force [N] (symlog)")
    return c.finish(t, lg.events())


def _arm_joints(lg: RunLogView, style: PlotStyle, title: str) -> Figure | str:
    offsets, torque = lg.ctrl("arm/offsets", (6,)), lg.ctrl("arm/torque", (6,))
    if not _finite(offsets, torque):
        return "no arm joint offsets or torques (ctrl/arm/offsets, ctrl/arm/torque) in the log"
    pairs = (("offsets", offsets), ("torque", torque))
    rows = [(name, a) for name, a in pairs if a is not None and np.isfinite(a).any()]
    c = _Canvas(style, len(rows), 2, f"{title}arm joint compliance (Eqs. 30-31)")
    t = lg.t
    for r, (name, a) in enumerate(rows):
        for i, side in enumerate(SIDES):
            ax = c.axes[r][i]
            if r == 0:
                ax.set_title(f"{side} arm", fontsize=10)
            for j, joint in enumerate(ARM_JOINTS):
                y = a[:, 3 * i + j]
                c.line(ax, t, np.degrees(y) if name == "offsets" else y, joint, color=f"C{j}")
            ax.set_ylabel(r"$\Delta q$ [deg]" if name == "offsets" else r"$\tau = J^T F$ [N·m]")
    return c.finish(t, lg.events())


#: Plot name -> (function, one-line description); drawn in this order.
PLOTS: dict[str, tuple[PlotFunction, str]] = {
    "contact_forces": (_contact_forces, "contact force norm by body"),
    "torso_tilt": (_torso_tilt, "torso roll, pitch and tilt, true and estimated"),
    "feet": (_feet, "Fig. 7: measured vs desired F_z, τ_r, τ_p and offsets Δz, Δθ_r, Δθ_p"),
    "com_dcm_vrp": (_com_dcm_vrp, "CoM, DCM and VRP vs desired, tracking errors"),
    "hand_height": (_hand_height, "Fig. 8: estimated vs true hand height"),
    "arm_impact": (_arm_impact, "Fig. 8: virtual impact force vs true hand force"),
    "arm_joints": (_arm_joints, "Fig. 8: arm joint offsets and torques"),
}


# ------------------------------------------------------------------------------ entry points
def plot_run(
    log: Mapping[str, Any],
    out_dir: str | Path,
    *,
    title: str | None = None,
    ground_height: float = 0.0,
    events: Mapping[str, float | None] | None = None,
    only: Iterable[str] | None = None,
    style: PlotStyle | None = None,
    strict: bool = False,
) -> PlotReport:
    """Draw the figures a run log supports into ``out_dir/<name>.png``.

    Args:
        log: The run log (key -> array, as in ``log.npz``).
        out_dir: Folder for the PNG files (created).
        title: Prefix of every figure title (e.g. the task name).
        ground_height: [m] flat ground height (for the hand heights above the ground).
        events: Name -> time [s] to mark on every figure (e.g. ``{"fallen": 2.1}``); the
            fall detection of a fall controller is marked without asking.
        only: Names of the plots to draw (default: all of :data:`PLOTS`).
        style: Figure look.
        strict: Re-raise a drawing error instead of recording it in ``failed``.

    Returns:
        The :class:`PlotReport`.

    Raises:
        ParameterError: ``log`` has no ``t`` entry, or ``only`` names an unknown plot.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    style = style or PlotStyle()
    names = list(PLOTS) if only is None else list(only)
    unknown = [n for n in names if n not in PLOTS]
    if unknown:
        raise ParameterError("only", unknown, f"unknown plot; valid: {', '.join(PLOTS)}")
    lg = RunLogView(log, ground_height, events)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    prefix = f"{title}: " if title else ""
    report = PlotReport({}, {}, {})
    for name in names:
        func = PLOTS[name][0]
        try:
            fig = func(lg, style, prefix)
            if isinstance(fig, str):
                report.skipped[name] = fig
                continue
            path = out / f"{name}.png"
            FigureCanvasAgg(fig).print_png(str(path), metadata={"Software": "wbcomp"})
            report.written[name] = path
        except Exception as exc:  # one broken figure must not lose the others
            if strict:
                raise
            report.failed[name] = f"{type(exc).__name__}: {exc}"
    return report


def _run_events(metrics: Mapping[str, Any]) -> dict[str, float | None]:
    """Events of the runner's metrics to mark: the fall time."""
    t = metrics.get("fall_time_s")
    return {"fallen": float(t)} if isinstance(t, int | float) else {}


def _ground_height(task: Mapping[str, Any] | None) -> float:
    try:
        return float(((task or {}).get("terrain") or {}).get("ground_height", 0.0))
    except (AttributeError, TypeError, ValueError):
        return 0.0


def plot_run_dir(
    run_dir: str | Path,
    out_dir: str | Path | None = None,
    *,
    only: Iterable[str] | None = None,
    style: PlotStyle | None = None,
    strict: bool = False,
) -> PlotReport:
    """Redraw the plots of a run folder from its ``log.npz`` (``wbcomp plot DIR``).

    Args:
        run_dir: Folder written by ``wbcomp run --out`` (or a ``log.npz`` file).
        out_dir: Where to write the PNG files (default ``run_dir/plots``).
        only: Names of the plots to draw (default: all).
        style: Figure look.
        strict: Re-raise drawing errors.

    Returns:
        The :class:`PlotReport`.

    Raises:
        ParameterError: No ``log.npz`` there, or it is not a run log.
    """
    path = Path(run_dir)
    log_path = path if path.suffix == ".npz" else path / "log.npz"
    folder = log_path.parent
    if not log_path.is_file():
        raise ParameterError("run_dir", str(run_dir), "has no log.npz (not a wbcomp run folder?)")
    try:
        with np.load(log_path, allow_pickle=False) as data:
            log = {k: data[k] for k in data.files}
    except (OSError, ValueError) as exc:
        raise ParameterError("run_dir", str(log_path), f"unreadable log: {exc}") from None
    metrics: Any = {}
    metrics_path = folder / "metrics.json"
    if metrics_path.is_file():
        try:
            metrics = json.loads(metrics_path.read_text())
        except (OSError, ValueError):
            metrics = {}
    if not isinstance(metrics, Mapping):
        metrics = {}
    title = metrics.get("task")
    task: Any = None
    task_path = folder / "task.yaml"
    if task_path.is_file():
        import yaml

        try:
            task = yaml.safe_load(task_path.read_text())
        except (OSError, yaml.YAMLError):
            task = None
    return plot_run(
        log,
        folder / "plots" if out_dir is None else out_dir,
        title=title if isinstance(title, str) else None,
        ground_height=_ground_height(task if isinstance(task, Mapping) else None),
        events=_run_events(metrics),
        only=only,
        style=style,
        strict=strict,
    )


def write_run_plots(folder: Path, result: Any) -> None:
    """Runner output writer: ``folder/plots/*.png`` of a finished run.

    Passed to ``run_task(writers=...)`` by ``wbcomp run --out``. A figure that fails to draw
    gives a warning, never a failed run (the log is worth more than a plot).

    Args:
        folder: The run's (temporary) output folder.
        result: The ``wbcomp.runner.RunResult``.
    """
    task = result.task
    ground = float(getattr(getattr(task, "terrain", None), "ground_height", 0.0) or 0.0)
    report = plot_run(
        result.log,
        Path(folder) / "plots",
        title=result.name,
        ground_height=ground,
        events=_run_events(result.metrics),
    )
    for name, error in report.failed.items():
        warnings.warn(f"plot {name!r} of run {result.name!r} failed: {error}", stacklevel=2)
