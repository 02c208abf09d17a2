"""Off-line optimisation of the protective falling motion on the reduced models (ref. [19]).

Decision variables (a small, bounded parameterisation, see
:class:`wbcomp.falling.pendulum.ViaPointProfile`):

* two-phase model: the leg length l(t) through 2 via points (values and segment durations)
  and the flywheel angle ψ(t) through 2 via points: 8 variables;
* single model: the leg length is held at its standing value, only ψ(t): 4 variables
  (the fixed-length IPF); or, with ``telescopic=True``, the single TIPF model (8 variables,
  no knee touchdown: its plan ignores the knees).

:meth:`FallProblem.simulate` with ``two_phase=True`` replays a single-model plan on the
two-phase fall (the open-loop profiles meet the knee touchdown the plan ignored), the
comparison the paper's 24 % calls for (``experiments/falling_two_phase.py`` prints it).

Because the via points are joined by monotone quintic smoothsteps, the bounds on the via
values are the joint-range limits (leg length from the knee range, ψ from the hip and
waist pitch ranges). The remaining limits are SLSQP inequality constraints evaluated on the
simulated fall:

* vertical ground reaction at the toes >= 0 while the leg telescopes (the leg cannot pull
  the body down faster than gravity; the passive lift-off of any inverted pendulum past
  ~50° is a limitation of both models, reported but not constrained);
* flywheel torque, flywheel rate, knee rate and knee torque within their limits;
* knee within its range while the thigh rotates about the knee (phase 2);
* the head above the ground until the chest touches (the chest pad, not the head, lands)
  and the hip axes above ``hip_clearance`` (the thighs stay above the ground);
* two-phase model: the shoulders above ``shoulder_clearance`` (the arm's reach) until the
  knees touch, so that the knees land before the hands (the paper's sequence: the knees
  are on the ground while the arms cushion);
* the fall ends (chest contact) within the horizon and, for the two-phase model, the knees
  touch before the chest;
* optionally (``FallProblem.shoulder_hold`` > 0) the shoulders above
  ``FallProblem.shoulder_height`` until ``shoulder_hold``: the straight arms of the strut
  strategy then reach the ground only once they are posed
  (:mod:`wbcomp.falling.arm_strategy`).

Objective: w_c (F_chest / F_s)² + w_k (F_knee / F_s)² + r·(ψ₁² + ψ₂²), with the impact-force
estimates of :mod:`wbcomp.falling.pendulum`. The run is deterministic: the fixed initial
guesses and a seeded random pre-sampling of the box are ranked (constraint violation, then
objective), SLSQP runs from the best ``starts`` of them, and the best feasible result is
kept.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from scipy.optimize import minimize

from ..exceptions import ParameterError
from .config import OptimizerConfig
from .fall_simulation import FallSimulation, simulate
from .pendulum import FallModel
from .profiles import ViaPointProfile


@dataclass(frozen=True)
class FallProblem:
    """A reduced-model fall to optimise.

    Attributes:
        model: reduced-model parameters.
        initial_angle: θ(0) [rad], toe→mass line.
        initial_rate: θ̇(0) [rad/s].
        two_phase: True for TIPF + knee + IPF (ref. [19]); False for a single model.
        telescopic: the leg length is a decision (TIPF until the knees touch); None:
            ``two_phase`` (the single model is then the fixed-length IPF). ``two_phase=False,
            telescopic=True`` is the single TIPF model (no knee touchdown).
        min_duration: [s] shortest profile segment.
        max_duration: [s] longest profile segment.
        settings: optimiser and objective settings.
        shoulder_height: [m] height the shoulders keep until ``shoulder_hold``.
        shoulder_hold: [s] end of that constraint (0: none).
    """

    model: FallModel
    initial_angle: float
    initial_rate: float
    two_phase: bool = True
    telescopic: bool | None = None
    min_duration: float = 0.08
    max_duration: float = 1.0
    settings: OptimizerConfig = field(default_factory=OptimizerConfig)
    shoulder_height: float = 0.0
    shoulder_hold: float = 0.0

    @property
    def leg_varies(self) -> bool:
        """Whether the leg length is a decision (TIPF)."""
        return self.two_phase if self.telescopic is None else self.telescopic

    @property
    def n_variables(self) -> int:
        """Number of decision variables."""
        return 8 if self.leg_varies else 4

    def bounds(self) -> list[tuple[float, float]]:
        """Box bounds of the decision vector."""
        lmin, lmax = self.model.leg_length_range
        fmin, fmax = self.model.flywheel_range
        dur = (self.min_duration, self.max_duration)
        fly = [(fmin, fmax), dur, (fmin, fmax), dur]
        if not self.leg_varies:
            return fly
        return [(lmin, lmax), dur, (lmin, lmax), dur, *fly]

    def profiles(self, x: np.ndarray) -> tuple[ViaPointProfile, ViaPointProfile]:
        """Leg-length and flywheel profiles of a decision vector."""
        x = np.asarray(x, dtype=float)
        l0 = self.model.stand_length
        if self.leg_varies:
            leg = ViaPointProfile(l0, (float(x[0]), float(x[2])), (float(x[1]), float(x[3])))
            f = x[4:]
        else:
            leg = ViaPointProfile.constant(l0)
            f = x
        fly = ViaPointProfile(0.0, (float(f[0]), float(f[2])), (float(f[1]), float(f[3])))
        return leg, fly

    def simulate(self, x: np.ndarray, two_phase: bool | None = None) -> FallSimulation:
        """Simulate the fall for a decision vector.

        Args:
            x: decision vector.
            two_phase: the model to simulate it on (None: the problem's). ``True`` on a
                single-model problem replays its profiles on the two-phase fall (the knees
                touch and the robot pivots on them, whatever the plan assumed).
        """
        leg, fly = self.profiles(x)
        s = self.settings
        return simulate(
            self.model, leg, fly, self.initial_angle, self.initial_rate,
            two_phase=self.two_phase if two_phase is None else two_phase,
            telescopic=self.leg_varies, dt=s.dt, horizon=s.horizon,
        )  # fmt: skip

    def initial_guesses(self) -> list[np.ndarray]:
        """Fixed, deterministic starting points (fractions of the variable ranges)."""
        lmin, _lmax = self.model.leg_length_range
        l0 = self.model.stand_length
        fmin, fmax = self.model.flywheel_range
        guesses = []
        for leg_frac, fly_frac, dur in ((0.5, 0.3, 0.25), (0.8, 0.6, 0.2), (0.3, 0.1, 0.35)):
            lv = l0 - leg_frac * (l0 - lmin)
            fv = fly_frac * fmax if fmax > 0 else fly_frac * fmin
            fly = [fv, dur, fv, dur]
            if self.leg_varies:
                guesses.append(np.array([lv, dur, lv, dur, *fly]))
            else:
                guesses.append(np.array(fly))
        lo = np.array([b[0] for b in self.bounds()])
        hi = np.array([b[1] for b in self.bounds()])
        return [np.clip(g, lo, hi) for g in guesses]


def constraint_values(problem: FallProblem, sim: FallSimulation) -> np.ndarray:
    """Inequality constraints (>= 0 when satisfied) of a simulated fall.

    Order: fall ended, toe ground reaction (phase 1 of the two-phase model; while the leg
    telescopes for the single TIPF model; none for the single IPF model), flywheel
    torque, flywheel rate, knee range, knee rate, knee torque, head clearance, hip
    clearance, shoulder clearance before the knees touch (two-phase model), and for the
    two-phase model knee before chest, then the shoulder hold if the problem has one.
    Torques and rates are
    normalised by their limits (1 - |x|/limit).
    """
    m = problem.model
    weight = m.mass * m.gravity
    ended = 0.0 if sim.ended else -float(np.min(sim.chest_z))
    # unilateral toe contact while the leg telescopes (the leg cannot pull the body down
    # faster than gravity); a passive lift-off late in the fall is a limitation of both
    # models and is not constrained
    toe = np.zeros(sim.t.shape, dtype=bool)
    if problem.two_phase:
        toe = sim.phase == 1
    elif problem.leg_varies:  # single TIPF: while its leg still telescopes
        moving = np.flatnonzero(np.abs(sim.length - sim.length[-1]) > 1e-9)
        toe = sim.t <= (sim.t[moving[-1]] if moving.size else -1.0)
    before_knees = sim.phase == 1
    normal = float(np.min(sim.normal_force[toe])) / weight if np.any(toe) else 1.0

    def margin(values: np.ndarray, limit: float) -> float:
        return 1.0 - float(np.max(np.abs(values))) / limit

    values = [
        ended,
        normal,
        margin(sim.flywheel_torque, m.flywheel_torque_limit),
        margin(sim.flywheel_rate, m.flywheel_rate_limit),
        m.knee_angle_max - float(np.max(sim.knee_angle)),
        margin(sim.knee_rate, m.knee_rate_limit),
        margin(sim.knee_torque, m.knee_torque_limit),
        float(np.min(sim.head_z)) if m.head_radius > 0.0 else 1.0,
        float(np.min(sim.hip_z)) - m.hip_clearance,
        float(np.min(sim.shoulder_z[before_knees])) - m.shoulder_clearance
        if problem.two_phase
        else 1.0,
    ]
    if problem.two_phase:
        knee_first = 0.0 if math.isfinite(sim.events.knee_time) else -float(sim.knee_z[-1])
        values.append(knee_first)
    if problem.shoulder_hold > 0.0:
        held = sim.shoulder_z[sim.t <= problem.shoulder_hold]
        values.append(float(np.min(held)) - problem.shoulder_height)
    return np.array(values)


def objective_value(problem: FallProblem, x: np.ndarray, sim: FallSimulation) -> float:
    """Objective of a decision vector given its simulated fall."""
    s = problem.settings
    ev = sim.events
    fs = s.force_scale
    value = s.chest_weight * (ev.chest_force / fs) ** 2
    if problem.two_phase:
        value += s.knee_weight * (ev.knee_force / fs) ** 2
    f = np.asarray(x)[4:] if problem.leg_varies else np.asarray(x)
    value += s.regularization * float(f[0] ** 2 + f[2] ** 2)
    if not sim.ended:
        value += 100.0
    return float(value)


@dataclass(frozen=True)
class FallOptimizationResult:
    """Result of :func:`optimize_fall`.

    Attributes:
        x: best decision vector.
        leg: its leg-length profile.
        flywheel: its flywheel profile.
        simulation: the fall it produces.
        objective: objective value.
        constraints: constraint values (>= 0 feasible), see :func:`constraint_values`.
        feasible: all constraints hold (to 1e-6).
        success: SLSQP reported success for the kept start.
        message: SLSQP message of the kept start.
        iterations: SLSQP iterations of the kept start.
        evaluations: simulations run in all starts.
        two_phase: which model.
    """

    x: np.ndarray
    leg: ViaPointProfile
    flywheel: ViaPointProfile
    simulation: FallSimulation
    objective: float
    constraints: np.ndarray
    feasible: bool
    success: bool
    message: str
    iterations: int
    evaluations: int
    two_phase: bool


def optimize_fall(
    problem: FallProblem, extra_starts: Sequence[np.ndarray] = ()
) -> FallOptimizationResult:
    """Minimise the impact of the reduced-model fall (deterministic multi-start SLSQP).

    Args:
        problem: the fall, model and settings.
        extra_starts: decision vectors ranked with the fixed guesses and the random
            pre-samples (e.g. another model's optimum embedded in this problem's variables).

    Returns:
        The best feasible result over the fixed initial guesses (or the least infeasible).
    """
    settings = problem.settings
    cache: dict[bytes, FallSimulation] = {}
    evaluations = 0

    def sim_of(x: np.ndarray) -> FallSimulation:
        nonlocal evaluations
        key = np.asarray(x, dtype=float).tobytes()
        if key not in cache:
            if len(cache) > 4096:
                cache.clear()
            cache[key] = problem.simulate(x)
            evaluations += 1
        return cache[key]

    def fun(x: np.ndarray) -> float:
        return objective_value(problem, x, sim_of(x))

    def cons(x: np.ndarray) -> np.ndarray:
        return constraint_values(problem, sim_of(x))

    bounds = problem.bounds()
    lo = np.array([b[0] for b in bounds])
    hi = np.array([b[1] for b in bounds])

    def rank(x: np.ndarray) -> tuple[float, float]:
        violation = float(np.max(np.maximum(-cons(x), 0.0)))
        return (violation if violation > 1e-6 else 0.0, fun(x))

    # deterministic starts: the fixed guesses and the best of a seeded random pre-sampling
    rng = np.random.default_rng(settings.seed)
    samples = rng.uniform(lo, hi, (settings.samples, lo.size))
    extra = [np.clip(np.asarray(x, dtype=float), lo, hi) for x in extra_starts]
    candidates = [*problem.initial_guesses(), *extra, *samples]
    ranked = sorted(candidates, key=lambda x: rank(x))
    best: tuple[tuple[float, float], np.ndarray, Any] | None = None
    for x0 in ranked[: settings.starts]:
        res = minimize(
            fun,
            x0,
            method="SLSQP",
            bounds=bounds,
            constraints=[{"type": "ineq", "fun": cons}],
            options={
                "maxiter": settings.max_iterations,
                "ftol": settings.tolerance,
                "eps": settings.finite_difference_step,
            },
        )
        x = np.clip(res.x, lo, hi)
        key = rank(x)
        if key > rank(x0):  # SLSQP made it worse (non-smooth constraints): keep the start
            x, key = x0, rank(x0)
        if best is None or key < best[0]:
            best = (key, x, res)
    if best is None:  # pragma: no cover - starts >= 1
        raise ParameterError("starts", settings.starts, "must be >= 1")
    _, x, res = best
    sim = problem.simulate(x)
    c = constraint_values(problem, sim)
    leg, fly = problem.profiles(x)
    return FallOptimizationResult(
        x=x,
        leg=leg,
        flywheel=fly,
        simulation=sim,
        objective=objective_value(problem, x, sim),
        constraints=c,
        feasible=bool(np.all(c >= -1e-6)),
        success=bool(res.success),
        message=str(res.message),
        iterations=int(res.nit),
        evaluations=evaluations,
        two_phase=problem.two_phase,
    )


@dataclass(frozen=True)
class ModelComparison:
    """Two-phase (TIPF + IPF) against single-model (IPF) optimisation of the same fall.

    Attributes:
        two_phase: result with the knee phase.
        single: result with the single model.
        chest_force_reduction: 1 − F_chest(two-phase) / F_chest(single) (0.24 in the paper).
        chest_speed_reduction: 1 − v_chest(two-phase) / v_chest(single).
    """

    two_phase: FallOptimizationResult
    single: FallOptimizationResult
    chest_force_reduction: float
    chest_speed_reduction: float


def compare_models(problem: FallProblem) -> ModelComparison:
    """Optimise the fall with both models (the problem's ``two_phase`` flag is overridden)."""
    two = optimize_fall(replace(problem, two_phase=True))
    one = optimize_fall(replace(problem, two_phase=False))
    e2, e1 = two.simulation.events, one.simulation.events
    return ModelComparison(
        two_phase=two,
        single=one,
        chest_force_reduction=1.0 - e2.chest_force / e1.chest_force,
        chest_speed_reduction=1.0 - e2.chest_speed / e1.chest_speed,
    )
