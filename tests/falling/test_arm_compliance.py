"""Arm compliance (Eqs. (30)-(32)) and the pad-point hand height estimate.

Eq. (32)'s properties (zero above h0, never negative, damping on downward velocity only)
are tested in test_impact.py; τ = JᵀF against virtual work in
tests/robot/test_kinematics.py::test_arm_joint_torques_equal_virtual_work.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from experiments.falling import run_falling_task
from tests.utils import random_rotation
from wbcomp.exceptions import ConfigError, ParameterError
from wbcomp.falling.arm_compliance import (
    ARM_COMPLIANCE_PRESETS,
    IDENTIFIED_ARM_MODEL,
    IDENTIFIED_ARM_MODEL_MUJOCO,
    ArmCompliance,
    ArmComplianceConfig,
    offset_return_time,
)
from wbcomp.falling.impact import HandHeightEstimator
from wbcomp.falling.protective_motion import ProtectiveMotion, packaged_path

DT = 0.004


@pytest.fixture(scope="module")
def kneeling(bhr6p):
    """Kneeling: the committed motion's base 0.45 s after its trigger, the joints of the
    robot's ``kneel_on_hands`` posture (the standing angles elsewhere), hands 0.18 m above
    the ground (the posture, not the motion's arms, fixes the hand height these tests use)."""
    motion = ProtectiveMotion.load(packaged_path("bhr6p"))
    q = motion.configuration(0.45)
    q[7:] = bhr6p.q_stand[7:]
    for joint, angle in bhr6p.posture("kneel_on_hands").joints.items():
        q[7 + bhr6p.joint_index(joint)] = angle
    return q


def sensors(robot, q, v=None):
    """What the IMU and the encoders read for configuration q and velocity v."""
    v = np.zeros(robot.nv) if v is None else v
    R = robot.frame_placement(q, robot.frames.imu).rotation
    gyro = (robot.frame_jacobian(q, robot.frames.imu, pin.ReferenceFrame.LOCAL) @ v)[3:]
    return R, gyro, q[7:].copy(), v[6:].copy()


def lowered(robot, q, depth):
    """q translated down by ``depth`` [m] with its knees kept as the ground (tilted about y)."""
    # pitching forwards about the knee line lowers the hands: search the pitch giving depth
    est = HandHeightEstimator(robot, "contact_points")
    h0 = est.heights(q, np.zeros(robot.nv)).height[0]
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        R = pin.utils.rotate("y", mid) @ pin.Quaternion(q[3:7]).toRotationMatrix()
        qq = robot.configuration(q[7:], q[:3], R)
        h = est.heights(qq, np.zeros(robot.nv)).height[0]
        lo, hi = (mid, hi) if h0 - h < depth else (lo, mid)
    R = pin.utils.rotate("y", lo) @ pin.Quaternion(q[3:7]).toRotationMatrix()
    return robot.configuration(q[7:], q[:3], R)


# ---------------------------------------------------------------------------- config
def test_presets_and_overrides():
    paper = ARM_COMPLIANCE_PRESETS["paper"]
    assert (paper.impact.stiffness, paper.impact.damping, paper.impact.rest_height) == (
        2e5,
        1e5,
        0.06,
    )
    assert paper.axis.R == 100.0  # Table I
    cfg = ArmComplianceConfig.from_dict(
        {"preset": "sim", "impact": {"damping": 5e4}, "axis": {"R": 50.0}}
    )
    assert cfg.impact.damping == 5e4
    assert cfg.impact.stiffness == ARM_COMPLIANCE_PRESETS["sim"].impact.stiffness
    assert cfg.axis.R == 50.0 and cfg.axis.k2 == paper.axis.k2
    assert not ArmComplianceConfig.from_dict({"preset": "rigid"}).enabled


@pytest.mark.parametrize("name", ["printed", "printed_bhr", "printed_mujoco"])
def test_printed_presets_are_the_laws_as_printed(name):
    cfg = ArmComplianceConfig.from_dict({"preset": name})
    assert cfg.integration == "explicit" and cfg.torque_rate == "filter"
    assert not cfg.impact.damping_gate
    assert cfg.height_reference == "frames" and set(cfg.ground_bodies) == {"l_knee", "r_knee"}
    paper = ARM_COMPLIANCE_PRESETS["paper"]
    assert cfg.impact.stiffness == paper.impact.stiffness  # K, B, h0: BHR code base
    assert cfg.impact.rest_height == paper.impact.rest_height
    assert (cfg.axis.Q, cfg.axis.R) == (paper.axis.Q, paper.axis.R)  # Table I
    assert cfg.axis.dp_dot_limit > 6.0  # no offset rate bound below the servos'
    model = (cfg.axis.k1, cfg.axis.k2, cfg.axis.b)
    expected = {
        "printed": IDENTIFIED_ARM_MODEL,
        "printed_bhr": (1000.0, 500.0, 100.0),
        "printed_mujoco": IDENTIFIED_ARM_MODEL_MUJOCO,
    }
    assert model == expected[name]
    # the default stays the paper's laws with wbcomp's additions
    assert ArmComplianceConfig().integration == "implicit" and paper.impact.damping_gate


def test_printed_preset_yields_to_a_fast_approach_far_above_h0(bhr6p, kneeling):
    """No damping gate: a hand 18 cm above the knees moving down already drives Δq."""
    robot = bhr6p
    cfg = ArmComplianceConfig.from_dict({"preset": "printed"})
    forces = {}
    for gate in (False, True):
        arms = ArmCompliance(
            robot,
            DT,
            ArmComplianceConfig.from_dict({"preset": "printed", "impact": {"damping_gate": gate}}),
        )
        v = pitch_velocity(robot, kneeling, 1.0, np.zeros(6), arms)
        state = arms.update(*sensors(robot, kneeling, v), kneeling[7:][arms.joint_indices])
        assert np.all(state.hand_height > cfg.impact.rest_height)
        assert np.all(state.hand_rate < -0.1)
        forces[gate] = state.force
    np.testing.assert_allclose(forces[True], 0.0)
    np.testing.assert_allclose(forces[False], -cfg.impact.damping * state.hand_rate, rtol=1e-9)


@pytest.mark.parametrize(
    ("data", "path"),
    [
        ({"impact": {"damping_gate": "no"}}, "arm.impact.damping_gate"),
        ({"stifness": 1.0}, "arm.stifness"),
        ({"preset": "soft"}, "arm.preset"),
        ({"impact": {"stiffness": -1.0}}, "arm.impact.stiffness"),
        ({"axis": {"R": "high"}}, "arm.axis.R"),
        ({"enabled": "yes"}, "arm.enabled"),
        ({"torque_rate": "exact"}, "arm.torque_rate"),
        ({"integration": "rk4"}, "arm.integration"),
        ({"integration": 1}, "arm.integration"),
        ({"ground_bodies": "l_knee"}, "arm.ground_bodies"),
    ],
)
def test_bad_config_names_the_path(data, path):
    with pytest.raises(ConfigError) as err:
        ArmComplianceConfig.from_dict(data, path="arm")
    assert err.value.path == path


def test_unknown_ground_body_is_rejected(bhr6p):
    with pytest.raises(ParameterError):
        ArmCompliance(bhr6p, DT, ArmComplianceConfig(ground_bodies=("l_elbow",)))


# ---------------------------------------------------------------------------- estimate
def test_pad_point_height_is_the_lowest_hand_point_above_the_lowest_ground_point(bhr6p):
    robot = bhr6p
    est = HandHeightEstimator(robot, "contact_points", ("l_knee", "r_knee", "l_sole", "r_sole"))
    bodies = {b.name: b for b in robot.contact_bodies}

    def lowest(q, name):
        b = bodies[name]
        T = robot.frame_placement(q, b.frame)
        return float(np.min(b.points @ T.rotation.T + T.translation, axis=0)[2])

    rng = np.random.default_rng(7)
    for _ in range(10):
        qj = rng.uniform(robot.q_min, robot.q_max)
        q = robot.configuration(qj, rng.normal(size=3), random_rotation(rng))
        v = rng.normal(size=robot.nv)
        state = est.estimate(*sensors(robot, q, v))
        ground = min(lowest(q, n) for n in ("l_knee", "r_knee", "l_sole", "r_sole"))
        for i, hand in enumerate(("l_hand", "r_hand")):
            assert state.height[i] == pytest.approx(lowest(q, hand) - ground, abs=1e-9)
        # the rate is the derivative of the height (away from a switch of lowest point)
        eps = 1e-6
        q2 = pin.integrate(robot.model, q, eps * v)
        h2 = est.heights(q2, v).height
        fd = (h2 - est.heights(q, v).height) / eps
        assert state.velocity == pytest.approx(fd, abs=1e-3)


# ---------------------------------------------------------------------------- compliance
def test_no_offsets_while_the_hands_are_above_h0(bhr6p):
    arms = ArmCompliance(bhr6p, DT)
    q = bhr6p.q_stand
    obs = sensors(bhr6p, q)
    for _ in range(50):
        state = arms.update(*obs, q[7:][arms.joint_indices])
    assert np.all(state.force == 0.0)
    assert np.all(state.offsets == 0.0)
    assert np.all(state.hand_height > ARM_COMPLIANCE_PRESETS["paper"].impact.rest_height)


@pytest.mark.parametrize("preset", ["paper", "sim"])
def test_arms_yield_upwards_when_the_hands_are_below_h0(bhr6p, kneeling, preset):
    """τ = JᵀF on the virtual force moves every joint so that the hand rises."""
    robot = bhr6p
    cfg = ArmComplianceConfig.from_dict({"preset": preset})
    arms = ArmCompliance(robot, DT, cfg)
    q = lowered(robot, kneeling, 0.16)  # hands ~2 cm above the ground
    obs = sensors(robot, q)
    q_des = q[7:][arms.joint_indices]
    state = arms.update(*obs, q_des)
    assert np.all(state.force > 0.0)
    # Eq. (30) with the force on the hand, upwards
    for i, side in enumerate(("left", "right")):
        q_est = arms.estimator.configuration(obs[0], obs[2])
        tau = robot.arm_joint_torques(q_est, side, np.array([0.0, 0.0, state.force[i]]))
        assert state.torque[3 * i : 3 * i + 3] == pytest.approx(tau)
    for _ in range(25):  # 0.1 s with the posture held (the arm does not move)
        state = arms.update(*obs, q_des)
    est = arms.estimator
    qj = q[7:].copy()
    qj[arms.joint_indices] += state.offsets
    q_new = robot.configuration(qj, q[:3], pin.Quaternion(q[3:7]).toRotationMatrix())
    h_old = est.heights(q, np.zeros(robot.nv)).height
    h_new = est.heights(q_new, np.zeros(robot.nv)).height
    assert np.all(h_new > h_old + 1e-3)
    # each joint moves along its own lever: J_z,i Δq_i >= 0
    for i, side in enumerate(("left", "right")):
        jz = robot.arm_jacobian(q, side)[2]
        assert np.all(jz * state.offsets[3 * i : 3 * i + 3] >= -1e-12)


def test_lead_time_starts_the_yield_ahead_of_a_fast_approach(bhr6p, kneeling):
    """Eq. (32) on h + T_a·min(ḣ, 0): a hand above h0 but due there within T_a yields."""
    robot = bhr6p
    q = lowered(robot, kneeling, 0.09)  # hands ~9 cm above the ground, above h0 = 6 cm
    plain = ArmCompliance(robot, DT, ArmComplianceConfig())
    lead = ArmCompliance(robot, DT, ArmComplianceConfig(lead_time=0.05))
    v = pitch_velocity(robot, q, 3.0, np.zeros(6), plain)  # pitching forwards: hands fall
    obs = sensors(robot, q, v)
    q_des = q[7:][plain.joint_indices]
    a, b = plain.update(*obs, q_des), lead.update(*obs, q_des)
    assert np.all(a.hand_rate < -0.5)  # approaching ...
    assert np.all(a.hand_height > 0.06)  # above h0 ...
    assert np.all(a.hand_height + 0.05 * a.hand_rate < 0.06)  # ... and due there within T_a
    assert np.all(a.force == 0.0) and np.all(a.offsets == 0.0)
    assert np.all(b.force > 0.0) and np.any(b.offsets != 0.0)
    np.testing.assert_allclose(b.hand_height, a.hand_height)  # the logged height is measured
    # at rest the anticipated height is the height: the same estimate
    still = sensors(robot, q)
    fresh = ArmCompliance(robot, DT, ArmComplianceConfig(lead_time=0.05))
    np.testing.assert_allclose(
        fresh.update(*still, q_des).force, ArmCompliance(robot, DT).update(*still, q_des).force
    )


def test_disabled_arms_estimate_but_do_not_move(bhr6p, kneeling):
    arms = ArmCompliance(bhr6p, DT, ArmComplianceConfig.from_dict({"preset": "rigid"}))
    q = lowered(bhr6p, kneeling, 0.16)
    state = arms.update(*sensors(bhr6p, q), q[7:][arms.joint_indices])
    assert np.all(state.force > 0.0) and np.all(state.offsets == 0.0)


def test_offsets_keep_the_command_inside_the_joint_range(bhr6p, kneeling):
    robot = bhr6p
    margin = 0.02
    arms = ArmCompliance(robot, DT, ArmComplianceConfig(joint_margin=margin))
    q = lowered(robot, kneeling, 0.2)  # hands pressed below the ground: a large force
    obs = sensors(robot, q)
    idx = arms.joint_indices
    lo, hi = np.asarray(robot.q_min)[idx], np.asarray(robot.q_max)[idx]
    # desired angles near the limits the yield drives towards
    q_des = q[7:][idx].copy()
    for _ in range(5):
        state = arms.update(*obs, q_des)
    direction = np.sign(state.offsets)
    q_des = np.where(direction > 0, hi - margin - 0.01, lo + margin + 0.01)
    for _ in range(200):
        state = arms.update(*obs, q_des)
        cmd = q_des + state.offsets
        assert np.all(cmd >= lo + margin - 1e-9) and np.all(cmd <= hi - margin + 1e-9)
    assert np.any(np.abs(state.offsets) >= 0.01 - 1e-9)  # they went to the bound


# ---------------------------------------------------------------------------- stepping
def pitched(robot, q, angle):
    """q with the whole robot pitched forwards by ``angle`` [rad] (lowers the hands)."""
    R = pin.utils.rotate("y", angle) @ pin.Quaternion(q[3:7]).toRotationMatrix()
    return robot.configuration(q[7:], q[:3], R)


def pitch_velocity(robot, q, rate, arm_rates, arms):
    """Velocity (nv,): world pitch rate ``rate`` [rad/s] of the base, arm joint rates."""
    v = np.zeros(robot.nv)
    R = pin.Quaternion(q[3:7]).toRotationMatrix()
    v[3:6] = R.T @ np.array([0.0, rate, 0.0])  # free-flyer angular velocity, base frame
    v[6:][arms.joint_indices] = arm_rates
    return v


def kinematic_lowering(robot, q0, config, pitch_rate=0.5, lower=0.6, hold=0.2, lift=0.6, rest=1.2):
    """Closed loop on an ideal servo: the arms are where they are commanded.

    The kneeling robot pitches forwards at ``pitch_rate`` for ``lower`` s (hands ~0.3 m/s
    towards the ground), holds, pitches back as fast and rests. Returns the tick times,
    hand heights (n, 2), offsets (n, 6), offset rates (n, 6) and forces (n, 2).
    """
    arms = ArmCompliance(robot, DT, config)
    q_des = q0[7:][arms.joint_indices]
    phases = [(lower, pitch_rate), (hold, 0.0), (lift, -pitch_rate), (rest, 0.0)]
    rates = np.concatenate([np.full(round(d / DT), r) for d, r in phases])
    angle, dq, dq_dot = 0.0, np.zeros(6), np.zeros(6)
    out = {k: [] for k in ("h", "dq", "dq_dot", "force")}
    for rate in rates:
        qj = q0[7:].copy()
        qj[arms.joint_indices] += dq
        q = pitched(robot, q0, angle)
        q[7:] = qj
        v = pitch_velocity(robot, q, rate, dq_dot, arms)
        state = arms.update(*sensors(robot, q, v), q_des)
        dq, dq_dot = state.offsets, arms.controller.dp_dot
        out["h"].append(state.hand_height)
        out["dq"].append(dq)
        out["dq_dot"].append(dq_dot)
        out["force"].append(state.force)
        angle += rate * DT
    return np.arange(rates.size) * DT, *(np.array(out[k]) for k in ("h", "dq", "dq_dot", "force"))


def test_implicit_step_takes_the_hand_rate_at_the_end_of_the_period(bhr6p, kneeling):
    """The fed Eq. (32) force uses ḣ' = ḣ + J_z·δ with δ the step's change of Δq̇."""
    robot = bhr6p
    arms = ArmCompliance(robot, DT)  # paper values, implicit, approach rate
    impact = arms.impact
    q = lowered(robot, kneeling, 0.125)  # hands just below h0 = 0.06 m
    v = pitch_velocity(robot, q, 0.5, np.zeros(6), arms)  # hands approaching
    state = arms.update(*sensors(robot, q, v), q[7:][arms.joint_indices])
    h, hd = state.hand_height, state.hand_rate
    assert np.all(h < impact.rest_height) and np.all(hd < -0.1)
    rate_end = -(state.force - impact.stiffness * (impact.rest_height - h)) / impact.damping
    delta = arms.controller.dp_dot  # from rest: the change of Δq̇ in this step
    q_est = arms.estimator.configuration(*sensors(robot, q)[::2])
    for i, side in enumerate(("left", "right")):
        jz = robot.arm_jacobian(q_est, side)[2]
        assert rate_end[i] == pytest.approx(hd[i] + jz @ delta[3 * i : 3 * i + 3], rel=1e-9)
        # Eq. (30): the torque is the virtual work of the fed force
        assert state.torque[3 * i : 3 * i + 3] == pytest.approx(jz * state.force[i], rel=1e-12)
    assert np.all(rate_end < 0.0) and np.all(np.abs(rate_end) < 0.2 * np.abs(hd))


def test_approach_rate_is_zero_while_the_virtual_spring_extends(bhr6p, kneeling):
    robot = bhr6p
    q = lowered(robot, kneeling, 0.14)
    accelerations = {}
    for rate in ("approach", "model"):
        arms = ArmCompliance(robot, DT, ArmComplianceConfig(torque_rate=rate))
        v = pitch_velocity(robot, q, -0.3, np.zeros(6), arms)  # robot lifted: hands rise
        state = arms.update(*sensors(robot, q, v), q[7:][arms.joint_indices])
        assert np.all(state.hand_rate > 0.0) and np.all(state.force > 0.0)
        accelerations[rate] = arms.controller.dp_ddot
        kappa1 = arms.controller.kappa[:, 0]
        spring_only = -kappa1 * state.torque  # Δq = Δq̇ = 0: Eq. (17) without the τ̇ term
    assert accelerations["approach"] == pytest.approx(spring_only, rel=1e-12)
    # the two-sided rate pulls the arms back towards the ground faster than the spring lets go
    assert np.all(np.abs(accelerations["model"] - spring_only) > 1.0)


@pytest.mark.parametrize("integration", ["implicit", "explicit"])
def test_paper_values_on_an_ideal_servo(bhr6p, kneeling, integration):
    """K = 2e5: the explicit step kicks the hands far above h0 (a limit cycle); the
    implicit one holds them at h0 while lowered and returns the arms once lifted."""
    cfg = ArmComplianceConfig(integration=integration)
    t, h, dq, dq_dot, force = kinematic_lowering(bhr6p, kneeling, cfg)
    h0 = cfg.impact.rest_height
    limit = cfg.axis.dp_dot_limit
    touching = force.max(axis=1) > 0.0
    first = int(np.argmax(touching))
    held = slice(first + 5, round(0.6 / DT))  # after the onset, still being lowered
    if integration == "explicit":
        assert np.abs(dq_dot).max() >= limit - 1e-9  # offset rate at its clamp
        assert h[held].max() > h0 + 0.05  # kicked 5 cm above h0 while being lowered
        return
    assert np.abs(dq_dot).max() < limit
    assert np.all(np.abs(h[held] - h0) < 0.005)  # hands held within 5 mm of h0
    assert np.abs(dq).max() > 0.1
    # once the hands leave the virtual ground nothing holds the arms back: they return as
    # fast as Eqs. (16)-(17) do in free space from the same state (Table I: ~1.2 s from the
    # full offset to 1 % of it), without overshooting the nominal posture
    k = int(np.flatnonzero(touching)[-1]) + 1
    kappa = ArmCompliance(bhr6p, DT, cfg).controller.kappa
    p, p_dot, free = dq[k].copy(), dq_dot[k].copy(), [dq[k].copy()]
    for _ in range(t.size - k - 1):
        p_dot += DT * (-kappa[:, 2] * p - kappa[:, 3] * p_dot)
        p += DT * p_dot
        free.append(p.copy())
    free = np.vstack([np.zeros((k, 6)), free])
    free[0] = np.abs(dq).max()  # same peak, hence the same tolerance
    expected = offset_return_time(t, free, t[k])
    assert offset_return_time(t, dq, t[k]) <= expected + 2 * DT
    assert expected < 1.5
    assert np.all(dq[k:] * dq[k] >= -0.01 * np.abs(dq).max() ** 2)


def test_offset_return_time_treats_nan_as_not_returned_and_a_late_start_as_inf():
    t = np.arange(0.0, 3.0, 0.01)
    offsets = np.zeros((t.size, 2))
    offsets[:50, 0] = 0.5
    assert offset_return_time(t, offsets, 0.0) == pytest.approx(0.5)
    offsets[200, 1] = np.nan  # a faulted tick late in the log
    assert offset_return_time(t, offsets, 0.0) == pytest.approx(2.01)
    assert offset_return_time(t, offsets, 10.0) == np.inf


def test_offset_return_time():
    t = np.arange(0.0, 3.0, 0.004)
    offsets = np.where(t[:, None] < 1.0, 0.5, 0.5 * np.exp(-5.0 * (t[:, None] - 1.0)))
    offsets = np.hstack([offsets, -offsets])
    # 1 % of the 0.5 rad peak: exp(-5 s) = 0.01 at s = ln(100) / 5
    assert offset_return_time(t, offsets, 1.0) == pytest.approx(np.log(100.0) / 5.0, abs=0.005)
    assert offset_return_time(t, offsets, 2.5) == 0.0
    assert offset_return_time(t, offsets, 0.0, 0.01) == pytest.approx(
        1.0 + np.log(100) / 5, abs=5e-3
    )
    offsets[-1] = 0.3
    assert offset_return_time(t, offsets, 1.0) == np.inf
    with pytest.raises(ParameterError):
        offset_return_time(t, offsets[:10], 1.0)
    with pytest.raises(ParameterError):
        offset_return_time(t, offsets, 1.0, 0.0)


# ---------------------------------------------------------------------------- arm_lowering
@pytest.mark.slow
def test_short_arm_lowering_returns_within_1s_of_the_lift(bhr6p):
    """Task arm_lowering (paper's K, B, h0), cut 1.1 s after the lift ends."""
    result = run_falling_task("arm_lowering", {"duration": 4.6}, robot=bhr6p)
    log, m = result.log, result.metrics
    t, offsets = log["t"], log["ctrl/arm/offsets"]
    force = log["ctrl/arm/force"].max(axis=1)
    keyframes = result.task.actions[0].keyframes  # hold, lower, hold, lift
    lift_start, lift_end = keyframes[3][0], keyframes[4][0]
    assert np.abs(offsets).max() > 0.2  # the arms yielded
    assert m["peak_hand_force_N"] == 0.0  # and the hands never touched the ground
    assert m["hand_height_error_m"] < 0.005
    leave = t[np.flatnonzero(force > 0.0)[-1]]  # the hands leave the virtual ground
    assert lift_start < leave < lift_end  # while the robot is being lifted
    assert offset_return_time(t, offsets, leave) < 1.0
    assert offset_return_time(t, offsets, lift_end) < 1.0
    # the metrics report the same definition
    assert m["arm_return_1pct_s"] == pytest.approx(offset_return_time(t, offsets, leave))
    assert m["arm_return_1pct_after_lift_s"] == pytest.approx(
        offset_return_time(t, offsets, lift_end)
    )
    assert m["arm_return_1pct_after_lift_start_s"] > m["arm_return_1pct_after_lift_s"]


def test_arm_torques_are_the_virtual_work_of_the_estimated_force(bhr6p, kneeling):
    """Eq. (30): τ·δq = F·δz for a small arm motion δq (δz of each hand frame)."""
    robot = bhr6p
    arms = ArmCompliance(robot, DT)
    q = lowered(robot, kneeling, 0.13)
    state = arms.update(*sensors(robot, q), q[7:][arms.joint_indices])
    assert np.all(state.force > 0.0)
    q_est = arms.estimator.configuration(*sensors(robot, q)[::2])
    rng = np.random.default_rng(3)
    eps = 1e-6
    for i, frame in enumerate((robot.frames.l_hand, robot.frames.r_hand)):
        dq = np.zeros(robot.n_joints)
        dq[arms.joint_indices[3 * i : 3 * i + 3]] = eps * rng.normal(size=3)
        R = pin.Quaternion(q_est[3:7]).toRotationMatrix()
        z = [
            robot.frame_placement(robot.configuration(q_est[7:] + s * dq, q_est[:3], R), frame)
            for s in (1.0, -1.0)
        ]
        dz = (z[0].translation[2] - z[1].translation[2]) / 2.0
        work = state.torque[3 * i : 3 * i + 3] @ dq[arms.joint_indices[3 * i : 3 * i + 3]]
        assert work == pytest.approx(state.force[i] * dz, rel=1e-6)


# ---------------------------------------------------------------------------- stroke limit
def test_stroke_limit_bounds_the_core_itself_without_windup(bhr6p, kneeling):
    """``set_stroke_limit`` is part of the core's bounds: Δq and its rate stop there."""
    robot = bhr6p
    arms = ArmCompliance(robot, DT, ArmComplianceConfig())  # paper values
    limit = np.tile([0.05, 0.02, 0.05], 2)
    arms.set_stroke_limit(limit)
    q = lowered(robot, kneeling, 0.2)  # hands below the ground: a large virtual force
    obs = sensors(robot, q)
    q_des = q[7:][arms.joint_indices]
    for _ in range(100):
        state = arms.update(*obs, q_des)
        assert np.all(np.abs(state.offsets) <= limit + 1e-12)
        assert np.all(np.abs(arms.controller.dp) <= limit + 1e-12)  # the core's own state
    assert np.abs(state.offsets) == pytest.approx(limit)  # driven to the bound
    # no windup: with the force gone the offsets leave the bound at once
    up = sensors(robot, kneeling)
    for _ in range(5):
        state = arms.update(*up, q_des)
    assert np.all(np.abs(state.offsets) < limit)
    arms.set_stroke_limit(None)
    with pytest.raises(ParameterError):
        arms.set_stroke_limit([0.1] * 5)
    with pytest.raises(ParameterError):
        arms.set_stroke_limit([0.1, -0.1, 0.1, 0.1, 0.1, 0.1])
