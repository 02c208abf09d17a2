"""The walking controller: configuration, state estimation, one control tick, metrics."""

import math

import numpy as np
import pinocchio as pin
import pytest

import wbcomp
from tests.utils import random_rotation
from wbcomp.exceptions import ConfigError
from wbcomp.runner.controller import ControllerContext
from wbcomp.sim import ContactSimulator
from wbcomp.walking.controller import (
    WalkingController,
    WalkingControllerConfig,
    initial_stance,
)
from wbcomp.walking.estimator import StateEstimator
from wbcomp.walking.metrics import WalkingMetrics, WalkingMetricsConfig, support_margin

DT = 0.004


@pytest.fixture(scope="module")
def robot():
    return wbcomp.load_robot("bhr6p")


@pytest.fixture(scope="module")
def standing(robot):
    """A walking controller in stand mode and the simulator's first observation."""
    ctrl = WalkingController(robot, DT, {"mode": "stand"})
    sim = ContactSimulator(robot)
    obs = sim.reset()
    for _ in range(25):  # let the soles settle into the penalty contact
        obs = sim.step(robot.q_stand[7:])
    return ctrl, obs


# ----------------------------------------------------------------------------- config


def test_config_switches_and_sections():
    cfg = WalkingControllerConfig.from_dict(
        {
            "stabilizer": False,
            "posture": {"enabled": False, "kp_roll": 100.0},
            "ankle_compliance": False,
            "walking": {"n_steps": 3},
        }
    )
    assert not cfg.stabilizer.enabled and not cfg.posture.enabled
    assert not cfg.ankle_compliance.enabled
    assert cfg.posture.kp_roll == 100.0
    assert cfg.walking.n_steps == 3
    assert cfg.ik.on_failure == "best_effort"
    full = WalkingControllerConfig.from_dict(None)
    assert full.stabilizer.enabled and full.posture.enabled and full.ankle_compliance.enabled


@pytest.mark.parametrize(
    ("data", "path"),
    [
        ({"stabiliser": True}, "controller.config.stabiliser"),
        ({"mode": "run"}, "controller.config.mode"),
        ({"walking": {"step_time": -1.0}}, "controller.config.walking.step_time"),
        ({"stabilizer": {"r": -1.0}}, "controller.config.stabilizer.r"),
        ({"posture": {"enabled": "yes"}}, "controller.config.posture.enabled"),
        ({"estimator": {"contact_force": 0.0}}, "controller.config.estimator.contact_force"),
        ({"ik": {"com": {"weight": -1.0}}}, "controller.config.ik.com.weight"),
        ({"start_time": -1.0}, "controller.config.start_time"),
        ({"torque_reference": "ankle"}, "controller.config.torque_reference"),
        ({"dynamics_filter": {"iterations": 0}}, "controller.config.dynamics_filter.iterations"),
    ],
)
def test_config_errors_name_the_dotted_path(data, path):
    with pytest.raises(ConfigError) as info:
        WalkingControllerConfig.from_dict(data)
    assert info.value.path.startswith(path)


def test_pattern_matches_the_initial_stance(robot):
    """Initial CoM, CoM height, feet and mass of the pattern come from q_init."""
    ctrl = WalkingController(robot, DT, {"walking": {"n_steps": 2}})
    stance = initial_stance(robot, robot.q_stand)
    wc = ctrl.config.walking
    assert wc.com_height == pytest.approx(robot.com(robot.q_stand)[2], abs=1e-5)
    assert wc.com_height == pytest.approx(0.786, abs=2e-3)
    assert wc.step_width == pytest.approx(stance["step_width"], abs=1e-5)
    assert wc.mass == pytest.approx(robot.mass)
    np.testing.assert_allclose(ctrl.pattern.com[0], robot.com(robot.q_stand), atol=1e-5)
    np.testing.assert_allclose(ctrl.pattern.feet.position[0, 0], stance["left"].position)
    np.testing.assert_allclose(ctrl.pattern.feet.position[0, 1], stance["right"].position)
    # a shifted, turned start moves the whole plan with it
    q = robot.q_stand.copy()
    q[:2] += [1.0, -0.5]
    q[3:7] = pin.Quaternion(pin.utils.rpyToMatrix(0.0, 0.0, 0.3)).coeffs()
    ctx = ControllerContext(robot=robot, dt=DT, q_init=q)
    moved = WalkingController(robot, DT, {"walking": {"n_steps": 2}}, ctx)
    np.testing.assert_allclose(moved.pattern.com[0], robot.com(q), atol=1e-5)
    heading = moved.pattern.vrp[-1, :2] - moved.pattern.vrp[0, :2]
    assert math.atan2(heading[1], heading[0]) == pytest.approx(0.3, abs=1e-6)


def test_walking_dt_must_be_the_control_period(robot):
    with pytest.raises(ConfigError) as info:
        WalkingController(robot, DT, {"walking": {"dt": 0.005}})
    assert info.value.path == "controller.config.walking.dt"


def test_stand_mode_is_a_plan_without_steps(robot):
    ctrl = WalkingController(robot, DT, {"mode": "stand"})
    assert ctrl.pattern.plan.n_steps == 0
    assert np.all(ctrl.pattern.contact)
    np.testing.assert_allclose(ctrl.pattern.com - ctrl.pattern.com[0], 0.0, atol=1e-12)
    assert np.all(ctrl.correction.com == 0.0)


def test_dynamics_filter_reduces_the_multibody_zmp_error(robot):
    one = WalkingController(robot, DT, {"walking": {"n_steps": 3}, "dynamics_filter": {}})
    off = WalkingController(
        robot, DT, {"walking": {"n_steps": 3}, "dynamics_filter": {"enabled": False}}
    )
    assert np.all(off.correction.com == 0.0)
    c = one.correction
    # the second pass sees a much smaller ZMP error than the point-mass pattern has
    first = WalkingController(
        robot, DT, {"walking": {"n_steps": 3}, "dynamics_filter": {"iterations": 1}}
    ).correction.zmp_error
    assert np.abs(first).max() > 0.05  # swinging 11 kg legs: several cm
    assert np.abs(c.zmp_error).max() < 0.5 * np.abs(first).max()
    np.testing.assert_allclose(c.dcm, c.com + one.config.walking.b * c.com_vel, atol=1e-9)


# ----------------------------------------------------------------------------- estimator


def _pose_on_left_sole(robot, q_joints, R_world_base, p_lsole_world):
    """Full configuration with these joints whose left sole origin is at p_lsole_world."""
    q = robot.q_stand.copy()
    q[7:] = q_joints
    q[:3] = 0.0
    q[3:7] = pin.Quaternion(R_world_base).coeffs()
    q[:3] = p_lsole_world - robot.frame_placement(q, robot.frames.l_sole).translation
    return q


@pytest.mark.slow
def test_estimator_com_dcm_and_zmp_at_rest(robot):
    est = StateEstimator(robot, 0.786, DT, torque_reference=np.zeros(3))
    q = robot.q_stand
    R_imu = robot.frame_placement(q, robot.frames.imu).rotation
    feet = np.array(
        [
            robot.frame_placement(q, f).translation
            for f in (robot.frames.l_sole, robot.frames.r_sole)
        ]
    )
    # F/T readings of vertical loads at known points of the soles (sensor frame, on robot)
    cops = feet + np.array([[0.03, -0.01, 0.0], [-0.02, 0.015, 0.0]])
    forces, torques = [], []
    for f, cop, fz in ((robot.frames.l_ft, cops[0], 300.0), (robot.frames.r_ft, cops[1], 190.0)):
        T = robot.frame_placement(q, f)
        r = T.rotation.T @ (cop - T.translation)
        F = np.array([0.0, 0.0, fz])
        forces.append(F)
        torques.append(np.cross(r, F))
    s = est.update(
        q[7:], np.zeros(robot.n_joints), R_imu, np.zeros(3), forces, torques, feet, np.ones(2, bool)
    )
    np.testing.assert_allclose(s.com, robot.com(q), atol=1e-9)
    np.testing.assert_allclose(s.com_velocity, 0.0, atol=1e-12)
    np.testing.assert_allclose(s.dcm, s.com, atol=1e-12)
    np.testing.assert_allclose(s.cop, cops, atol=1e-9)
    expected_zmp = (300.0 * cops[0] + 190.0 * cops[1]) / 490.0
    np.testing.assert_allclose(s.zmp, expected_zmp, atol=1e-9)
    np.testing.assert_allclose(s.vrp, expected_zmp + np.array([0.0, 0.0, 0.786]), atol=1e-9)
    np.testing.assert_allclose(s.weights, [300.0 / 490.0, 190.0 / 490.0])
    assert s.supported and s.loaded.all()
    # torques about the sole centres: the CoP offsets times f_z
    np.testing.assert_allclose(s.wrench[0], [300.0, -0.01 * 300.0, -0.03 * 300.0], atol=1e-9)
    np.testing.assert_allclose(s.tilt, 0.0, atol=1e-12)


def test_estimator_follows_a_tilted_moving_robot_on_its_stance_foot(robot):
    """CoM and its velocity from encoders + IMU match the kinematics of a robot pivoting
    on its (fixed) left sole, for a random base orientation and joint motion."""
    rng = np.random.default_rng(3)
    est = StateEstimator(robot, 0.786, DT)
    R0 = random_rotation(rng)  # any base orientation (the estimate does not care)
    qj = robot.q_stand[7:] + 0.05 * rng.normal(size=robot.n_joints)
    dqj = 0.3 * rng.normal(size=robot.n_joints)
    w_base = 0.2 * rng.normal(size=3)  # base angular velocity, world
    p_foot = np.array([0.4, 0.1, 0.0])
    h = 1e-6

    def state(t):
        R = pin.exp3(w_base * t) @ R0
        q = _pose_on_left_sole(robot, qj + dqj * t, R, p_foot)
        return q

    q0, q1 = state(0.0), state(h)
    imu0 = robot.frame_placement(q0, robot.frames.imu).rotation
    imu1 = robot.frame_placement(q1, robot.frames.imu).rotation
    gyro = pin.log3(imu0.T @ imu1) / h  # imu-frame angular velocity
    feet = np.array([p_foot, p_foot + np.array([0.0, -0.19, 0.0])])
    F = (np.array([0.0, 0.0, 490.0]), np.zeros(3))  # all the weight on the left foot
    T = (np.zeros(3), np.zeros(3))
    s = est.update(q0[7:], dqj, imu0, gyro, F, T, feet, np.array([True, False]))
    np.testing.assert_allclose(s.com, robot.com(q0), atol=1e-9)
    np.testing.assert_allclose(s.com_velocity, (robot.com(q1) - robot.com(q0)) / h, atol=2e-5)
    np.testing.assert_allclose(s.R_world_base, pin.Quaternion(q0[3:7]).toRotationMatrix())
    Rt = robot.frame_placement(q0, robot.frames.torso).rotation
    assert math.cos(s.tilt[0]) * math.cos(s.tilt[1]) == pytest.approx(Rt[2, 2], abs=1e-9)
    # the soles' real orientations (the sole conformation reads them)
    R_soles = est.sole_rotations()
    for i, f in enumerate((robot.frames.l_sole, robot.frames.r_sole)):
        np.testing.assert_allclose(R_soles[i], robot.frame_placement(q0, f).rotation, atol=1e-12)


def test_estimator_without_load_uses_the_planned_contacts(robot):
    est = StateEstimator(robot, 0.786, DT)
    q = robot.q_stand
    R_imu = robot.frame_placement(q, robot.frames.imu).rotation
    z = (np.zeros(3), np.zeros(3))
    feet = np.array([[0.0, 0.095, 0.0], [0.0, -0.095, 0.0]])
    s = est.update(q[7:], np.zeros(robot.n_joints), R_imu, np.zeros(3), z, z, feet, [False, True])
    np.testing.assert_allclose(s.weights, [0.0, 1.0])
    assert not s.supported and not s.loaded.any()


# ----------------------------------------------------------------------------- one tick


def test_a_standing_tick_commands_the_standing_posture(robot, standing):
    ctrl, obs = standing
    ctrl.reset(obs)
    cmd = ctrl.step(obs)
    assert cmd.q.shape == (robot.n_joints,)
    np.testing.assert_allclose(cmd.q, robot.q_stand[7:], atol=2e-3)
    info = cmd.info
    for key, shape in (
        ("fz_des", (2,)),
        ("fz_meas", (2,)),
        ("tau_des", (2, 2)),
        ("tau_meas", (2, 2)),
        ("offset", (2, 3)),
        ("com_des", (3,)),
        ("com_meas", (3,)),
        ("dcm_des", (3,)),
        ("dcm_meas", (3,)),
        ("vrp_des", (3,)),
        ("vrp_meas", (3,)),
        ("zmp_meas", (3,)),
        ("com_offset", (2,)),
        ("delta_tau", (2,)),
        ("torso_tilt", (2,)),
    ):
        assert np.shape(info[key]) == shape, key
    assert info["fz_meas"].sum() == pytest.approx(robot.mass * 9.81, rel=0.05)
    np.testing.assert_allclose(info["com_meas"], robot.com(robot.q_stand), atol=2e-3)
    assert info["supported"] == 1.0 and info["ik_ok"] == 1.0
    # info arrays are copies: the next tick does not change them
    offset = info["offset"].copy()
    ctrl.step(obs)
    np.testing.assert_array_equal(info["offset"], offset)


def test_metrics_keys(robot, standing):
    ctrl, obs = standing
    ctrl.reset(obs)
    for _ in range(5):
        ctrl.step(obs)
    m = ctrl.metrics()
    for key in (
        "max_torso_tilt_deg",
        "max_dcm_error_m",
        "max_zmp_margin_violation_m",
        "final_position_error_m",
        "peak_fz_N",
        "max_compliance_offset",
        "recovery_time_s",
    ):
        assert key in m
    assert set(m["peak_fz_N"]) == {"left", "right"}
    assert set(m["max_compliance_offset"]) == {"z_m", "roll_rad", "pitch_rad"}
    assert m["recovery_time_s"] is None  # never lifted off


def test_support_margin_of_a_rectangle():
    corners = np.array([[0.1, 0.05], [0.1, -0.05], [-0.1, -0.05], [-0.1, 0.05]])
    assert support_margin(np.zeros(2), corners) == pytest.approx(0.05)
    assert support_margin(np.array([0.09, 0.0]), corners) == pytest.approx(0.01)
    assert support_margin(np.array([0.13, 0.0]), corners) == pytest.approx(-0.03)


@pytest.mark.slow
def test_recovery_time_after_lift_off(robot):
    """Lift-off at the last drop of the total force, recovery when |Δz| stays <= 1 mm."""
    ctrl = WalkingController(robot, DT, {"mode": "stand"})
    m = WalkingMetrics(WalkingMetricsConfig(), robot, ctrl.pattern, DT)

    class Est:
        pass

    e = Est()
    e.dcm, e.tilt, e.zmp, e.com = np.zeros(3), np.zeros(2), np.zeros(3), np.zeros(3)
    e.loaded = np.array([True, True])
    for k in range(1000):
        t = k * DT
        lifted = t >= 2.0
        e.fz = np.zeros(2) if lifted else np.full(2, 245.0)
        e.total_force = float(e.fz.sum())
        e.supported = not lifted
        dz = 0.012 if not lifted else 0.012 * math.exp(-3.0 * (t - 2.0))
        m.update(t, 0, np.zeros(3), e, np.array([[dz, 0, 0], [-dz, 0, 0]]), True)
    r = m.result()
    assert r["liftoff_time_s"] == pytest.approx(2.0)
    assert r["recovery_time_s"] == pytest.approx(math.log(12.0) / 3.0, abs=2 * DT)
    assert r["max_compliance_offset"]["z_m"] == pytest.approx(0.012)


def test_the_dcm_error_reaches_the_ankle_in_the_heading_frame(robot, standing):
    """``ankle_compliance.dcm_cop_gain``: the controller passes ξ - ξ^d (heading frame)."""
    _, obs = standing
    seen = []
    for gain, expect in (([1.0, 0.0], True), ([0.0, 0.0], False)):
        ctrl = WalkingController(
            robot, DT, {"mode": "stand", "ankle_compliance": {"dcm_cop_gain": gain}}
        )
        update = ctrl.ankle.update

        def spy(*args, dcm_error=None, _update=update, **kw):
            seen.append(None if dcm_error is None else np.array(dcm_error))
            return _update(*args, dcm_error=dcm_error, **kw)

        ctrl.ankle.update = spy
        ctrl.reset(obs)
        info = ctrl.step(obs).info
        if expect:  # stand mode: heading 0, so the heading frame is the world's
            np.testing.assert_allclose(seen[-1], (info["dcm_meas"] - info["dcm_des"])[:2])
            assert seen[-1].any()
        else:
            assert seen[-1] is None


def test_reset_zeroes_the_sole_conformation(standing):
    ctrl, obs = standing
    ctrl.conformation.correction[:] = 0.1
    ctrl.conformation.tilt[:] = 0.1
    ctrl.reset(obs)
    assert not ctrl.conformation.correction.any() and not ctrl.conformation.tilt.any()


def test_the_swing_ankle_relief_is_logged_and_reset(standing):
    ctrl, obs = standing
    ctrl.reset(obs)
    info = ctrl.step(obs).info
    np.testing.assert_array_equal(info["swing_ankle"], [0.0, 0.0])  # both feet stand
    ctrl.swing_ankle.relief[:] = 0.1
    ctrl.reset(obs)
    assert not ctrl.swing_ankle.relief.any()
