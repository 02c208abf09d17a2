"""Physics of the contact simulator: statics, free flight, F/T readings, obstacles."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from wbcomp.exceptions import ParameterError, SimulationError
from wbcomp.sim import (
    BoxConfig,
    ContactSimulator,
    HoistConfig,
    PushConfig,
    ServoConfig,
    SimConfig,
    TerrainConfig,
)

G = 9.81


def settle(sim, cmd, n):
    obs = None
    for _ in range(n):
        obs = sim.step(cmd)
    return obs


def ft_cop_world(robot, q, obs):
    """CoP on z = 0 from the two F/T sensors (their poses from kinematics)."""
    force = np.zeros(3)
    moment = np.zeros(3)
    for name, frame in (("l_ft", robot.frames.l_ft), ("r_ft", robot.frames.r_ft)):
        pose = robot.frame_placement(q, frame)
        f = pose.rotation @ obs.ft[name].force
        tau = pose.rotation @ obs.ft[name].torque
        force += f
        moment += np.cross(pose.translation, f) + tau
    return np.array([-moment[1] / force[2], moment[0] / force[2]]), force


@pytest.mark.parametrize("servo", ["second_order", "ideal"])
def test_standing_still_weight_and_cop_under_com(bhr6p, servo):
    sim = ContactSimulator(bhr6p, SimConfig(servo=ServoConfig(model=servo)))
    sim.reset(bhr6p.q_stand)
    obs = settle(sim, bhr6p.q_stand[7:], 250)  # 1 s
    gt = sim.ground_truth()
    fz = sum(f[2] for f in gt.contact_forces.values())
    assert fz == pytest.approx(bhr6p.mass * G, rel=5e-3)
    cop, force = ft_cop_world(bhr6p, np.array(gt.q), obs)
    assert force[2] == pytest.approx(bhr6p.mass * G, rel=5e-3)
    assert np.linalg.norm(cop - gt.com[:2]) < 5e-3
    # still standing: base at rest, feet did not slide
    assert np.linalg.norm(gt.base_linear_velocity) < 1e-3
    assert (
        np.linalg.norm(
            gt.frames["l_sole"][:2] - sim.robot.frame_position(bhr6p.q_stand, "l_sole")[:2]
        )
        < 1e-3
    )


@pytest.mark.parametrize("servo", ["second_order", "ideal"])
def test_free_flight_momentum_while_joints_move(bhr6p, servo):
    sim = ContactSimulator(bhr6p, SimConfig(servo=ServoConfig(model=servo)))
    q = bhr6p.q_stand.copy()
    q[2] += 5.0  # far above the ground
    v = np.zeros(bhr6p.nv)
    v[3:6] = [0.3, -0.5, 0.4]  # tumbling: non-zero angular momentum
    sim.reset(q, v)
    model = bhr6p.model
    data = model.createData()

    def centroidal(gt):
        qq, vv = np.array(gt.q), np.array(gt.v)
        pin.computeCentroidalMomentum(model, data, qq, vv)
        return data.hg.vector.copy(), pin.centerOfMass(model, data, qq).copy()

    h0, c0 = centroidal(sim.ground_truth())
    phases = np.arange(bhr6p.n_joints)
    times, coms, moms = [0.0], [c0], [h0]
    for k in range(1, 151):
        t = k * sim.dt
        cmd = bhr6p.q_stand[7:] + 0.3 * np.sin(2 * np.pi * 1.5 * t + phases) - 0.3 * np.sin(phases)
        sim.step(cmd)
        gt = sim.ground_truth()
        assert gt.penetration == 0.0
        h, c = centroidal(gt)
        times.append(t)
        coms.append(c)
        moms.append(h)
    moms = np.array(moms)
    joints_moved = np.abs(np.array(sim.ground_truth().q[7:]) - bhr6p.q_stand[7:]).max()
    assert joints_moved > 0.1
    # angular momentum about the CoM is constant
    k0 = np.linalg.norm(h0[3:])
    assert np.abs(moms[:, 3:] - h0[3:]).max() <= 1e-6 * k0
    # linear momentum changes by m g t exactly, and the CoM falls with g
    t = np.array(times)
    expected = h0[:3][None] + bhr6p.mass * np.outer(t, [0.0, 0.0, -G])
    assert np.abs(moms[:, :3] - expected).max() < 1e-9 * bhr6p.mass
    coms = np.array(coms)
    acc = 2.0 * np.polyfit(t, coms, 2)[0]
    assert acc == pytest.approx([0.0, 0.0, -G], abs=0.03)


def test_unwatched_command_jump_is_torque_limited(bhr6p):
    """An arm command jump in free flight (no impact, nothing near its limit before)."""
    names = list(bhr6p.joint_names)
    arms = [names.index(n) for n in ("l_shoulder_pitch", "r_shoulder_pitch")]
    q = bhr6p.q_stand.copy()
    q[2] += 5.0  # far above the ground: no contact force can switch the torque check on
    rates = []
    for limits in (True, False):
        servo = ServoConfig(model="second_order", torque_limits=limits)
        sim = ContactSimulator(bhr6p, SimConfig(servo=servo))
        sim.reset(q)
        cmd = np.asarray(bhr6p.q_stand[7:], dtype=float).copy()
        settle(sim, cmd, 5)
        assert not sim._watch  # the period of the jump starts unwatched
        cmd[arms] -= 0.6
        sim.step(cmd)
        rates.append(np.abs(sim.v[6:][arms]))
        for _ in range(5):
            tau = np.abs(np.asarray(sim.ground_truth().joint_torques))
            assert (tau <= bhr6p.tau_max * (1.0 + 1e-9)).all()
            sim.step(cmd)
        if limits:
            assert sim.saturated[arms].all()
    limited, free = rates
    # the 40 N·m shoulders cannot give the arms the servo's unlimited acceleration
    assert (limited < 0.8 * free).all(), (limited, free)


def test_ft_readings_equal_contact_wrench_below_sensor(bhr6p):
    push = PushConfig(start=0.1, duration=0.3, force=(40.0, 25.0, 0.0))
    sim = ContactSimulator(bhr6p, SimConfig(), actions=[push])
    sim.reset(bhr6p.q_stand)
    obs = settle(sim, bhr6p.q_stand[7:], 50)
    gt = sim.ground_truth()
    points, forces, _ = sim.contact_state()
    body = sim.contact.body_index
    checked = 0
    for sensor, sole in (("l_ft", "l_sole"), ("r_ft", "r_sole")):
        on = body == sim.body_names.index(sole)
        pose = bhr6p.frame_placement(np.array(gt.q), getattr(bhr6p.frames, sensor))
        f = forces[on].sum(axis=0)
        tau = np.cross(points[on] - pose.translation, forces[on]).sum(axis=0)
        np.testing.assert_allclose(obs.ft[sensor].force, pose.rotation.T @ f, atol=1e-9)
        np.testing.assert_allclose(obs.ft[sensor].torque, pose.rotation.T @ tau, atol=1e-9)
        assert abs(f[0]) > 1.0  # the push makes shear forces
        checked += 1
    assert checked == 2
    np.testing.assert_allclose(gt.action_forces["push"], push.force)


def _raise_left_foot(robot, dz):
    """Left-leg pitch joints lifting the left sole by dz, same x and orientation."""
    q = robot.q_stand.copy()
    idx = [robot.joint_q_index(n) for n in ("l_hip_pitch", "l_knee_pitch", "l_ankle_pitch")]
    vidx = [robot.joint_v_index(n) for n in ("l_hip_pitch", "l_knee_pitch", "l_ankle_pitch")]
    target = robot.frame_placement(q, "l_sole")
    goal = target.translation + np.array([0.0, 0.0, dz])
    for _ in range(20):
        pose = robot.frame_placement(q, "l_sole")
        err = np.array(
            [*(goal - pose.translation)[[0, 2]], -pin.log3(pose.rotation @ target.rotation.T)[1]]
        )
        jac = robot.frame_jacobian(q, "l_sole")[[0, 2, 4]][:, vidx]
        q[idx] += np.linalg.solve(jac, err)
    return q


def test_box_under_one_foot_raises_that_sole(bhr6p):
    height = 0.025
    q = _raise_left_foot(bhr6p, height)
    sole = bhr6p.frame_position(q, "l_sole")
    box = BoxConfig(center=(float(sole[0]), float(sole[1])), size=(0.4, 0.25), height=height)
    sim = ContactSimulator(bhr6p, SimConfig(), terrain=TerrainConfig(boxes=(box,)))
    sim.reset(q)
    settle(sim, q[7:], 150)
    total = 0.0
    for _ in range(100):  # the mean over 0.4 s: the soles jitter by a few % on the box
        sim.step(q[7:])
        total += sum(f[2] for f in sim.ground_truth().contact_forces.values()) / 100
    assert total == pytest.approx(bhr6p.mass * G, rel=5e-3)
    gt = sim.ground_truth()
    assert gt.frames["l_sole"][2] == pytest.approx(height, abs=1e-3)
    assert gt.frames["r_sole"][2] == pytest.approx(0.0, abs=1e-3)
    assert gt.frames["l_sole"][2] - gt.frames["r_sole"][2] == pytest.approx(height, abs=5e-4)
    fz = {n: gt.contact_forces[n][2] for n in ("l_sole", "r_sole")}
    assert min(fz.values()) > 0.2 * bhr6p.mass * G  # both feet carry the robot


def test_drop_lands_no_pulling_force_and_torque_limits(bhr6p):
    q = bhr6p.q_stand.copy()
    q[2] += 0.05
    sim = ContactSimulator(bhr6p, SimConfig())
    sim.reset(q)
    fz_min, tau_ratio, land = np.inf, 0.0, None
    for k in range(150):
        sim.step(bhr6p.q_stand[7:])
        gt = sim.ground_truth()
        _, forces, depth = sim.contact_state()
        if land is None and (depth > 0).any():
            land = k
        fz_min = min(fz_min, forces[:, 2].min())
        tau_ratio = max(tau_ratio, float((np.abs(gt.joint_torques) / bhr6p.tau_max).max()))
    assert land is not None and 15 < land < 35  # free fall of 5 cm takes 0.1 s
    assert fz_min >= -1e-9  # no pulling
    assert tau_ratio <= 1.0 + 1e-6
    assert sim.saturated.any()  # the landing overloads the knees: they yield
    assert np.degrees(np.arccos(gt.torso_orientation[2, 2])) < 2.0
    assert np.linalg.norm(gt.base_linear_velocity) < 0.05


def test_hoist_lifts_then_releases(bhr6p):
    hoist = HoistConfig(keyframes=((0.0, 0.0), (0.3, 0.1), (0.6, 0.1)), release=0.6)
    sim = ContactSimulator(bhr6p, SimConfig(), actions=[hoist])
    sim.reset(bhr6p.q_stand)
    settle(sim, bhr6p.q_stand[7:], 145)  # 0.58 s: lifted by 0.1 m minus the sag
    gt = sim.ground_truth()
    assert gt.penetration == 0.0  # feet off the ground
    sag = bhr6p.mass * G / hoist.stiffness
    assert gt.frames["l_sole"][2] == pytest.approx(0.1 - sag, abs=0.01)
    assert gt.action_forces["hoist"][2] == pytest.approx(bhr6p.mass * G, rel=0.05)
    settle(sim, bhr6p.q_stand[7:], 200)
    gt = sim.ground_truth()
    assert np.all(gt.action_forces["hoist"] == 0.0)
    fz = sum(f[2] for f in gt.contact_forces.values())
    assert fz == pytest.approx(bhr6p.mass * G, rel=0.05)


def test_push_changes_momentum_by_its_impulse(bhr6p):
    q = bhr6p.q_stand.copy()
    q[2] += 5.0
    push = PushConfig(start=0.02, duration=0.1, force=(30.0, -10.0, 0.0))
    sim = ContactSimulator(bhr6p, SimConfig(), actions=[push])
    sim.reset(q)
    settle(sim, bhr6p.q_stand[7:], 50)
    gt = sim.ground_truth()
    expected = np.array(push.force) * push.duration + bhr6p.mass * np.array([0, 0, -G]) * gt.t
    np.testing.assert_allclose(gt.momentum[:3], expected, atol=1e-6)


def test_invalid_commands_and_states(bhr6p):
    sim = ContactSimulator(bhr6p)
    sim.reset()
    with pytest.raises(SimulationError, match="shape"):
        sim.step(np.zeros(3))
    bad = bhr6p.q_stand[7:].copy()
    bad[2] = np.nan
    with pytest.raises(SimulationError, match="l_hip_pitch"):
        sim.step(bad)
    with pytest.raises(ParameterError):
        sim.reset(np.zeros(5))


def test_imu_reads_gravity_at_rest_zero_in_free_fall_and_body_rates(bhr6p):
    sim = ContactSimulator(bhr6p, SimConfig(servo=ServoConfig(model="ideal")))
    sim.reset(bhr6p.q_stand)
    obs = settle(sim, bhr6p.q_stand[7:], 100)
    rot = bhr6p.frame_placement(np.array(sim.ground_truth().q), bhr6p.frames.imu).rotation
    np.testing.assert_allclose(obs.imu.orientation, rot, atol=1e-12)
    np.testing.assert_allclose(obs.imu.linear_acceleration, rot.T @ [0.0, 0.0, G], atol=1e-3)
    q = bhr6p.q_stand.copy()
    q[2] += 5.0
    v = np.zeros(bhr6p.nv)
    v[3:6] = [0.0, 0.0, 0.8]  # spinning about the vertical: the locked robot keeps w
    sim.reset(q, v)
    obs = settle(sim, bhr6p.q_stand[7:], 20)
    gt = sim.ground_truth()
    rot = np.asarray(obs.imu.orientation)
    np.testing.assert_allclose(
        obs.imu.angular_velocity, rot.T @ gt.base_angular_velocity, atol=1e-9
    )
    assert np.linalg.norm(gt.base_angular_velocity) > 0.5
    assert (
        np.linalg.norm(obs.imu.linear_acceleration) < 0.05
    )  # free fall (plus a small centripetal term)
