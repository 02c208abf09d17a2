"""CoM height over unknown terrain: the CoM reference raised with the ground under the feet.

*Not in the paper* (an addition of wbcomp, switchable: ``com_height: off``). The pattern
(Eqs. (22)-(26)) walks the CoM at a constant height above the planned (flat) ground. A blind
robot standing on an unknown box of height h with that CoM has its legs h shorter: on
BHR-6P, whose swing already takes the trailing ankle's pitch to within 0.013 rad of its
-0.8 rad limit on flat ground, a 2.5 cm box puts the ankle on the limit when the foot
leaves the box, and the IK, its soles a hard task, turns hips and waist at their velocity
limits to keep the swing sole flat.

The landing adapter (:class:`~wbcomp.walking.landing.LandingAdapter`) knows the height at
which each foot touched; the ground height under the robot is the highest of the feet
standing (planned in contact, or touched early),

    h_s = max_{i standing} h_i,

so that the leg on the higher ground keeps its flat-ground geometry, in single support and
in the first part of its swing (the trailing foot leaving a box: the CoM comes down over the
filter's time constant), low-passed (first order, ``time_constant``) and added, times
``gain``, to the CoM reference's height. A hoisted robot (total measured vertical force
below ``min_force``) holds the last value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated

import numpy as np

from ..config import ConfigBase, Positive, Range

__all__ = ["CoMHeightAdapter", "CoMHeightConfig"]


@dataclass(frozen=True)
class CoMHeightConfig(ConfigBase):
    """CoM height over unknown terrain (module docstring); an addition, not in the paper.

    Every number here is wbcomp's estimate.

    Attributes:
        enabled: Raise the CoM reference with the ground under the loaded feet (off by
            default, like ``landing.touch_height: measured`` and
            ``ankle_compliance.landed_height_limit``: ``docs/studies.md`` has why).
        gain: [-] share of the ground height added to the CoM reference (1: the legs keep
            the geometry they have on flat ground).
        time_constant: [s] first-order filter of the ground height (a quarter of the
            0.8 s step: the CoM follows within a step, not within an impact).
        min_force: [N] total measured vertical force below which the robot counts as
            hoisted and the height is held.
    """

    enabled: bool = False
    gain: Annotated[float, Range(0.0, 1.0)] = 1.0
    time_constant: Annotated[float, Positive] = 0.2
    min_force: Annotated[float, Positive] = 100.0


class CoMHeightAdapter:
    """The CoM reference's lift from the feet's landing heights (module docstring).

    Args:
        config: Gain, filter and hoisting threshold.
        dt: [s] control period.
    """

    def __init__(self, config: CoMHeightConfig, dt: float) -> None:
        self.config = config
        self._alpha = 1.0 - math.exp(-dt / config.time_constant)
        #: The filtered ground height under the loaded feet [m].
        self.height = 0.0

    def reset(self) -> None:
        """Back to flat ground."""
        self.height = 0.0

    def update(self, fz: np.ndarray, foot_height: np.ndarray, standing: np.ndarray) -> float:
        """One tick: the lift [m] to add to the CoM reference's height.

        Args:
            fz: Measured vertical force per foot (2,) [N].
            foot_height: Height of each foot above its planned placement (2,) [m] (the
                landing adapter's offsets).
            standing: Feet standing (2,) bool: planned in contact or touched early.
        """
        cfg = self.config
        if not cfg.enabled:
            return 0.0
        total = max(float(fz[0]), 0.0) + max(float(fz[1]), 0.0)
        if total >= cfg.min_force and (standing[0] or standing[1]):
            target = max(float(h) for h, s in zip(foot_height, standing, strict=True) if s)
            self.height += self._alpha * (target - self.height)
        return cfg.gain * self.height
