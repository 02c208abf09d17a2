"""Every shipped task's verdict and headline metrics do not depend on the substep.

The default substep (``SimConfig.substep``) is chosen so that a run at a 4x finer substep
gives the same verdict (fallen or not), the same largest torso tilt and the same peak
contact forces per body (period means, see ``ContactSimulator.ground_truth``) within
10 %, with floors for readings near zero: 0.1 deg of tilt, 5 % of the robot's weight.
The peaks of a stiff impact (``fall_forward``) are step-dependent; their means over
20 ms (``peak_contact_force_20ms_N``) are not, on either plant. The blind touchdown of
``walk_uneven``'s left sole on the box top is such an impact too: its verdict, tilt and
20 ms peaks agree, its per-tick peak not within 10 % (a strict xfail). On ``walk_ramp``
the right swing sole scuffs the ramp before its touch-down, and that touch-down's peaks
(per tick and over 20 ms) differ (strict xfails). The blind walk over ``walk_rough``'s
field gets the same verdict at the default and a 4x finer step on both plants, on two
seeds of the field, one that walks and one that falls (``ROUGH_SEEDS``).
"""

from __future__ import annotations

import pytest

from wbcomp.runner import available_tasks, run_task
from wbcomp.sim import SimConfig
from wbcomp.sim.mujoco import MujocoConfig

REL = 0.10
TILT_FLOOR = 0.1  # [deg]
FORCE_FLOOR = 0.05  # fraction of m g
#: The right swing sole scuffs the ramp 0.3 s before its touch-down (4.9 s): one F/T
#: sample of 94 N at the default substep, 484 N at the 4x finer one. The z axis of Eq. (18)
#: retracts the swinging foot by 15 mm against 7 mm, and it touches down 40 ms later and
#: harder (1854 N against 1414 N, over 20 ms 1408 against 1119 N); tilt and verdict agree.
_RAMP_SCUFF = (
    "the right swing sole scuffs the ramp before its touch-down, one F/T sample of 94 N "
    "at 0.5 ms and 484 N at 0.125 ms: its retraction and touch-down differ (peak 1854 "
    "against 1414 N, over 20 ms 1408 against 1119 N)"
)
#: Tasks whose peak impact forces are not converged at the default substep.
CHAOTIC = {
    "fall_forward": "a fall onto torque-saturated arms: the impact peaks (hands, knees, "
    "chest) change by 20-60 % between 0.5 and 0.125 ms; its tilt, verdict and the 20 ms peaks of "
    "its soles and hands do not",
    "walk_uneven": "the left sole lands blind on the box top, an impact on a rigid sole plate: "
    "its peak is 2236 N at 0.5 ms and 1705 N at 0.125 ms (over 20 ms 1484 and 1384 N)",
    "walk_ramp": _RAMP_SCUFF,
}


def _close(a: float, b: float, floor: float) -> bool:
    return abs(a - b) <= max(REL * max(abs(a), abs(b)), floor)


@pytest.fixture(scope="module")
def runs(bhr6p):
    """Task -> (metrics at the default substep, at a 4x finer one), run once per task."""
    cache: dict[str, tuple[dict, dict]] = {}

    def get(task: str) -> tuple[dict, dict]:
        if task not in cache:
            fine = {"sim.substep": SimConfig().substep / 4.0}
            cache[task] = (
                run_task(task, robot=bhr6p).metrics,
                run_task(task, overrides=fine, robot=bhr6p).metrics,
            )
        return cache[task]

    return get


def _tasks_but(expected_failures: dict[str, str]) -> list:
    """Every shipped task, those of ``expected_failures`` as strict xfails with its reason."""
    return [
        pytest.param(t, marks=pytest.mark.xfail(reason=expected_failures[t], strict=True))
        if t in expected_failures
        else t
        for t in sorted(available_tasks())
    ]


@pytest.mark.slow
@pytest.mark.parametrize("task", sorted(available_tasks()))
def test_verdict_agrees_with_a_4x_finer_substep(runs, task):
    coarse, finer = runs(task)
    assert coarse["fallen"] == finer["fallen"]


#: Tasks whose largest torso tilt is not converged at the default substep.
TILTING: dict[str, str] = {}


@pytest.mark.slow
@pytest.mark.parametrize("task", _tasks_but(TILTING))
def test_tilt_agrees_with_a_4x_finer_substep(runs, task):
    coarse, finer = runs(task)
    tilt = (coarse["max_torso_tilt_deg"], finer["max_torso_tilt_deg"])
    assert _close(*tilt, TILT_FLOOR), tilt


@pytest.mark.slow
@pytest.mark.parametrize("task", _tasks_but(CHAOTIC))
def test_peak_forces_agree_with_a_4x_finer_substep(bhr6p, runs, task):
    _assert_peaks_close(*runs(task), "peak_contact_force_N", bhr6p.mass * 9.81)


#: Tasks whose 20 ms peaks are not converged at the default substep.
UNSETTLED: dict[str, str] = {"walk_ramp": _RAMP_SCUFF}


@pytest.mark.slow
@pytest.mark.parametrize("task", _tasks_but(UNSETTLED))
def test_20ms_peak_forces_agree_with_a_4x_finer_substep(bhr6p, runs, task):
    _assert_peaks_close(*runs(task), "peak_contact_force_20ms_N", bhr6p.mass * 9.81)


@pytest.mark.slow
def test_fall_forward_20ms_peak_forces_agree_with_a_4x_finer_mujoco_step(bhr6p):
    coarse, finer = (
        run_task("fall_forward", overrides={"sim.backend": "mujoco", **extra}, robot=bhr6p).metrics
        for extra in ({}, _finer_step("mujoco"))
    )
    assert coarse["fallen"] == finer["fallen"]
    _assert_peaks_close(coarse, finer, "peak_contact_force_20ms_N", bhr6p.mass * 9.81)


#: Seeds of ``walk_rough``'s field whose verdicts are checked on both plants: 0 walks, 3 falls
#: on both (docs/simulation.md has seeds 1, 2 and 4 as well).
ROUGH_SEEDS = (0, 3)


def _finer_step(backend: str) -> dict:
    """The override of a 4x finer step on ``backend``: the substep, or MuJoCo's time step."""
    if backend == "mujoco":
        return {"sim.mujoco.timestep": MujocoConfig().timestep / 4.0}
    return {"sim.substep": SimConfig().substep / 4.0}


@pytest.mark.slow
@pytest.mark.parametrize("backend", ["builtin", "mujoco"])
@pytest.mark.parametrize("seed", ROUGH_SEEDS)
def test_rough_field_verdict_agrees_with_a_4x_finer_step(bhr6p, backend, seed):
    field = {"sim.backend": backend, "terrain.rough.seed": seed}
    coarse, finer = (
        run_task("walk_rough", overrides={**field, **extra}, robot=bhr6p).metrics
        for extra in ({}, _finer_step(backend))
    )
    assert coarse["fallen"] == finer["fallen"]


def _assert_peaks_close(coarse: dict, finer: dict, key: str, weight: float) -> None:
    for body, force in coarse[key].items():
        pair = (force, finer[key][body])
        assert _close(*pair, FORCE_FLOOR * weight), (key, body, pair)
