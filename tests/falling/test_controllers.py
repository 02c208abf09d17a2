"""The ``arm_compliance`` and ``fall_protection`` runner controllers on synthetic sensor data."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.falling.controllers import (
    ArmComplianceController,
    FallProtectionConfig,
    FallProtectionController,
)
from wbcomp.runner.controller import ControllerContext, available_controllers, make_controller
from wbcomp.sim.observation import ImuReading, Observation, Wrench

DT = 0.004


@pytest.fixture(scope="module")
def context(bhr6p):
    return ControllerContext(robot=bhr6p, dt=DT, q_init=np.array(bhr6p.q_stand))


def observation(robot, t, pitch=0.0, rate=0.0, q_joints=None):
    """Sensors of the standing robot rotated forwards by ``pitch`` [rad] at ``rate`` [rad/s]."""
    qj = np.array(robot.q_stand[7:]) if q_joints is None else q_joints
    R_base = pin.utils.rotate("y", pitch)
    q = robot.configuration(qj, rotation=R_base)
    R_imu = robot.frame_placement(q, robot.frames.imu).rotation
    gyro = R_imu.T @ np.array([0.0, rate, 0.0])
    zero = np.zeros(3)
    ft = {"l_ft": Wrench(zero, zero), "r_ft": Wrench(zero, zero)}
    imu = ImuReading(R_imu, gyro, R_imu.T @ np.array([0.0, 0.0, 9.81]))
    return Observation(t, qj, np.zeros(robot.n_joints), ft, imu)


def falling(robot, controller, rate=1.0, duration=0.6):
    """Feed a fall at constant pitch rate from upright; returns the commands."""
    n = round(duration / DT)
    obs0 = observation(robot, 0.0)
    controller.reset(obs0)
    out = []
    for k in range(n):
        t = k * DT
        out.append((t, controller.step(observation(robot, t, rate * t, rate))))
    return out


def test_registered_with_the_runner():
    names = available_controllers()
    assert "arm_compliance" in names and "fall_protection" in names


# ---------------------------------------------------------------------------- config
def test_switches_and_mappings():
    cfg = FallProtectionConfig.from_dict(
        {
            "inner": {"name": "walking", "config": {"mode": "stand"}},
            "detection": {"detector": {"tilt_threshold": 0.3}},
            "protective_motion": False,
            "arm_compliance": {"enabled": False, "preset": "paper"},
        }
    )
    assert cfg.inner.name == "walking" and cfg.inner.config == {"mode": "stand"}
    assert cfg.detection.enabled and cfg.detection.detector.tilt_threshold == 0.3
    assert not cfg.protective_motion.enabled
    assert not cfg.arm_compliance.enabled and cfg.arm_compliance.impact.stiffness == 2e5
    assert not FallProtectionConfig.from_dict({"detection": False}).detection.enabled
    hold = FallProtectionConfig.from_dict({"arm_hold": {"offset_limit": [0.3, 0.1, 0.3]}}).arm_hold
    assert hold.enabled and hold.offset_limit == (0.3, 0.1, 0.3)
    assert not FallProtectionConfig.from_dict({"arm_hold": False}).arm_hold.enabled


@pytest.mark.parametrize(
    ("data", "path"),
    [
        ({"stages": {}}, "c.stages"),
        ({"detection": "maybe"}, "c.detection"),
        ({"detection": {"detector": {"tilt": 1.0}}}, "c.detection.detector.tilt"),
        ({"detection": {"act": 1}}, "c.detection.act"),
        ({"protective_motion": {"start": "now"}}, "c.protective_motion.start"),
        ({"protective_motion": {"blend_time": -1.0}}, "c.protective_motion.blend_time"),
        ({"arm_compliance": {"impact": {"damping": 0.0}}}, "c.arm_compliance.impact.damping"),
        ({"inner": {"name": ""}}, "c.inner.name"),
        ({"arm_hold": {"hold": 1.0}}, "c.arm_hold.hold"),
        ({"arm_hold": {"delay": -0.1}}, "c.arm_hold.delay"),
        ({"arm_hold": {"offset_limit": [0.3, 0.1]}}, "c.arm_hold.offset_limit"),
        ({"arm_hold": {"offset_limit": [0.3, -0.1, 0.3]}}, "c.arm_hold.offset_limit.1"),
        ({"arm_hold": "sometimes"}, "c.arm_hold"),
    ],
)
def test_bad_config_names_the_path(data, path):
    with pytest.raises(ConfigError) as err:
        FallProtectionConfig.from_dict(data, path="c")
    assert err.value.path == path


def test_inner_config_errors_name_their_path(bhr6p, context):
    with pytest.raises(ConfigError) as err:
        make_controller(
            "fall_protection", bhr6p, DT, {"inner": {"name": "hold", "config": {"x": 1}}}, context
        )
    assert err.value.path == "controller.config.inner.config.x"


# ---------------------------------------------------------------------------- arm_compliance
def test_arm_compliance_adds_nothing_with_the_hands_up(bhr6p, context):
    ctrl = ArmComplianceController(bhr6p, DT, {"inner": {"name": "hold"}}, context)
    ctrl.reset(observation(bhr6p, 0.0))
    for k in range(20):
        cmd = ctrl.step(observation(bhr6p, k * DT))
    assert np.array_equal(cmd.q, bhr6p.q_stand[7:])
    assert {"arm/offsets", "arm/hand_height", "arm/force", "arm/torque"} <= set(cmd.info)
    assert ctrl.metrics()["max_arm_offset_rad"] == 0.0


# ---------------------------------------------------------------------------- fall_protection
def test_normal_control_until_the_fall_then_the_protective_motion(bhr6p, context):
    ctrl = FallProtectionController(bhr6p, DT, {}, context)
    motion = ctrl.motion
    steps = falling(bhr6p, ctrl, rate=1.0, duration=0.6)
    hold = np.asarray(bhr6p.q_stand[7:])
    t_det = ctrl.detection_time
    assert t_det is not None
    # the detector's rule: tilt > min_tilt, rate > 0.5 rad/s, tilt + 0.2·rate > 0.3 rad,
    # 3 samples; at 1 rad/s the tilt is t (the rate condition holds from the start)
    rule = ctrl.config.detection.detector
    first = max(rule.min_tilt, rule.tilt_threshold - rule.prediction_horizon * 1.0)
    assert first < t_det * 1.0 <= first + 4 * DT
    t_start = ctrl.motion_start
    cfg = ctrl.config.protective_motion
    assert t_start is not None and t_start >= t_det
    assert t_start * 1.0 >= cfg.motion.initial_tilt - 1e-9 or t_start - t_det >= cfg.max_wait
    body = np.setdiff1d(np.arange(bhr6p.n_joints), ctrl._idx)
    for t, cmd in steps:
        if t < t_det:  # normal control (hold), nothing added
            assert np.array_equal(cmd.q, hold) and cmd.info["fall/detected"] == 0.0
        elif t < t_start:  # waiting for the planned tilt: frozen command
            assert np.allclose(cmd.q[body], hold[body])
        else:
            tau = t + DT - t_start
            if tau >= cfg.blend_time:
                assert np.allclose(cmd.q[body], motion.sample(tau)[body])
            assert cmd.info["fall/motion_time"] == pytest.approx(t - t_start)
    # the blend starts from the last command: no jump at the start
    first = next(cmd for t, cmd in steps if t >= t_start)
    assert np.max(np.abs(first.q[body] - hold[body])) < 0.01
    m = ctrl.metrics()
    assert m["detection_time_s"] == t_det and m["motion_start_time_s"] == t_start


def test_detection_off_never_leaves_normal_control(bhr6p, context):
    ctrl = FallProtectionController(bhr6p, DT, {"detection": False}, context)
    for _, cmd in falling(bhr6p, ctrl):
        assert np.array_equal(cmd.q, bhr6p.q_stand[7:])
    assert ctrl.detection_time is None


def test_monitor_only_detects_but_keeps_normal_control(bhr6p, context):
    ctrl = FallProtectionController(bhr6p, DT, {"detection": {"act": False}}, context)
    steps = falling(bhr6p, ctrl)
    assert ctrl.detection_time is not None and ctrl.motion_start is None
    assert all(np.array_equal(cmd.q, bhr6p.q_stand[7:]) for _, cmd in steps)
    assert steps[-1][1].info["fall/detected"] == 1.0


def test_protective_motion_off_freezes_the_last_command(bhr6p, context):
    config = {
        "inner": {"name": "hold", "config": {"oscillation": {"amplitude": 0.1}}},
        "protective_motion": False,
    }
    ctrl = FallProtectionController(bhr6p, DT, config, context)
    assert ctrl.motion is None
    steps = falling(bhr6p, ctrl)
    t_det = ctrl.detection_time
    before = [cmd for t, cmd in steps if t < t_det]
    after = [cmd for t, cmd in steps if t >= t_det]
    body = np.setdiff1d(np.arange(bhr6p.n_joints), ctrl._idx)
    # frozen at the inner command of the detecting tick
    assert len(after) > 10 and all(np.array_equal(c.q[body], after[0].q[body]) for c in after)
    assert not np.array_equal(before[0].q, after[0].q)  # the inner command was moving


def test_motion_file_is_played_and_bad_files_are_reported(bhr6p, context, tmp_path):
    ref = FallProtectionController(bhr6p, DT, {}, context).motion
    path = tmp_path / "motion.npz"
    ref.save(path)
    ctrl = FallProtectionController(bhr6p, DT, {"protective_motion": {"file": str(path)}}, context)
    assert np.array_equal(ctrl.motion.q, ref.q)
    with pytest.raises(ConfigError) as err:
        FallProtectionController(
            bhr6p, DT, {"protective_motion": {"file": str(tmp_path / "none.npz")}}, context
        )
    assert err.value.path == "controller.config.protective_motion.file"
