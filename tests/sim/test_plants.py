"""The two plants, built-in and MuJoCo, on the same standing robot."""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.runner.backend import make_backend
from wbcomp.runner.task import load_task
from wbcomp.sim import ContactSimulator, SimConfig

pytest.importorskip("mujoco")

from wbcomp.sim.mujoco import MujocoBackend

PLANTS = {"builtin": ContactSimulator, "mujoco": MujocoBackend}


@pytest.fixture(scope="module")
def standing(bhr6p):
    """The observation of each plant after 1 s holding ``q_stand`` on flat ground."""
    out = {}
    for name, plant in PLANTS.items():
        sim = plant(bhr6p, SimConfig())
        sim.reset()
        for _ in range(250):
            obs = sim.step(bhr6p.q_stand[7:])
        out[name] = obs
    return out


@pytest.mark.parametrize("plant", list(PLANTS))
def test_ft_sensors_sum_to_the_weight(standing, bhr6p, plant):
    obs = standing[plant]
    fz = obs.ft["l_ft"].force[2] + obs.ft["r_ft"].force[2]
    assert fz == pytest.approx(bhr6p.mass * 9.81, rel=0.01)


def test_ft_and_imu_conventions_agree(standing):
    a, b = standing["builtin"], standing["mujoco"]
    for sensor in ("l_ft", "r_ft"):
        np.testing.assert_allclose(b.ft[sensor].force, a.ft[sensor].force, atol=5.0)
        # the soles' centres of pressure differ by a few mm (the torque servos yield)
        np.testing.assert_allclose(b.ft[sensor].torque, a.ft[sensor].torque, atol=4.0)
        assert np.all(np.sign(b.ft[sensor].torque[:2]) == np.sign(a.ft[sensor].torque[:2]))
    np.testing.assert_allclose(b.imu.orientation, a.imu.orientation, atol=2e-3)
    # the MuJoCo plant still sways slowly at 1 s (its sole plates rest on 4 corner contacts)
    np.testing.assert_allclose(b.imu.angular_velocity, a.imu.angular_velocity, atol=1e-2)
    np.testing.assert_allclose(b.imu.linear_acceleration, a.imu.linear_acceleration, atol=0.15)
    np.testing.assert_allclose(b.q_joints, a.q_joints, atol=5e-3)  # torque servos sag a little


@pytest.mark.parametrize("plant", list(PLANTS))
def test_make_backend_builds_the_task_plant(bhr6p, plant):
    cfg = load_task("stand_flat", [f"sim.backend={plant}"]).config
    assert type(make_backend(bhr6p, cfg)) is PLANTS[plant]


def test_run_task_takes_any_backend_instance(bhr6p):
    from wbcomp.exceptions import ParameterError
    from wbcomp.runner import run_task

    sim = MujocoBackend(bhr6p)
    result = run_task("stand_flat", overrides=["duration=0.2"], backend=sim)
    assert sim.t == pytest.approx(0.2) and not result.metrics["fallen"]
    with pytest.raises(ParameterError, match="dt"):
        run_task("stand_flat", backend=ContactSimulator(bhr6p, SimConfig(dt=0.002)))
    with pytest.raises(ParameterError, match="Backend"):
        run_task("stand_flat", backend=object())


@pytest.mark.parametrize("degrees", [3.0, 5.0])
def test_both_plants_carry_a_robot_standing_on_a_slope_alike(bhr6p, degrees):
    from .plate_terrain import on_a_slope, stand

    slope = np.radians(degrees)
    terrain, q = on_a_slope(bhr6p, slope)
    weight = bhr6p.mass * 9.81
    normal = np.array([-np.sin(slope), 0.0, np.cos(slope)])  # of the slope
    up_slope = np.array([np.cos(slope), 0.0, np.sin(slope)])
    forces = {}
    for name, plant in PLANTS.items():
        gt, deepest = stand(plant(bhr6p, SimConfig(), terrain=terrain), bhr6p, 0.0, 1.0, q)
        forces[name] = np.array([gt.contact_forces["l_sole"], gt.contact_forces["r_sole"]])
        total = forces[name].sum(axis=0)
        np.testing.assert_allclose(total, [0.0, 0.0, weight], atol=0.015 * weight)
        assert total @ normal == pytest.approx(weight * np.cos(slope), rel=0.01)
        assert total @ up_slope == pytest.approx(weight * np.sin(slope), abs=0.015 * weight)
        assert deepest < 0.002
    np.testing.assert_allclose(forces["mujoco"], forces["builtin"], atol=0.015 * weight)
