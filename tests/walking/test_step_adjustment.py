"""DCM step adjustment: exact superposition of translated steps, the law, its limits."""

import math

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.walking import WalkingConfig, generate_pattern, straight_walk
from wbcomp.walking.footsteps import Footstep
from wbcomp.walking.step_adjustment import (
    StepAdjuster,
    StepAdjustmentConfig,
    plan_sensitivities,
)

CFG = WalkingConfig(n_steps=4)


@pytest.fixture(scope="module")
def walk():
    plan = straight_walk(4, 0.30, 0.19)
    pattern = generate_pattern(plan, CFG)
    sens = plan_sensitivities(lambda p: generate_pattern(p, CFG), plan, pattern)
    return plan, pattern, sens


def _moved(plan, j, d):
    steps = tuple(
        s if i < j else Footstep(s.side, s.position + d, s.yaw) for i, s in enumerate(plan.steps)
    )
    return type(plan)(plan.left_start, plan.right_start, steps)


@pytest.mark.parametrize("j", [0, 2, 3])
def test_superposition_equals_the_regenerated_pattern(walk, j):
    plan, pattern, sens = walk
    d = np.array([0.07, -0.03, 0.0])
    moved = generate_pattern(_moved(plan, j, d), CFG)
    for name in ("com", "dcm", "vrp"):
        pred = getattr(pattern, name)[:, :2] + np.outer(getattr(sens, name)[:, j], d[:2])
        np.testing.assert_allclose(pred, getattr(moved, name)[:, :2], atol=1e-9)
    pred_feet = pattern.feet.position[:, :, :2] + sens.feet[:, :, j, None] * d[:2]
    np.testing.assert_allclose(pred_feet, moved.feet.position[:, :, :2], atol=1e-9)


def test_sensitivities_are_causal_and_reach_one(walk):
    _plan, pattern, sens = walk
    t_land = pattern.schedule.ends[pattern.schedule.ss_phases()[1]]
    # the feet before step 1 never move; after its landing its foot is fully translated
    k_land = pattern.index(t_land + 0.01)
    side = _plan.steps[1].index
    assert np.all(sens.feet[: pattern.index(0.5), :, 1] == 0.0)
    assert sens.feet[k_land, side, 1] == pytest.approx(1.0)
    assert sens.dcm[-1, 1] == pytest.approx(1.0) and sens.com[-1, 1] == pytest.approx(1.0, abs=1e-4)


def _adjuster(walk, **cfg):
    plan, pattern, sens = walk
    config = StepAdjustmentConfig(**cfg)
    adj = StepAdjuster(
        config, plan, sens, pattern.support, pattern.step, pattern.feet.swing_phase, CFG.dt
    )
    return adj, pattern


def _ss_samples(pattern, step):
    ss = np.flatnonzero((pattern.support >= 0) & (pattern.step == step))
    return ss


def test_no_error_no_adjustment(walk):
    adj, pattern = _adjuster(walk)
    for k in range(pattern.n_samples):
        adj.update(k, pattern.dcm[k], pattern.dcm[k], True, False)
    assert np.all(adj.delta == 0.0) and np.all(adj.offsets == 0.0)


def test_forward_error_moves_the_step_forward_within_its_limit(walk):
    adj, pattern = _adjuster(walk, max_forward=0.05, deadband=0.0)
    err = np.array([0.06, 0.0, 0.0])
    for k in _ss_samples(pattern, 1):
        adj.update(k, pattern.dcm[k] + err, pattern.dcm[k], True, False)
    assert adj.delta[1, 0] == pytest.approx(0.05)  # clipped
    assert adj.delta[1, 1] == 0.0 and np.all(adj.delta[[0, 2, 3]] == 0.0)


def test_small_error_inside_the_deadband_is_ignored(walk):
    adj, pattern = _adjuster(walk, deadband=0.01)
    for k in _ss_samples(pattern, 1):
        adj.update(k, pattern.dcm[k] + 0.009, pattern.dcm[k], True, False)
    assert np.all(adj.delta == 0.0)


def test_inward_moves_are_limited_more_than_outward(walk):
    plan, _, _ = walk
    j = 1
    outward = 1.0 if plan.steps[j].side == "left" else -1.0
    for sign, limit in ((-1.0, 0.02), (1.0, 0.06)):
        adj, pattern = _adjuster(walk, max_inward=0.02, max_outward=0.06, deadband=0.0)
        err = np.array([0.0, sign * outward * 0.05, 0.0])
        for k in _ss_samples(pattern, j):
            adj.update(k, pattern.dcm[k] + err, pattern.dcm[k], True, False)
        assert adj.delta[j, 1] * outward == pytest.approx(sign * limit)


def test_no_adjustment_after_touch_or_freeze_or_without_support(walk):
    adj, pattern = _adjuster(walk, deadband=0.0)
    err = np.array([0.02, 0.0, 0.0])
    for k in _ss_samples(pattern, 1):
        adj.update(k, pattern.dcm[k] + err, pattern.dcm[k], False, False)
        adj.update(k, pattern.dcm[k] + err, pattern.dcm[k], True, True)
    assert np.all(adj.delta == 0.0)
    swing = 1 - pattern.support[_ss_samples(pattern, 1)[0]]
    late = [k for k in _ss_samples(pattern, 1) if pattern.feet.swing_phase[k, swing] > 0.6]
    for k in late:
        adj.update(k, pattern.dcm[k] + err, pattern.dcm[k], True, False)
    assert np.all(adj.delta == 0.0)


def test_offsets_follow_the_sensitivities(walk):
    adj, pattern = _adjuster(walk, deadband=0.0)
    for j in (2, 3):  # the last two steps, the last one included
        for k in _ss_samples(pattern, j):
            adj.update(k, pattern.dcm[k] + 0.01, pattern.dcm[k], True, False)
    assert np.all(adj.delta[[2, 3]] != 0.0)
    k = pattern.n_samples - 1
    adj.update(k, pattern.dcm[k], pattern.dcm[k], True, False)
    s = adj.s
    assert np.all(adj.weight[[2, 3]] == 1.0)  # committed long ago
    np.testing.assert_allclose(adj.offsets[1], s.dcm[k] @ adj.delta, atol=1e-12)
    # at rest at the end the DCM is the CoM (the last step moves the final stance by half)
    np.testing.assert_allclose(adj.offsets[1], adj.final_com_offset, atol=1e-4)
    np.testing.assert_allclose(adj.offsets[0], adj.final_com_offset, atol=1e-12)
    np.testing.assert_allclose(adj.feet, s.feet[k] @ adj.delta, atol=1e-12)
    adj.reset()
    assert np.all(adj.delta == 0.0) and np.all(adj.weight == 0.0)


@pytest.mark.parametrize("gain", [0.5, 1.0])
def test_a_robot_that_tracks_the_reference_does_not_feed_the_step_back(walk, gain):
    """Closed loop: the measured DCM is the applied reference plus a constant error."""
    adj, pattern = _adjuster(walk, deadband=0.0, gain=gain, max_forward=1.0)
    err = np.array([0.004, 0.0, 0.0])
    last = None
    for k in _ss_samples(pattern, 1):
        applied = pattern.dcm[k].copy()
        applied[:2] += adj.offsets[1]  # the reference of the previous tick, tracked
        adj.update(k, applied + err, pattern.dcm[k], True, False)
        if adj.active_step == 1:
            last = k
        else:  # the adjustment of step 1 is over: its shift is not in the reference yet
            assert adj.weight[1] < 1.0 or k - last >= round(0.1 / CFG.dt)
    assert last is not None
    target = gain * err[0] / adj.s.dcm[last, 1]
    assert adj.delta[1, 0] == pytest.approx(target, rel=0.1)  # bounded, no run-away
    assert adj.delta[1, 0] < 2.0 * gain * err[0] / adj.config.min_sensitivity


def test_single_support_sensitivity_grows_as_the_lipm(walk):
    """In single support s_j^dcm grows as e^(ω t): the law's e / s_j(t) is e^(ω τ) e / s_j(t_td)."""
    _plan, pattern, sens = walk
    ss = _ss_samples(pattern, 1)
    omega = math.sqrt(CFG.g / CFG.com_height)
    k, k_td = ss[len(ss) // 2], ss[-1]
    ratio = sens.dcm[k_td, 1] / sens.dcm[k, 1]
    assert ratio == pytest.approx(math.exp(omega * (pattern.t[k_td] - pattern.t[k])), rel=1e-3)


@pytest.mark.parametrize(
    ("key", "value"),
    [("gain", 0.0), ("gain", 1.5), ("max_inward", -0.01), ("freeze_phase", 2.0)],
)
def test_bad_config_names_the_field(key, value):
    with pytest.raises(ConfigError, match=key):
        StepAdjustmentConfig.from_dict({key: value}, "controller.config.step_adjustment")
    assert math.isfinite(StepAdjustmentConfig().gain)
