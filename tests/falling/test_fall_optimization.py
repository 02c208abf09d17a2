from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from wbcomp.falling.config import OptimizerConfig, ProtectiveMotionConfig
from wbcomp.falling.fall_optimization import (
    FallProblem,
    constraint_values,
    objective_value,
    optimize_fall,
)
from wbcomp.falling.pendulum import FallModel
from wbcomp.falling.protective_motion import fall_problem
from wbcomp.falling.wholebody import WholeBodyFallMap

TINY = OptimizerConfig(samples=6, starts=1, max_iterations=3, dt=2e-3)


@pytest.mark.parametrize("two_phase", [True, False])
@pytest.mark.slow
def test_small_run_is_deterministic(two_phase):
    model = FallModel()
    problem = FallProblem(model, model.stand_angle + 0.2, 0.8, two_phase=two_phase, settings=TINY)
    a = optimize_fall(problem)
    b = optimize_fall(problem)
    np.testing.assert_array_equal(a.x, b.x)
    assert a.objective == b.objective
    assert a.x.shape == (problem.n_variables,)
    lo, hi = np.array(problem.bounds()).T
    assert np.all(a.x >= lo) and np.all(a.x <= hi)
    assert a.objective == pytest.approx(objective_value(problem, a.x, a.simulation))


def test_constraints_flag_a_squat_faster_than_free_fall():
    model = FallModel()
    problem = FallProblem(model, model.stand_angle + 0.2, 0.8)
    lmin = model.leg_length_range[0]
    # fold the leg to its shortest in 80 ms: the toes would have to pull the body down
    x = np.array([lmin, 0.08, lmin, 0.2, 0.0, 0.3, 0.0, 0.3])
    c = constraint_values(problem, problem.simulate(x))
    assert c[1] < 0.0  # toe ground reaction
    # a leisurely squat keeps the toes loaded
    x_slow = np.array([0.7, 0.6, 0.7, 0.2, 0.0, 0.3, 0.0, 0.3])
    assert constraint_values(problem, problem.simulate(x_slow))[1] > 0.0


def test_cached_optimisation_results(packaged_motion, bhr6p):
    """Both optimisations of the committed motion are feasible and reproducible."""
    meta = packaged_motion.metadata
    two, one = meta["two_phase"], meta["single"]
    assert two["feasible"] and one["feasible"]
    assert min(two["constraints"]) >= -1e-6 and min(one["constraints"]) >= -1e-6
    assert meta["chest_force_reduction"] == pytest.approx(
        1.0 - two["chest_force"] / one["chest_force"]
    )
    # re-simulating the stored optimum reproduces the stored events exactly
    config = ProtectiveMotionConfig()
    problem = fall_problem(WholeBodyFallMap(bhr6p, config), config)
    for stored, flag in ((two, True), (one, False)):
        sim = replace(problem, two_phase=flag).simulate(np.array(stored["x"]))
        assert sim.events.chest_force == pytest.approx(stored["chest_force"], rel=1e-12)
        assert sim.events.chest_time == pytest.approx(stored["chest_time"], rel=1e-12)
    assert two["knee_time"] < two["chest_time"]
    assert one["knee_time"] is None  # single model: no knee phase


def test_single_tipf_problem_and_replay_on_the_two_phase_fall():
    """The single TIPF model varies the leg but has no knee touchdown; replayed on the
    two-phase model the same profiles meet the ground at the knees first."""
    model = FallModel()
    two = FallProblem(model, model.stand_angle + 0.2, 0.8)
    tipf = replace(two, two_phase=False, telescopic=True)
    ipf = replace(two, two_phase=False)
    assert (two.n_variables, tipf.n_variables, ipf.n_variables) == (8, 8, 4)
    assert tipf.leg_varies and not ipf.leg_varies
    x = np.array([0.6, 0.3, 0.6, 0.3, 0.6, 0.3, 0.6, 0.3])
    planned = tipf.simulate(x)
    replayed = tipf.simulate(x, two_phase=True)
    assert np.isnan(planned.events.knee_time) and planned.ended
    assert np.isfinite(replayed.events.knee_time)
    assert replayed.events.knee_time < replayed.events.chest_time
    # the replay is the two-phase problem's own simulation of the same vector
    assert replayed.events.chest_force == pytest.approx(two.simulate(x).events.chest_force)
    # the phase-1 leg follows the profile in both
    np.testing.assert_allclose(planned.length[:50], replayed.length[:50])
    assert planned.knee_z.min() < 0.0  # the planned fall drives the knees through the ground


def test_an_extra_start_bounds_the_result(packaged_motion, bhr6p):
    """A feasible extra start is ranked with the others: the result is at least as good."""
    config = ProtectiveMotionConfig()
    problem = replace(
        fall_problem(WholeBodyFallMap(bhr6p, config), config),
        settings=replace(TINY, max_iterations=1, dt=1e-3),
    )
    x = np.array(packaged_motion.metadata["two_phase"]["x"])
    start = problem.simulate(x)
    assert np.all(constraint_values(problem, start) >= -1e-6)
    plain = optimize_fall(problem)
    warm = optimize_fall(problem, [x])
    assert warm.feasible
    assert warm.objective <= objective_value(problem, x, start) + 1e-12
    assert warm.objective < plain.objective  # the few random starts alone do worse


def test_a_shoulder_hold_adds_its_clearance_as_the_last_constraint(packaged_motion, bhr6p):
    config = ProtectiveMotionConfig()
    wmap = WholeBodyFallMap(bhr6p, config)
    x = np.array(packaged_motion.metadata["two_phase"]["x"])
    free = fall_problem(wmap, config)
    held = fall_problem(wmap, config, (0.9, 0.3))
    sim = free.simulate(x)
    base, more = constraint_values(free, sim), constraint_values(held, sim)
    np.testing.assert_allclose(more[:-1], base)
    assert more[-1] == pytest.approx(np.min(sim.shoulder_z[sim.t <= 0.3]) - 0.9)
