"""DCM step timing: a single support whose DCM runs ahead ends early.

*Not in the paper* (an addition of wbcomp, switchable: ``step_timing: off``, the default). The
paper walks its pattern on a fixed clock and corrects a DCM error with the CoM stabilizer alone
(Eqs. (27)-(29)), by moving the ZMP inside the stance sole. A sole standing on an edge of an
unknown obstacle cannot move its ZMP forward, and a forward DCM error then grows by e^(ω t)
until the swing foot touches down at its planned time. The remedy of DCM walking with step
timing adaptation (Englsberger et al. 2015, Khadiv et al. 2020) is to end the single support
earlier, so that the support passes to the front foot while the error is still small.

**Time warp.** The controller reads the pattern at the time ``τ = t + λ``, with a *lead* λ
that only grows. Advancing the pattern's clock shortens the remaining single support (and the
swing: the swing foot touches down earlier, at its planned place), and moves every reference
(DCM, VRP, CoM, soles, wrenches) along the same plan, so that the pattern stays consistent
and no replanning is needed.

**Law.** In single support the reference VRP γ stands still over the stance sole, and the
DCM diverges from it as ξ(τ + Δ) - γ = (ξ(τ) - γ) e^(ω Δ) (Eq. (22) with a constant VRP).
The stance sole's ZMP can move up to some margin u (``deadband``) ahead of γ and hold a
forward DCM error up to u there (the CoM stabilizer's work, Eq. (27)); a larger error keeps
diverging from γ + u. Along the path heading e_x, with the offsets b_d = e_x^T (ξ_d - γ) of
the reference DCM and b = e_x^T (ξ - γ) - u of the measured one (beyond the margin), the
measured DCM is where the reference will be after

    Δ = ln(b / b_d) / ω,

its *lead* over the reference: touching down Δ earlier, the DCM meets the next support
where the plan has it. The pattern's clock takes the lead in at the rate
``1 + Δ / time_constant``, clipped to ``[1, max_rate]``. Nothing is done while b_d is below
``min_offset`` (early in a single support, where the ratio amplifies noise), outside single
support (the DCM of double support follows a polynomial) or while the robot is not on its
feet; a DCM behind the reference does not slow the clock.

**Late touch-down.** A swing foot sped up by the lead may reach the end of its swing before
it reaches the ground (a step down from an unknown obstacle, slow servos). At the end of a
single support whose swing foot has not touched, the clock stops (the pattern holds its
references) and gives back its lead, until the foot touches or the lead is spent; with no
lead the plan's timing goes on as without the step timing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated

import numpy as np

from ..config import ConfigBase, NonNegative, Positive, Range

__all__ = ["StepTimer", "StepTimingConfig", "clock_rate", "dcm_lead"]


@dataclass(frozen=True)
class StepTimingConfig(ConfigBase):
    """DCM step timing (module docstring); an addition, not in the paper.

    Every number here is wbcomp's estimate.

    Attributes:
        enabled: Advance the pattern's clock by the DCM lead (``False``: the plan's timing).
        time_constant: [s] time over which the clock takes in the DCM's lead.
        max_rate: [-] fastest pattern clock, in pattern seconds per second (> 1): a single
            support of T_ss lasts at least T_ss / max_rate.
        deadband: [m] forward DCM error left to the stance sole's ZMP and the CoM
            stabilizer (the ZMP margin ahead of the VRP, u).
        min_offset: [m] smallest forward offset of the reference DCM from the VRP at which
            the lead is computed.
    """

    enabled: bool = False
    time_constant: Annotated[float, Positive] = 0.2
    max_rate: Annotated[float, Range(1.0, None, lo_open=True)] = 1.5
    deadband: Annotated[float, NonNegative] = 0.05
    min_offset: Annotated[float, Positive] = 0.01


def dcm_lead(b_meas: float, b_ref: float, omega: float, margin: float, min_offset: float) -> float:
    """Time by which the measured DCM runs ahead of the reference in single support [s].

    Args:
        b_meas: Forward offset of the measured DCM from the reference VRP [m].
        b_ref: Forward offset of the reference DCM from the reference VRP, b_d [m].
        omega: [1/s] natural frequency sqrt(g / z_c) of the DCM.
        margin: [m] DCM error the stance sole's ZMP holds, u (>= 0).
        min_offset: [m] ``b_ref`` below which the lead is zero.

    Returns:
        ``ln((b_meas - u) / b_d) / ω``; 0 when the measured DCM is not ahead of the
        reference by more than the margin.
    """
    error = b_meas - b_ref - margin
    if b_ref < min_offset or error <= 0.0:
        return 0.0
    return math.log1p(error / b_ref) / omega


def clock_rate(lead: float, time_constant: float, max_rate: float) -> float:
    """Rate of the pattern's clock that takes in ``lead`` [s] over ``time_constant`` [s] [-]."""
    return 1.0 + min(max(lead, 0.0) / time_constant, max_rate - 1.0)


class StepTimer:
    """The lead of the pattern's clock over the controller's (module docstring).

    Args:
        config: Time constant, rate limit and thresholds.
        omega: [1/s] natural frequency sqrt(g / z_c) of the DCM.
        dt: [s] control period.
    """

    def __init__(self, config: StepTimingConfig, omega: float, dt: float) -> None:
        self.config = config
        self.omega = float(omega)
        self.dt = float(dt)
        #: Lead of the pattern's time over the controller's [s].
        self.lead = 0.0
        #: Rate of the pattern's clock at the last tick [-].
        self.rate = 1.0

    def reset(self) -> None:
        """Back to the plan's timing."""
        self.lead = 0.0
        self.rate = 1.0

    def update(
        self,
        dcm: tuple[np.ndarray, np.ndarray],
        vrp_ref: np.ndarray,
        heading: np.ndarray,
        single_support: bool,
        waiting: bool = False,
    ) -> float:
        """Advance the lead by one control period; returns it [s].

        Args:
            dcm: Measured and reference DCM of the tick, each (>= 2,) [m].
            vrp_ref: Reference VRP of the tick (>= 2,) [m] (the stance sole's in single
                support).
            heading: Unit forward direction of the path (2,) [-].
            single_support: The tick is in a planned single support and the robot stands
                on its feet.
            waiting: The single support ends at this tick and its swing foot has not
                touched: the clock stops while it has a lead to give back.
        """
        cfg = self.config
        if waiting and self.lead > 0.0:
            given = min(self.lead, self.dt)
            self.lead -= given
            self.rate = 1.0 - given / self.dt
            return self.lead
        lead = 0.0
        if single_support:
            xi, xi_d = dcm
            b = float(heading @ (xi[:2] - vrp_ref[:2]))
            b_d = float(heading @ (xi_d[:2] - vrp_ref[:2]))
            lead = dcm_lead(b, b_d, self.omega, cfg.deadband, cfg.min_offset)
        self.rate = clock_rate(lead, cfg.time_constant, cfg.max_rate)
        self.lead += (self.rate - 1.0) * self.dt
        return self.lead
