"""Early contacts of the swing foot: held at the height it touched, treated as landed."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal

import numpy as np

from ..config import ConfigBase, Positive, Range

__all__ = ["LandingAdapter", "LandingConfig"]


@dataclass(frozen=True)
class LandingConfig(ConfigBase):
    """Early-contact handling of the swing foot (:class:`LandingAdapter`).

    Not in the paper: the adapter and its swing profile are additions, and every number
    here is wbcomp's estimate (the ``paper`` preset switches the adapter off and swings
    on the plain polynomial of the pattern).

    Attributes:
        enabled: Detect early contacts (``False``: the swing follows the plan blindly).
        force_threshold: [N] measured vertical force on a swinging foot above which it
            counts as landed.
        confirm_samples: [-] consecutive samples above ``force_threshold`` needed (1: the
            first one). With 1 a single noisy or spiking F/T sample is taken for a
            touch-down (``walk_uneven`` fell under 1 % F/T noise, ±20 N bias and 1000 N
            spikes); 3 (8 ms later) survives them. The 8 ms longer push of a foot on an
            unknown box that the 3 samples cost is an impact, absorbed by
            ``AnkleComplianceConfig.landed_force_limit`` (without it the robot bounces
            off the box).
        min_swing_phase: [-] normalised swing time before which a force is not taken as a
            landing (lift-off transients).
        horizontal_end: [-] normalised swing time at which the swing's horizontal motion
            ends (:func:`foot_trajectories`; 1 with ``horizontal_start: 0`` and
            ``rise_end: null``: the pattern's plain swing). The defaults (horizontal motion
            over [0.15, 0.75], rise over [0, 0.35], descent over [0.45, 1]) lift the toes
            above a 2.5 cm edge right ahead before moving forward and come down over the
            placement, so that an unknown obstacle is met from above, where it lies.
        horizontal_start: [-] normalised swing time at which it starts.
        rise_end: [-] ``None``: the plain height bump; otherwise the end of the rise of the
            rise-hold-fall height profile (:func:`foot_trajectories`).
        fall_start: [-] start of its descent.
        touch_height: Height the foot is held at once it touched: ``"measured"``, its
            sole's height by kinematics (encoders and IMU, the other foot's assumed height
            as the anchor), or ``"commanded"``, its commanded height at the confirming
            sample. The command runs ahead of the foot by the confirmation samples, the
            command latency and the servo lag: on the built-in plant with 40 Hz servos and
            8 ms of latency a foot that touched a 2.5 cm box was held 6-15 mm below it, so
            that the next swing, planned from that height, took the ankle to its pitch
            limit (wbcomp's estimate). ``commanded`` by default: with ``measured``, the
            landed height limit and the CoM height on, MuJoCo's nominal ``walk_uneven``
            falls (8.63 s; 8.97° with all three off) and the built-in's 4 cm robustness
            cells lose 4 of 12 (``docs/studies.md``).
        touch_margin: [m] with ``touch_height: measured``, the foot is held this far below
            its measured height, and never below its commanded one: the soles' height
            difference by kinematics includes the loaded sole's sinkage into its contact
            (1.6-2 mm on the built-in plant's flat ground), and a foot held at it would
            unload right after its touch-down (wbcomp's estimate).
        decay_start: [-] normalised swing time until which a foot that stood on an
            obstacle keeps its height offset; it then decays over the rest of the swing
            (0: from lift-off). With ``decay_start`` at ``horizontal_end`` and
            ``fall_start``, a foot stepping down from an unknown obstacle travels at the
            swing height above it and comes down vertically over its placement.
    """

    enabled: bool = True
    force_threshold: Annotated[float, Positive] = 40.0
    confirm_samples: Annotated[int, Range(1, None)] = 3
    min_swing_phase: Annotated[float, Range(0.0, 1.0)] = 0.5
    horizontal_end: Annotated[float, Range(0.0, 1.0, lo_open=True)] = 0.75
    horizontal_start: Annotated[float, Range(0.0, 1.0)] = 0.15
    rise_end: Annotated[float, Range(0.0, 1.0, lo_open=True)] | None = 0.35
    fall_start: Annotated[float, Range(0.0, 1.0)] | None = 0.45
    decay_start: Annotated[float, Range(0.0, 1.0, hi_open=True)] = 0.0
    touch_height: Literal["measured", "commanded"] = "commanded"
    touch_margin: Annotated[float, Range(0.0, None)] = 0.003


class LandingAdapter:
    """Height offsets of the soles from early contacts with unknown terrain.

    A swinging foot that measures ``f_z > force_threshold`` after ``min_swing_phase`` of
    its swing has met the ground (an obstacle) early: from that tick its sole is not
    commanded lower than the height it touched at, ``z_cmd = max(z_plan, z_touch)``, i.e.
    a height offset ``h = max(z_touch - z_plan, 0)`` that stays while the foot stands
    (the foot is *treated as landed*; the ankle compliance, Eqs. (18)-(20), handles the
    remaining force error about that height). The swing position leveling's displacement
    (:meth:`SoleLeveler.level_positions`) is not part of that height: it decays after the
    touch, so the sole target moves by the few millimetres it carried. During the foot's
    next swing the offset decays to zero with the swing's quintic, ``h = h_0 (1 - q(s))``,
    so that the next touch-down aims at the planned (flat) ground again.

    Args:
        config: Threshold and phase gate.

    Example::

        land = LandingAdapter(LandingConfig())
        h = land.update(fz_meas, contact_planned, swing_phase, z_planned)
        T_sole[:, 2, 3] += h
    """

    def __init__(self, config: LandingConfig | None = None) -> None:
        self.config = config if config is not None else LandingConfig()
        self.offset = np.zeros(2)
        self.touched = np.zeros(2, dtype=bool)
        self._above = [0, 0]  # consecutive samples above the threshold, per foot
        self._h0 = np.zeros(2)
        self._z_touch = np.zeros(2)
        self._was_swinging = np.zeros(2, dtype=bool)

    def reset(self) -> None:
        """Forget every contact and offset."""
        self.offset.fill(0.0)
        self.touched.fill(False)
        self._above = [0, 0]
        self._h0.fill(0.0)
        self._was_swinging.fill(False)

    def update(
        self,
        fz: np.ndarray,
        contact: np.ndarray,
        swing_phase: np.ndarray,
        z_planned: np.ndarray,
        z_measured: np.ndarray | None = None,
    ) -> np.ndarray:
        """One tick: the sole height offsets (2,) [m] to add to the planned soles.

        Args:
            fz: Measured vertical force per foot (2,) [N].
            contact: Planned contact per foot (2,) bool.
            swing_phase: Normalised swing time per foot (2,) [-] (0 when standing).
            z_planned: Planned sole height per foot (2,) [m].
            z_measured: Estimated sole height per foot (2,) [m], by kinematics; with
                ``touch_height: measured`` a touching foot is held there (``None``: at
                its commanded height).
        """
        cfg = self.config
        if not cfg.enabled:
            return self.offset
        offset, touched, h0, z_touch = self.offset, self.touched, self._h0, self._z_touch
        for i in (0, 1):
            swing = not contact[i]
            if swing and not self._was_swinging[i]:  # lift-off: decay from the held offset
                h0[i] = offset[i]
                touched[i] = False
            self._was_swinging[i] = swing
            s = float(swing_phase[i])
            decay = float(h0[i]) * (1.0 - _quintic(s, cfg.decay_start))
            self._above[i] = self._above[i] + 1 if fz[i] > cfg.force_threshold else 0
            early = s >= cfg.min_swing_phase and self._above[i] >= cfg.confirm_samples
            if swing and not touched[i] and early:  # touched: held where it touched
                z_touch[i] = z_planned[i] + decay
                if z_measured is not None and cfg.touch_height == "measured":
                    z_touch[i] = max(z_touch[i], float(z_measured[i]) - cfg.touch_margin)
                touched[i] = True
            if swing:
                offset[i] = max(float(z_touch[i] - z_planned[i]), 0.0) if touched[i] else decay
        return offset


def _quintic(s: float, start: float) -> float:
    """The swing's quintic ``q(s) = s³ (10 - 15 s + 6 s²)`` of the phase after ``start``."""
    s = (s - start) / (1.0 - start) if s > start else 0.0
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
