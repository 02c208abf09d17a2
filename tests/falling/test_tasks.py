"""The falling tasks in the simulator: arm_lowering (Fig. 8a), fall_forward (Fig. 8b), and the
fall detector on the standing and walking tasks."""

from __future__ import annotations

import numpy as np
import pytest

from experiments.falling import MODES, run_falling_task
from wbcomp.runner import load_task, run_task


@pytest.fixture(scope="module")
def lowering(bhr6p):
    compliant = run_falling_task("arm_lowering", robot=bhr6p)
    rigid = run_falling_task("arm_lowering", MODES["rigid"], robot=bhr6p)
    return compliant, rigid


@pytest.fixture(scope="module")
def fall(bhr6p):
    short = {"duration": 2.5}
    return {
        mode: run_falling_task("fall_forward", {**short, **MODES[mode]}, robot=bhr6p)
        for mode in ("compliant", "rigid", "none")
    }


# ---------------------------------------------------------------------------- arm_lowering
@pytest.mark.slow
def test_hand_height_estimate_matches_the_simulated_hand_within_5mm(lowering):
    result, _ = lowering
    log = result.log
    knees = np.stack(
        [np.linalg.norm(log[f"gt/contact/{k}/force"], axis=1) for k in ("l_knee", "r_knee")]
    )
    assert np.all(knees.max(axis=0)[25:] > 20.0)  # kneeling throughout (after settling)
    assert result.metrics["hand_height_error_m"] < 0.005


@pytest.mark.slow
def test_arms_yield_when_lowered_and_return_when_lifted(lowering):
    result, _ = lowering
    m, log = result.metrics, result.log
    t = log["t"]
    offsets = np.abs(log["ctrl/arm/offsets"]).max(axis=1)
    hoist = result.task.actions[0].keyframes  # [[t, z], ...]: hold, lower, hold, lift
    lowered_at, lifted_at = hoist[2][0], hoist[4][0]
    assert offsets[t <= hoist[1][0]].max() == 0.0  # nothing before the lowering
    assert offsets[np.searchsorted(t, lowered_at)] > 0.2  # yielded while lowered [rad]
    assert m["max_arm_offset_rad"] > 0.2
    assert m["arm_return_time_s"] < 1.0  # back within 1 s once the hands are above h0
    assert offsets[-1] < 0.01 and t[-1] > lifted_at


@pytest.mark.slow
def test_compliant_arms_press_less_than_rigid_arms(lowering):
    compliant, rigid = lowering
    assert rigid.metrics["peak_hand_force_N"] > 100.0  # rigid hands carry the robot
    assert compliant.metrics["peak_hand_force_N"] < 0.5 * rigid.metrics["peak_hand_force_N"]
    assert rigid.metrics["max_arm_offset_rad"] == 0.0


# ---------------------------------------------------------------------------- fall_forward
@pytest.mark.slow
def test_fall_is_detected_soon_after_the_push_and_before_any_contact(fall):
    m = fall["compliant"].metrics
    assert m["fallen"]
    delay = m["detection_delay_s"]
    assert delay is not None and 0.0 < delay < 0.45  # at the task push (1.45x the smallest)
    first_contact = min(m["hand_contact_time_s"], m["knee_contact_time_s"])
    assert m["detection_time_s"] < first_contact and m["detection_time_s"] < m["fall_time_s"]


@pytest.mark.slow
def test_knees_and_hands_land_before_the_chest(fall):
    m = fall["compliant"].metrics
    chest = m["chest_contact_time_s"]  # None: the chest never touches
    assert m["knee_contact_time_s"] is not None and m["hand_contact_time_s"] is not None
    if chest is not None:
        assert m["knee_contact_time_s"] < chest and m["hand_contact_time_s"] < chest


@pytest.mark.slow
def test_chest_never_hits_harder_than_the_hands(fall):
    m = fall["compliant"].metrics
    assert m["peak_hand_force_N"] > 100.0  # the hands do take the landing
    assert m["peak_chest_force_N"] <= m["peak_hand_force_N"]
    assert m["peak_knee_force_N"] > 100.0  # so do the knees
    # the 20 ms means are below the single-sample peaks, and still a landing
    assert 100.0 < m["peak_hand_force_window_N"] <= m["peak_hand_force_N"]
    assert m["peak_chest_force_window_N"] <= m["peak_hand_force_window_N"]


@pytest.mark.slow
def test_landed_arms_hold_their_offsets(fall):
    """After the touchdown (+ delay + the support move) the applied offsets stop changing."""
    result = fall["compliant"]
    log, m = result.log, result.metrics
    t = log["t"]
    offsets = log["ctrl/arm/offsets"]
    hold = result.task.controller.config["arm_hold"]
    limit = np.tile(hold["offset_limit"], 2)
    assert np.all(np.abs(offsets) <= limit + 1e-12)
    settled = hold["delay"] + hold.get("support_time", 0.0) + 0.1
    late = t > m["hand_contact_time_s"] + settled
    assert late.sum() > 50 and np.ptp(offsets[late], axis=0).max() == 0.0
    # latch: before the freeze no |offset| ever shrinks
    early = t <= m["hand_contact_time_s"]
    mag = np.abs(offsets[early])
    assert np.all(np.diff(mag, axis=0) >= -1e-12)


@pytest.mark.slow
def test_compliant_arms_cut_the_hand_impact_and_protection_cuts_the_chest_impact(fall):
    c, r, n = (fall[k].metrics for k in ("compliant", "rigid", "none"))
    assert c["peak_hand_force_N"] <= 0.6 * r["peak_hand_force_N"]  # >= 40 % less
    assert c["peak_chest_force_N"] < 0.5 * n["peak_chest_force_N"]
    assert n["detection_time_s"] is None


@pytest.mark.slow
def test_protection_keeps_the_chest_off_the_ground(fall):
    c, n = (fall[k].metrics for k in ("compliant", "none"))
    assert c["peak_chest_force_N"] < 0.5 * n["peak_chest_force_N"]
    assert c["peak_chest_force_N"] == 0.0  # the chest does not touch the ground


@pytest.fixture(scope="module")
def resting(bhr6p):
    """fall_forward on MuJoCo until the robot rests, with and without the resting posture."""
    base = {"duration": 3.0, "sim.backend": "mujoco"}
    cases = {"rest": {}, "no_rest": {"controller.config.rest": False}}
    return {
        name: run_falling_task("fall_forward", {**base, **extra}, robot=bhr6p)
        for name, extra in cases.items()
    }


def _late_knee_force(result, window: float = 0.2) -> float:
    """[N] mean force of both knees together over the last ``window`` [s]."""
    log = result.log
    t = np.asarray(log["t"])
    knees = sum(np.linalg.norm(log[f"gt/contact/{k}/force"], axis=1) for k in ("l_knee", "r_knee"))
    return float(np.asarray(knees)[t > t[-1] - window].mean())


@pytest.mark.slow
def test_the_robot_rests_on_its_knees_and_hands(fall, resting):
    """The legs keep their kneel: the knees carry most of the 490 N weight at rest."""
    for result in (fall["compliant"], resting["rest"]):
        assert _late_knee_force(result) > 200.0
        assert result.metrics["peak_chest_force_N"] == 0.0
    assert _late_knee_force(resting["no_rest"]) < 20.0  # on the toes and hands instead


@pytest.mark.slow
def test_resting_arms_keep_a_20_percent_torque_margin_on_mujoco(resting):
    rest, no_rest = resting["rest"].metrics, resting["no_rest"].metrics
    assert rest["rest_arm_torque_margin"] >= 0.2
    assert no_rest["rest_arm_torque_margin"] < 0.05  # the shoulders at their torque limit
    assert rest["came_to_rest"]


@pytest.mark.slow
@pytest.mark.xfail(
    strict=True,
    reason="the built-in plant's loaded elbows, bent for the touchdown, are back-driven to "
    "their fold and straighten only 1-1.5 s later: no margin yet 1 s after the landing "
    "(keeping the shoulders' yield instead lands the chest on some plants)",
)
def test_resting_arms_keep_a_20_percent_torque_margin_on_the_builtin_plant(fall):
    assert fall["compliant"].metrics["rest_arm_torque_margin"] >= 0.2


# ---------------------------------------------------------------------------- detector
#: Tasks the robot stands or walks through -> shortened duration [s] (None: the whole task,
#: walk_uneven walks its whole plan over its box, docs/walking.md).
DETECTOR_TASKS = {
    "stand_flat": 5.0,
    "stand_on_obstacle": 4.0,
    "walk_flat": 6.0,
    "walk_uneven": None,
}


@pytest.mark.parametrize(
    "name",
    [
        "stand_flat",
        *(pytest.param(n, marks=pytest.mark.slow) for n in DETECTOR_TASKS if n != "stand_flat"),
    ],
)
def test_detector_never_fires_unless_the_robot_falls(bhr6p, name):
    """Monitor-only detection around each task's own controller: the robot stays up and the
    detector fires on no tick."""
    spec = load_task(name).config.controller
    wrapped = {
        "name": "fall_protection",
        "config": {
            "inner": {"name": spec.name, "config": spec.config},
            "detection": {"act": False},
        },
    }
    overrides = {"controller": wrapped}
    if DETECTOR_TASKS[name] is not None:
        overrides["duration"] = DETECTOR_TASKS[name]
    result = run_task(name, overrides=overrides, robot=bhr6p)
    assert not result.metrics["fallen"]
    assert result.metrics["detection_time_s"] is None
    assert not np.any(result.log["ctrl/fall/detected"])
