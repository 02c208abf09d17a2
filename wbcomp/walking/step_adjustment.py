"""DCM step adjustment: the landing of the swinging foot follows the measured DCM.

*Not in the paper* (an addition of wbcomp, switchable: ``step_adjustment: off``). The paper
corrects a DCM error with the CoM stabilizer alone (Eqs. (27)-(29)), i.e. by moving the ZMP
inside the stance sole. A blind robot that lands on an unknown obstacle collects DCM errors of
several centimetres, which a 0.27 m sole cannot absorb in one 0.64 s single support (the error
grows by e^(ω T_ss) ≈ 9.6 there). The classic remedy of DCM walking (Englsberger et al. 2015,
Khadiv et al. 2020) is to move the next footstep with the DCM: this module does it on top of the
paper's pattern, leaving the generator (Eqs. (22)-(26)) untouched.

**Superposition.** The DCM/VRP pattern, the closed-form CoM and the swing trajectories are
linear in the footstep positions for a fixed timing. Translating steps j, j+1, ... of the plan
by a horizontal vector Δ_j therefore changes every reference by s_j(t) Δ_j, with a scalar
sensitivity s_j(t) per step and reference (the same for x and y) computed once, from one
pattern generated with those steps moved by 1 m (:func:`plan_sensitivities`). The adapted
references are ``r(t) = r_plan(t) + Σ_j s_j(t) Δ_j``: a few dot products per tick, no
replanning.

**Law** (capture-point form). In the single support of step j, while the swing foot is
before ``freeze_phase`` and has not touched, the measured DCM ξ is compared with the DCM
reference the stabilizer tracks, ξ_d (the plan with the *committed* steps' shifts, not step
j's own: a robot that tracks its reference would otherwise feed the step back on itself):

    Δ_j* = gain · deadzone(ξ - ξ_d, deadband) / s_j^dcm(t),

the move of the landing point that keeps the touch-down DCM where the plan put it relative
to the foot (with the ZMP kept at the VRP the error grows to e / s_j^dcm(t) at touch-down).
Δ_j follows Δ_j* through a first-order filter (``time_constant``) and is clipped, in the
step's heading frame, to ``max_forward``/``max_backward`` and to ``max_outward``/
``max_inward`` (inward: towards the other foot). The swing foot follows Δ_j at once; the
CoM/DCM/VRP references take step j's shift s_j(t) Δ_j in over ``commit_time`` once its
adjustment ends (freeze or touch-down). The desired contact wrenches stay those of the
original plan (their split in double support moves a little with the feet; neglected).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Annotated, Any, NamedTuple

import numpy as np

from ..config import ConfigBase, NonNegative, Positive, Range
from .footsteps import Footstep, FootstepPlan

__all__ = [
    "PlanSensitivities",
    "StepAdjuster",
    "StepAdjustmentConfig",
    "plan_sensitivities",
]


@dataclass(frozen=True)
class StepAdjustmentConfig(ConfigBase):
    """DCM step adjustment (module docstring); an addition, not in the paper.

    Every number here is wbcomp's estimate.

    Attributes:
        enabled: Adjust the footsteps (``False``: the plan is walked as generated).
        gain: [-] fraction of the DCM error taken by the step, in (0, 1].
        deadband: [m] DCM error (per axis) left to the CoM stabilizer alone.
        freeze_phase: [-] normalised swing time after which the landing point is fixed.
        time_constant: [s] first-order filter of the adjustment.
        max_forward: [m] largest forward move of a footstep (its heading frame).
        max_backward: [m] largest backward move.
        max_outward: [m] largest sideways move away from the other foot.
        max_inward: [m] largest sideways move towards the other foot.
        commit_time: [s] ramp over which a step's shift enters the CoM/DCM/VRP references
            once its adjustment has ended.
        min_sensitivity: [-] the law is not applied while s_j^dcm is below this (early in a
            single support the division would amplify noise).
    """

    enabled: bool = False
    gain: Annotated[float, Range(0.0, 1.0, lo_open=True)] = 0.5
    deadband: Annotated[float, NonNegative] = 0.005
    freeze_phase: Annotated[float, Range(0.0, 1.0)] = 0.6
    time_constant: Annotated[float, Positive] = 0.02
    max_forward: Annotated[float, NonNegative] = 0.08
    max_backward: Annotated[float, NonNegative] = 0.08
    max_outward: Annotated[float, NonNegative] = 0.06
    max_inward: Annotated[float, NonNegative] = 0.02
    commit_time: Annotated[float, Positive] = 0.1
    min_sensitivity: Annotated[float, Range(0.0, 1.0, lo_open=True)] = 0.05


class PlanSensitivities(NamedTuple):
    """Sensitivities of the pattern to translating steps j.. (module docstring).

    Attributes:
        com: s_j of the CoM, shape (n, n_steps) [-].
        dcm: s_j of the DCM, shape (n, n_steps) [-].
        vrp: s_j of the VRP, shape (n, n_steps) [-].
        feet: s_j of each sole position, shape (n, 2, n_steps) [-].
    """

    com: np.ndarray
    dcm: np.ndarray
    vrp: np.ndarray
    feet: np.ndarray


def _translated(plan: FootstepPlan, first: int, d: np.ndarray) -> FootstepPlan:
    steps = tuple(
        s if i < first else Footstep(s.side, s.position + d, s.yaw)
        for i, s in enumerate(plan.steps)
    )
    return replace(plan, steps=steps)


def plan_sensitivities(
    make_pattern: Callable[[FootstepPlan], Any], plan: FootstepPlan, base: Any
) -> PlanSensitivities:
    """Sensitivities of a pattern to translating each step and those after it.

    Args:
        make_pattern: Plan -> pattern (the same generator and swing profile as ``base``).
        plan: The footstep plan of ``base``.
        base: The pattern of ``plan`` (``com``, ``dcm``, ``vrp``, ``feet.position``).

    Returns:
        The sensitivities, one column per step (x translation; y is the same by symmetry of
        the decoupled axes).
    """
    b = base
    n, m = b.com.shape[0], plan.n_steps
    out = PlanSensitivities(
        np.zeros((n, m)), np.zeros((n, m)), np.zeros((n, m)), np.zeros((n, 2, m))
    )
    unit = np.array([1.0, 0.0, 0.0])
    for j in range(m):
        p = make_pattern(_translated(plan, j, unit))
        out.com[:, j] = p.com[:, 0] - b.com[:, 0]
        out.dcm[:, j] = p.dcm[:, 0] - b.dcm[:, 0]
        out.vrp[:, j] = p.vrp[:, 0] - b.vrp[:, 0]
        out.feet[:, :, j] = p.feet.position[:, :, 0] - b.feet.position[:, :, 0]
    return out


class StepAdjuster:
    """Per-tick DCM step adjustment over a pattern (module docstring).

    Args:
        config: Gains and limits.
        plan: The footstep plan of the pattern.
        sensitivities: :func:`plan_sensitivities` of the pattern.
        support: Stance foot per sample (0 left, 1 right, -1 not single support), (n,).
        step: Step index per sample, (n,).
        swing_phase: Normalised swing time per sample and foot, (n, 2).
        dt: [s] control period.
    """

    def __init__(
        self,
        config: StepAdjustmentConfig,
        plan: FootstepPlan,
        sensitivities: PlanSensitivities,
        support: np.ndarray,
        step: np.ndarray,
        swing_phase: np.ndarray,
        dt: float,
    ) -> None:
        self.config = config
        self.s = sensitivities
        self._support = support
        self._step = step
        self._swing_phase = swing_phase
        m = plan.n_steps
        self._outward = np.array([1.0 if s.side == "left" else -1.0 for s in plan.steps])
        self._yaw = np.array([s.yaw for s in plan.steps])
        self._alpha = 1.0 - math.exp(-dt / config.time_constant)
        self._ramp = dt / config.commit_time
        #: Sample at which each step's single support starts (n_steps,).
        self._ss_start = np.array(
            [int(np.flatnonzero((support >= 0) & (step == j))[0]) for j in range(m)],
            dtype=int,
        )
        #: Translation of each step and the steps after it (n_steps, 2) [m].
        self.delta = np.zeros((m, 2))
        #: Share of each step's shift in the CoM/DCM/VRP references, 0..1 (n_steps,).
        self.weight = np.zeros(m)
        #: Adapted-reference offsets of the last tick: CoM, DCM, VRP (3, 2) [m].
        self.offsets = np.zeros((3, 2))
        #: Sole position offsets of the last tick (2, 2) [m].
        self.feet = np.zeros((2, 2))
        self._active = -1

    def reset(self) -> None:
        """Back to the plan as generated."""
        self.delta.fill(0.0)
        self.weight.fill(0.0)
        self.offsets.fill(0.0)
        self.feet.fill(0.0)
        self._active = -1

    @property
    def active_step(self) -> int:
        """Step adjusted at the last tick (-1: none)."""
        return self._active

    def update(
        self, k: int, dcm_meas: np.ndarray, dcm_plan: np.ndarray, enabled: bool, touched: bool
    ) -> None:
        """Adjust the current step and refresh :attr:`offsets` and :attr:`feet`.

        Args:
            k: Pattern sample index.
            dcm_meas: Measured DCM (>= 2,) [m].
            dcm_plan: DCM of the original plan at k, corrections included (>= 2,) [m].
            enabled: Adjust at this tick (e.g. the robot stands on its feet).
            touched: The swing foot already touched (its landing point is fixed).
        """
        cfg = self.config
        s = self.s
        delta, weight = self.delta, self.weight
        sup = int(self._support[k])
        active = -1
        s_j = 0.0
        if enabled and sup >= 0:
            j = int(self._step[k])
            swing = 1 - sup
            if 0 <= j < delta.shape[0]:
                s_j = float(s.dcm[k, j])
                if (
                    not touched
                    and self._swing_phase[k, swing] < cfg.freeze_phase
                    and s_j >= cfg.min_sensitivity
                ):
                    active = j
        self._active = active
        # steps whose adjustment is over take their shift into the references
        started = self._ss_start <= k
        weight[started] = np.minimum(weight[started] + self._ramp, 1.0)
        if active >= 0:
            weight[active] = 0.0
        w_dcm = s.dcm[k] * weight
        np.dot(w_dcm, delta, out=self.offsets[1])
        if active >= 0:
            j = active
            ex = float(dcm_meas[0]) - float(dcm_plan[0]) - float(self.offsets[1, 0])
            ey = float(dcm_meas[1]) - float(dcm_plan[1]) - float(self.offsets[1, 1])
            db = cfg.deadband
            ex = math.copysign(max(abs(ex) - db, 0.0), ex)
            ey = math.copysign(max(abs(ey) - db, 0.0), ey)
            g = cfg.gain / s_j
            # filter, then clip in the step's heading frame
            a = self._alpha
            dx = delta[j, 0] + a * (g * ex - delta[j, 0])
            dy = delta[j, 1] + a * (g * ey - delta[j, 1])
            c, sn = math.cos(self._yaw[j]), math.sin(self._yaw[j])
            fwd = c * dx + sn * dy
            side = (-sn * dx + c * dy) * self._outward[j]
            fwd = min(max(fwd, -cfg.max_backward), cfg.max_forward)
            side = min(max(side, -cfg.max_inward), cfg.max_outward)
            side *= self._outward[j]
            delta[j, 0] = c * fwd - sn * side
            delta[j, 1] = sn * fwd + c * side
        np.dot(s.com[k] * weight, delta, out=self.offsets[0])
        np.dot(s.vrp[k] * weight, delta, out=self.offsets[2])
        np.dot(s.feet[k], delta, out=self.feet)

    @property
    def final_com_offset(self) -> np.ndarray:
        """Shift of the plan's final CoM by every step's translation (2,) [m]."""
        return self.s.com[-1] @ self.delta
