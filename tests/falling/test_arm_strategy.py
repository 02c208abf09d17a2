"""The arm strategy chosen by the arm statics, the strut posture and its motion."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.falling import arm_statics
from wbcomp.falling.arm_posture import (
    elbow_stop,
    shoulder_centre,
    shoulder_joints,
    strut_arm,
    strut_length,
)
from wbcomp.falling.arm_strategy import choose_arm_strategy, resting_torque_ratio
from wbcomp.falling.config import ProtectiveMotionConfig
from wbcomp.falling.profiles import trapezoid
from wbcomp.falling.protective_motion import (
    ProtectiveMotion,
    fall_problem,
    map_to_whole_body,
    packaged_path,
    strut_fall,
)
from wbcomp.falling.wholebody import WholeBodyFallMap

SIDES = ("left", "right")


def _touchdown(robot):
    motion = ProtectiveMotion.load(packaged_path(robot.name))
    return motion, motion.configuration(motion.hand_contact_time)


def test_auto_keeps_the_swing_unless_only_the_strut_carries():
    assert choose_arm_strategy("auto", 0.5, 0.0, 1.0) == "swing"
    assert choose_arm_strategy("auto", 5.0, 0.5, 1.0) == "strut"
    assert choose_arm_strategy("auto", 5.0, 3.0, 1.0) == "swing"
    assert choose_arm_strategy("strut", 0.5, 3.0, 1.0) == "strut"
    assert choose_arm_strategy("swing", 5.0, 0.5, 1.0) == "swing"
    with pytest.raises(ParameterError, match="arm_strategy"):
        choose_arm_strategy("legs", 0.5, 0.5, 1.0)


def test_the_statics_say_bhr6p_arms_carry_its_swing_and_talos_its_strut(bhr6p, talos):
    _, q_bhr = _touchdown(bhr6p)
    talos_motion, q_talos = _touchdown(talos)
    assert resting_torque_ratio(bhr6p, q_bhr) < 1.0
    assert talos_motion.metadata["arm_strategy"] == "strut"
    assert resting_torque_ratio(talos, q_talos) < 1.0


def test_the_committed_motions_record_the_choice(bhr6p, talos):
    bhr, _ = _touchdown(bhr6p)
    tal, _ = _touchdown(talos)
    assert bhr.metadata["arm_strategy"] == "swing" and bhr.metadata["arms_carry"]
    assert "shoulder_hold" not in bhr.metadata
    assert tal.metadata["arm_strategy"] == "strut" and tal.metadata["arms_carry"]
    swing, strut = tal.metadata["unconstrained_torque_ratios"]
    assert swing > 1.0 and strut > 1.0  # neither carries Talos on the first fall
    height, hold = tal.metadata["shoulder_hold"]
    assert height == pytest.approx(strut_length(talos) + 0.09)
    assert hold == pytest.approx(tal.metadata["strut_travel_s"] + 0.07)
    assert tal.hand_contact_time > tal.metadata["strut_travel_s"]


def test_chain_ratio_is_the_arm_ratio_where_the_chain_is_the_three_arm_joints(bhr6p):
    _, q = _touchdown(bhr6p)
    forces = np.tile([10.0, -20.0, 150.0], (2, 1))
    tau = arm_statics.arm_static_torques(bhr6p, q, forces)
    np.testing.assert_allclose(
        arm_statics.chain_torque_ratio(bhr6p, q, forces),
        arm_statics.torque_ratio(bhr6p, tau),
        rtol=1e-12,
    )


def _wide(robot, side):
    idx = [robot.joint_q_index(j) - 7 for j in shoulder_joints(robot, side)]
    return np.asarray(robot.q_min)[idx], np.asarray(robot.q_max)[idx]


def test_a_strut_under_the_shoulder_loads_no_arm_joint(bhr6p):
    _, q = _touchdown(bhr6p)
    for side in SIDES:
        q_strut, tilt = strut_arm(bhr6p, q, side, _wide(bhr6p, side))
        elbow = bhr6p.joint_q_index(bhr6p.arm_joints[side][2])
        assert q_strut[elbow] == elbow_stop(bhr6p, side)
        assert tilt < 1e-4
        forces = np.zeros((2, 3))
        forces[SIDES.index(side), 2] = 300.0
        assert arm_statics.chain_torque_ratio(bhr6p, q_strut, forces) < 1e-6


def test_the_strut_stays_within_the_bounds_it_is_given(talos):
    q = np.array(talos.q_stand, dtype=float)
    wide_lo, wide_hi = _wide(talos, "left")
    idx = [talos.joint_q_index(j) for j in shoulder_joints(talos, "left")]
    tight = (q[idx] - 0.3, q[idx] + 0.3)  # the IK starts from q: inside its bounds
    q_wide, tilt_wide = strut_arm(talos, q, "left", (wide_lo, wide_hi))
    q_tight, tilt_tight = strut_arm(talos, q, "left", tight)
    assert np.all(q_tight[idx] >= tight[0] - 1e-12) and np.all(q_tight[idx] <= tight[1] + 1e-12)
    assert tilt_wide < tilt_tight
    arm = talos.frame_position(q_wide, talos.frames.hand("left")) - shoulder_centre(
        talos, q_wide, "left"
    )
    assert arm[2] < 0.0


def test_trapezoid_steps_from_rest_to_rest_at_its_peak_rate():
    s = np.linspace(0.0, 1.0, 2001)
    y = trapezoid(s, 0.1)
    assert y[0] == 0.0 and y[-1] == pytest.approx(1.0)
    rate = np.diff(y) / np.diff(s)
    assert np.all(rate >= -1e-12)
    assert rate.max() == pytest.approx(1.0 / 0.9, rel=1e-3)
    assert rate[0] < 0.01 and rate[-1] < 0.01
    with pytest.raises(ParameterError, match="ramp"):
        trapezoid(s, 0.6)


def test_talos_strut_motion_reaches_within_its_velocity_limits(talos):
    motion = ProtectiveMotion.load(packaged_path("talos"))
    rates = np.abs(np.diff(motion.q, axis=0)) / np.diff(motion.times)[:, None]
    assert np.all(rates <= np.asarray(talos.v_max) + 1e-9)
    for side in SIDES:
        elbow = talos.joint_q_index(talos.arm_joints[side][2]) - 7
        assert motion.sample(motion.hand_contact_time)[elbow] == pytest.approx(
            elbow_stop(talos, side), abs=1e-3
        )


@pytest.mark.slow
def test_on_the_unconstrained_fall_talos_strut_comes_too_late(talos):
    committed = ProtectiveMotion.load(packaged_path("talos"))
    first = committed.metadata["unconstrained_two_phase"]
    config = dataclasses.replace(ProtectiveMotionConfig(), arm_strategy="strut")
    wmap = WholeBodyFallMap(talos, config)
    sim = fall_problem(wmap, config).simulate(np.array(first["x"]))
    motion = map_to_whole_body(wmap, sim, config)
    assert motion.metadata["strut_torque_ratio"] > 1.0
    assert motion.metadata["strut_tilt_rad"] > 0.3  # the shoulder yaw has not turned
    assert motion.hand_contact_time < motion.metadata["strut_travel_s"]


@pytest.mark.slow
def test_talos_committed_strut_fall_is_reproduced_from_its_first_fall(talos):
    committed = ProtectiveMotion.load(packaged_path("talos"))
    config = ProtectiveMotionConfig()
    wmap = WholeBodyFallMap(talos, config)
    first = committed.metadata["unconstrained_two_phase"]
    sim = fall_problem(wmap, config).simulate(np.array(first["x"]))
    meta = {"two_phase": first}
    motion = map_to_whole_body(wmap, sim, config, meta)
    assert motion.metadata["arm_strategy"] == "swing" and not motion.metadata["arms_carry"]
    strut = strut_fall(wmap, config, motion, meta)
    assert strut is not None and strut.metadata["arm_strategy"] == "strut"
    np.testing.assert_allclose(strut.q, committed.q, atol=1e-6)


@pytest.mark.parametrize(("strategy", "strut"), [("swing", False), ("strut", True), (None, False)])
def test_a_strut_motion_takes_the_strut_hold_and_the_measured_hand_height(strategy, strut):
    """A strut yields on the measured hand height (no lead_time) under ``strut_hold``."""
    from types import SimpleNamespace

    from wbcomp.falling.controller_config import FallProtectionConfig
    from wbcomp.falling.controllers import FallProtectionController

    config = FallProtectionConfig.from_dict(
        {"arm_compliance": {"lead_time": 0.03}, "strut_hold": {"delay": 0.2}}
    )
    controller = FallProtectionController.__new__(FallProtectionController)
    controller.config = config
    metadata = {} if strategy is None else {"arm_strategy": strategy}
    controller.motion = SimpleNamespace(metadata=metadata)  # type: ignore[assignment]
    arms = controller._arm_config()
    assert arms.lead_time == (0.0 if strut else 0.03)
    assert dataclasses.replace(arms, lead_time=0.03) == config.arm_compliance
    assert controller._arm_hold() == (config.strut_hold if strut else config.arm_hold)
