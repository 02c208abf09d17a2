from __future__ import annotations

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError, SimulationError
from wbcomp.interfaces import Backend
from wbcomp.sim import (
    BoxConfig,
    ChannelFaults,
    FtFaults,
    HoistConfig,
    PushConfig,
    SensorsConfig,
    ServoConfig,
    SimConfig,
    TerrainConfig,
)

pytest.importorskip("mujoco")

from wbcomp.sim.mujoco import MujocoBackend, MujocoConfig


def _hold(sim, robot, ticks):
    obs = sim.reset()
    for _ in range(ticks):
        obs = sim.step(robot.q_stand[7:])
    return obs


def test_is_a_backend_with_the_builtin_members(bhr6p):
    sim = MujocoBackend(bhr6p)
    assert isinstance(sim, Backend)
    assert sim.dt == SimConfig().dt and sim.t == 0.0
    assert sim.body_names == tuple(b.name for b in bhr6p.contact_bodies)
    assert sim.saturated.shape == (bhr6p.n_joints,)
    points, forces, depth = sim.contact_state()
    n = sum(len(b.points) for b in bhr6p.contact_bodies)
    assert points.shape == forces.shape == (n, 3) and depth.shape == (n,)
    assert sim.robot is bhr6p and sim.terrain.flat and sim.sensors is not None


def test_standing_holds_q_stand_and_ground_truth_is_consistent(bhr6p):
    sim = MujocoBackend(bhr6p)
    obs = _hold(sim, bhr6p, 250)
    gt = sim.ground_truth()
    assert sim.t == pytest.approx(1.0)
    np.testing.assert_allclose(obs.q_joints, bhr6p.q_stand[7:], atol=5e-3)  # torque servos sag
    np.testing.assert_allclose(gt.com, bhr6p.com(bhr6p.q_stand), atol=2e-3)
    total = sum(gt.contact_forces[b] for b in sim.body_names)
    assert total[2] == pytest.approx(bhr6p.mass * 9.81, rel=0.01)
    np.testing.assert_allclose(total[:2], 0.0, atol=5.0)  # the torque servos still sway
    for sole in ("l_sole", "r_sole"):
        cop = gt.contact_cops[sole]
        np.testing.assert_allclose(cop[:2], gt.frames[sole][:2], atol=0.03)
    assert 0.0 < gt.penetration < 1e-3
    assert np.isnan(gt.contact_cops["chest"]).all()
    np.testing.assert_allclose(gt.momentum, 0.0, atol=0.3)  # a slow sway remains at 1 s


def test_timestep_must_divide_dt(bhr6p):
    with pytest.raises(ConfigError, match=r"sim\.mujoco\.timestep"):
        MujocoBackend(bhr6p, SimConfig(mujoco=MujocoConfig(timestep=0.0003)))


def test_bad_command_is_refused(bhr6p):
    sim = MujocoBackend(bhr6p)
    with pytest.raises(SimulationError, match="shape"):
        sim.step(np.zeros(3))
    cmd = bhr6p.q_stand[7:].copy()
    cmd[2] = np.nan
    with pytest.raises(SimulationError, match="l_hip_pitch"):
        sim.step(cmd)


def test_command_delay_holds_the_reset_posture(bhr6p):
    sim = MujocoBackend(bhr6p, SimConfig(command_delay=5))
    sim.reset()
    cmd = bhr6p.q_stand[7:].copy()
    k = bhr6p.joint_names.index("l_elbow_pitch")
    cmd[k] -= 0.3
    for _ in range(5):
        obs = sim.step(cmd)
    assert abs(obs.q_joints[k] - bhr6p.q_stand[7 + k]) < 1e-3
    for _ in range(50):
        obs = sim.step(cmd)
    assert abs(obs.q_joints[k] - cmd[k]) < 0.03  # the elbow's torque servo sags a little


def test_push_moves_the_robot_and_is_reported(bhr6p):
    push = PushConfig(name="p", frame="torso", force=(80.0, 0.0, 0.0), start=0.02, duration=0.1)
    sim = MujocoBackend(bhr6p, actions=[push])
    sim.reset()
    for _ in range(10):
        sim.step(bhr6p.q_stand[7:])
    gt = sim.ground_truth()
    np.testing.assert_allclose(gt.action_forces["p"], [80.0, 0.0, 0.0])
    assert gt.com_velocity[0] > 0.01


def test_ground_truth_contact_forces_are_the_terrain_forces_of_the_period(bhr6p):
    """Period means of the terrain's forces: a push on the chest's body is none of them."""
    push = PushConfig(name="p", frame="torso", force=(80.0, 0.0, 0.0), start=0.0, duration=0.2)
    sim = MujocoBackend(bhr6p, actions=[push])
    _hold(sim, bhr6p, 25)
    gt = sim.ground_truth()
    assert np.all(gt.contact_forces["chest"] == 0.0)
    soles = gt.contact_forces["l_sole"] + gt.contact_forces["r_sole"]
    # the soles carry the weight (the robot rocks) and hold it against the push
    assert 0.8 < soles[2] / (bhr6p.mass * 9.81) < 1.2
    assert -80.0 < soles[0] < -10.0
    last = sum(f for f, b in zip(sim._contacts.forces, sim._body_of_geom, strict=True) if b < 2)
    assert not np.allclose(last, soles, rtol=1e-9, atol=1e-9)  # a mean, not the last step


def test_hoist_carries_the_robot(bhr6p):
    hoist = HoistConfig(
        name="h", frame="torso", keyframes=((0.0, 0.0), (0.2, 0.1), (1.0, 0.1)), relative=True
    )
    sim = MujocoBackend(bhr6p, actions=[hoist])
    obs = _hold(sim, bhr6p, 200)
    gt = sim.ground_truth()
    assert gt.action_forces["h"][2] > 0.8 * bhr6p.mass * 9.81
    assert obs.ft["l_ft"].force[2] + obs.ft["r_ft"].force[2] < 1.0  # feet in the air
    assert gt.base_position[2] > bhr6p.q_stand[2] + 0.05


def test_sensor_faults_use_the_shared_sensor_model(bhr6p):
    bias = SensorsConfig(l_ft=FtFaults(force=ChannelFaults(bias=(0.0, 0.0, 25.0))))
    plain = _hold(MujocoBackend(bhr6p), bhr6p, 20)
    biased = _hold(MujocoBackend(bhr6p, sensors=bias), bhr6p, 20)
    assert biased.ft["l_ft"].force[2] - plain.ft["l_ft"].force[2] == pytest.approx(25.0, abs=1e-6)
    np.testing.assert_allclose(biased.ft["r_ft"].force, plain.ft["r_ft"].force)


def test_torque_limit_makes_an_overloaded_joint_yield(bhr6p):
    sim = MujocoBackend(bhr6p)
    sim.reset()
    cmd = bhr6p.q_stand[7:].copy()
    k = bhr6p.joint_names.index("l_knee_pitch")
    cmd[k] += 1.0  # a jump: the servo demands far more than the knee's torque limit
    obs = sim.step(cmd)
    assert sim.saturated[k]
    assert abs(sim.ground_truth().joint_torques[k]) <= bhr6p.tau_max[k] * (1 + 1e-9)
    assert abs(obs.q_joints[k] - cmd[k]) > 0.1
    unlimited = MujocoBackend(bhr6p, SimConfig(servo=ServoConfig(torque_limits=False)))
    unlimited.reset()
    unlimited.step(cmd)
    assert not unlimited.saturated.any()


def test_box_top_holds_a_sole_inside_its_footprint_only(bhr6p):
    sole = bhr6p.frame_placement(bhr6p.q_stand, "l_sole").translation
    box = BoxConfig(center=(float(sole[0]), float(sole[1])), size=(0.4, 0.25), height=0.02)
    q = bhr6p.q_stand.copy()
    q[2] += 0.02
    sim = MujocoBackend(bhr6p, terrain=TerrainConfig(boxes=(box,)))
    sim.reset(q)
    for _ in range(50):
        sim.step(bhr6p.q_stand[7:])
    gt = sim.ground_truth()
    assert gt.contact_forces["l_sole"][2] > 100.0
    assert gt.contact_cops["l_sole"][2] == pytest.approx(0.02, abs=1e-3)


def test_a_joint_is_driven_no_faster_than_its_velocity_limit(bhr6p):
    sim = MujocoBackend(bhr6p)
    sim.reset()
    k = bhr6p.joint_names.index("l_shoulder_pitch")
    cmd = bhr6p.q_stand[7:].copy()
    speeds = []
    for _ in range(60):  # a line at 1.5 v_max, towards the joint's lower limit
        cmd[k] -= 1.5 * bhr6p.v_max[k] * sim.dt
        speeds.append(abs(sim.step(cmd).v_joints[k]))
    assert max(speeds) <= 1.05 * bhr6p.v_max[k]  # gravity overshoots it a little
    assert max(speeds) > 0.95 * bhr6p.v_max[k]
