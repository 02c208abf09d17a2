"""The ``arm_compliance`` and ``fall_protection`` runner controllers on synthetic sensor data."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.falling.arm_compliance import ArmComplianceState
from wbcomp.falling.controller_config import FallProtectionConfig
from wbcomp.falling.controllers import ArmComplianceController, FallProtectionController
from wbcomp.interfaces import ImuReading, Observation, Wrench
from wbcomp.runner.controller import ControllerContext, available_controllers, make_controller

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
        ({"arm_hold": {"limit_mode": "wind"}}, "c.arm_hold.limit_mode"),
        ({"arm_hold": {"latch": 1}}, "c.arm_hold.latch"),
        ({"arm_hold": {"brake_deceleration": 50.0}}, "c.arm_hold.brake_deceleration"),
        (
            {"arm_hold": {"offset_limit": [0.3, 0.1, 0.3], "brake_deceleration": 0.0}},
            "c.arm_hold.brake_deceleration",
        ),
        ({"arm_hold": {"support_fraction": 1.5}}, "c.arm_hold.support_fraction"),
        ({"arm_hold": {"support_time": 0.0}}, "c.arm_hold.support_time"),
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


# ---------------------------------------------------------------------------- arm_hold
def hold_sequence(ctrl, offsets, heights=None):
    """Applied offsets of ``_hold_offsets`` for a sequence of compliance outputs (n, 6)."""
    out = []
    for k, dq in enumerate(offsets):
        h = np.full(2, 0.05) if heights is None else heights[k]
        state = ArmComplianceState(np.asarray(dq, float), h, np.zeros(2), np.zeros(2), np.zeros(6))
        out.append(ctrl._hold_offsets(k * DT, state))
    return np.array(out)


def test_stroke_limit_is_in_the_core_by_default(bhr6p, context):
    limit = [0.3, 0.1, 0.3]
    ctrl = FallProtectionController(bhr6p, DT, {"arm_hold": {"offset_limit": limit}}, context)
    assert ctrl.config.arm_hold.limit_mode == "core" and not ctrl.config.arm_hold.latch
    assert np.array_equal(ctrl.arms._stroke, np.tile(limit, 2))
    clip = {"arm_hold": {"offset_limit": limit, "limit_mode": "clip"}}
    assert FallProtectionController(bhr6p, DT, clip, context).arms._stroke is None


def test_latch_keeps_each_yield_until_the_freeze(bhr6p, context):
    config = {"arm_hold": {"offset_limit": [0.3, 0.1, 0.3], "latch": True}}
    ctrl = FallProtectionController(bhr6p, DT, config, context)
    ramp = np.concatenate([np.linspace(0.0, 0.2, 10), np.linspace(0.2, 0.05, 10)])
    offsets = np.outer(ramp, [-1.0, 0.5, -1.0, -1.0, -0.5, -1.0])
    applied = hold_sequence(ctrl, offsets)
    peak = offsets[9]
    assert np.allclose(applied[:10], offsets[:10])  # follows while the yield grows
    assert np.allclose(applied[10:], peak)  # keeps it when the core comes back
    free = FallProtectionController(bhr6p, DT, {"arm_hold": {"latch": False}}, context)
    assert np.allclose(hold_sequence(free, offsets), offsets)


def test_latch_and_hold_reproduce_the_windup_of_a_saturated_stroke(bhr6p, context):
    """Core bound + latch gives what the clipped, wound-up core gave once saturated."""
    limit = np.tile([0.3, 0.1, 0.3], 2)
    ramp = np.concatenate([np.linspace(0.0, 2.0, 20), np.linspace(2.0, 1.2, 10)])
    core = np.outer(ramp, -limit)  # wound up to twice the stroke, then back to 1.2x
    clip = FallProtectionController(
        bhr6p, DT, {"arm_hold": {"offset_limit": limit[:3].tolist(), "limit_mode": "clip"}}, context
    )
    latched = FallProtectionController(
        bhr6p, DT, {"arm_hold": {"offset_limit": limit[:3].tolist(), "latch": True}}, context
    )
    wound = hold_sequence(clip, core)  # the clip sees the wound-up core
    bounded = hold_sequence(latched, np.clip(core, -limit, limit))  # what the core now gives
    assert np.allclose(wound, bounded)


def test_freeze_after_the_touchdown_delay(bhr6p, context):
    config = {"arm_hold": {"delay": 4.5 * DT, "contact_height": 0.005}}
    ctrl = FallProtectionController(bhr6p, DT, config, context)
    n = 30
    offsets = np.outer(np.linspace(0.0, 0.3, n), np.ones(6))
    heights = np.full((n, 2), 0.05)
    heights[10:, 0] = 0.0  # the left hand lands at tick 10
    applied = hold_sequence(ctrl, offsets, heights)
    assert np.allclose(applied[15:, :3], offsets[15, :3])  # frozen 4.5 -> 5 ticks later
    assert np.allclose(applied[:, 3:], offsets[:, 3:])  # the right arm still yields


def test_governor_brakes_before_the_stroke_end(bhr6p, context):
    decel = 100.0
    config = {"arm_hold": {"offset_limit": [0.3, 0.1, 0.3], "brake_deceleration": decel}}
    ctrl = FallProtectionController(bhr6p, DT, config, context)
    ctrl.arms.set_stroke_limit(None)  # feed it a core output running past the limit
    core = np.outer(np.arange(1, 61) * 5.0 * DT, [-1.0, 1.0, -1.0, -1.0, -1.0, -1.0])
    applied = hold_sequence(ctrl, np.clip(core, -0.3, 0.3))
    limit = np.tile([0.3, 0.1, 0.3], 2)
    steps = np.abs(np.diff(np.vstack([np.zeros(6), applied]), axis=0))
    room = limit - np.abs(np.vstack([np.zeros(6), applied[:-1]]))
    assert np.all(np.abs(applied) <= limit + 1e-12)
    assert np.all(steps <= DT * np.sqrt(2.0 * decel * room) + 1e-12)
    assert np.all(steps[-1] < steps.max(axis=0))  # slower at the end than in the middle
    assert np.all(np.abs(applied[-1]) > 0.9 * limit)  # and still uses most of the stroke


def test_support_move_reextends_part_of_the_frozen_yield(bhr6p, context):
    support = {"support_fraction": 0.8, "support_time": 10 * DT}
    config = {"arm_hold": {"delay": 0.0, "contact_height": 0.005, **support}}
    ctrl = FallProtectionController(bhr6p, DT, config, context)
    n = 40
    offsets = np.outer(np.linspace(0.0, 0.3, n), -np.ones(6))
    heights = np.zeros((n, 2))
    heights[:10] = 0.05  # both hands land at tick 10 and freeze at once
    applied = hold_sequence(ctrl, offsets, heights)
    frozen = offsets[10]
    assert np.allclose(applied[10], frozen)
    assert np.allclose(applied[21:], 0.8 * frozen)  # 80 % after support_time
    magnitude = np.abs(applied[10:22, 0])
    assert np.all(np.diff(magnitude) <= 1e-12)  # monotone re-extension


def test_rest_stage_finds_its_postures_or_stays_out(bhr6p, context):
    small = {"hip_offsets": [0.0], "shoulder_offsets": [-0.15, 0.0, 0.15], "elbow_values": [0.15]}
    rest = {"enabled": True, "posture": small}
    ctrl = FallProtectionController(bhr6p, DT, {"rest": rest}, context)
    metrics = ctrl.metrics()
    assert metrics["rest_candidates"] > 0 and 0.0 < metrics["rest_torque_ratio"] < 1.0
    assert metrics["rest_distance_m"] is None  # measured only after a touchdown
    high = {**small, "min_chest_height": 5.0}  # no posture keeps the chest that high
    off = FallProtectionController(bhr6p, DT, {"rest": {**rest, "posture": high}}, context)
    assert off.metrics()["rest_candidates"] == 0 and off.metrics()["rest_torque_ratio"] is None
    command = falling(bhr6p, off, duration=0.1)[-1][1]
    assert np.all(np.isfinite(command.q))
    assert FallProtectionController(bhr6p, DT, {}, context).metrics()["rest_candidates"] == 0
