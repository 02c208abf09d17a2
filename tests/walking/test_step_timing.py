"""DCM step timing: the lead of a DCM ahead of its reference, the clock rate, the timer."""

import math

import numpy as np
import pytest

import wbcomp
from wbcomp.exceptions import ConfigError
from wbcomp.walking.controller import WalkingController, WalkingControllerConfig
from wbcomp.walking.step_timing import StepTimer, StepTimingConfig, clock_rate, dcm_lead

OMEGA = math.sqrt(9.81 / 0.7)
DT = 0.004
FORWARD = np.array([1.0, 0.0])


@pytest.mark.parametrize("delta", [0.02, 0.1, 0.3])
def test_the_lead_is_the_time_the_reference_needs_to_reach_the_measured_dcm(delta):
    # single support, constant VRP: the reference offset b_d grows as b_d e^(omega t)
    b_ref = 0.05
    b_meas = b_ref * math.exp(OMEGA * delta)
    assert dcm_lead(b_meas, b_ref, OMEGA, 0.0, 0.01) == pytest.approx(delta)
    # the margin the ZMP holds is taken off the measured DCM's offset
    assert dcm_lead(b_meas + 0.03, b_ref, OMEGA, 0.03, 0.01) == pytest.approx(delta)


def test_no_lead_behind_within_the_margin_or_near_the_vrp():
    assert dcm_lead(0.04, 0.05, OMEGA, 0.0, 0.01) == 0.0  # behind
    assert dcm_lead(0.059, 0.05, OMEGA, 0.01, 0.01) == 0.0  # inside the margin
    assert dcm_lead(0.061, 0.05, OMEGA, 0.01, 0.01) > 0.0
    assert dcm_lead(0.2, 0.005, OMEGA, 0.0, 0.01) == 0.0  # reference at the VRP


def test_clock_rate_takes_the_lead_in_and_is_clipped():
    assert clock_rate(0.0, 0.05, 2.0) == 1.0
    assert clock_rate(-0.1, 0.05, 2.0) == 1.0
    assert clock_rate(0.02, 0.05, 2.0) == pytest.approx(1.4)
    assert clock_rate(1.0, 0.05, 2.0) == 2.0


def _timer(**cfg):
    return StepTimer(StepTimingConfig(enabled=True, **cfg), OMEGA, DT)


def _ahead(timer, xi, xi_d=(0.05, 0.0), single_support=True, heading=FORWARD):
    dcm = (np.asarray(xi), np.asarray(xi_d))
    return timer.update(dcm, np.zeros(2), heading, single_support)


def test_the_timer_leads_only_in_single_support_and_never_goes_back():
    timer = _timer(deadband=0.0, max_rate=1.5)
    assert _ahead(timer, (0.1, 0.0), single_support=False) == 0.0
    leads = [_ahead(timer, (0.1, 0.0)) for _ in range(10)]
    assert np.all(np.diff(leads) > 0.0)
    # the rate limit: at most (max_rate - 1) dt per tick
    assert leads[-1] == pytest.approx(10 * 0.5 * DT)
    assert _ahead(timer, (0.02, 0.0)) == pytest.approx(leads[-1])  # behind
    assert timer.rate == 1.0
    timer.reset()
    assert timer.lead == 0.0


def test_a_late_touch_down_stops_the_clock_and_gives_the_lead_back():
    timer = _timer(deadband=0.0)
    leads = [_ahead(timer, (0.1, 0.0)) for _ in range(3)]
    # waiting: the pattern's time t + lead holds still, the lead given back down to zero
    assert timer.update((np.zeros(2), np.zeros(2)), np.zeros(2), FORWARD, True, True) == (
        pytest.approx(leads[-1] - DT)
    )
    assert timer.rate == 0.0
    for _ in range(10):
        timer.update((np.zeros(2), np.zeros(2)), np.zeros(2), FORWARD, True, True)
    assert timer.lead == 0.0 and timer.rate == 1.0  # no lead: the plan's timing goes on


def test_the_lead_is_measured_along_the_heading():
    timer = _timer(deadband=0.0)
    assert _ahead(timer, (0.05, 0.2)) == 0.0  # ahead sideways only: no lead
    turned = np.array([0.0, 1.0])  # the path heads along y: the same error is ahead
    assert _ahead(timer, (0.0, 0.1), (0.0, 0.05), heading=turned) > 0.0


def test_switch_and_errors_in_the_controller_config():
    cfg = WalkingControllerConfig.from_dict({"step_timing": True})
    assert cfg.step_timing.enabled and not WalkingControllerConfig().step_timing.enabled
    with pytest.raises(ConfigError, match=r"step_timing\.max_rate"):
        WalkingControllerConfig.from_dict({"step_timing": {"max_rate": 1.0}})


def test_the_controller_reads_its_pattern_ahead_by_the_lead():
    robot = wbcomp.load_robot("bhr6p")
    ctrl = WalkingController(robot, DT, {"step_timing": True, "walking": {"n_steps": 2}})
    off = WalkingController(robot, DT, {"walking": {"n_steps": 2}})
    assert off.step_timer is None and ctrl.step_timer is not None
    ctrl.step_timer.lead = 0.1
    assert ctrl.pattern_index(1.0) == ctrl.pattern.index(1.1) != off.pattern_index(1.0)
