"""The numba kernels of the simulator against the numpy reference (``sim.kernel``).

Both kernels integrate the same equations with a different summation order, so the runs
are not bit-identical; they must stay together to rounding over the short runs below.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.sim import (
    BoxConfig,
    ContactConfig,
    ContactSimulator,
    HoistConfig,
    PushConfig,
    ServoConfig,
    SimConfig,
    TerrainConfig,
    _kernels,
)

pytestmark = pytest.mark.skipif(
    not _kernels.AVAILABLE, reason="numba is not installed (or NUMBA_DISABLE_JIT is set)"
)


def _pair(robot, config=None, **kwargs):
    config = config if config is not None else SimConfig()
    sims = []
    for kernel in ("numpy", "numba"):
        sim = ContactSimulator(robot, dataclasses.replace(config, kernel=kernel), **kwargs)
        assert sim.kernel == kernel
        sims.append(sim)
    return sims


def _run(robot, sims, commands, q0=None, v0=None):
    """Step both simulators with the same commands; the largest differences seen."""
    for sim in sims:
        sim.reset(q0, v0)
    worst = dict.fromkeys(("q", "v", "f", "ft", "imu", "tau", "gt"), 0.0)
    for cmd in commands:
        obs = [sim.step(cmd) for sim in sims]
        a, b = sims
        worst["q"] = max(worst["q"], np.abs(a.q - b.q).max())
        worst["v"] = max(worst["v"], np.abs(a.v - b.v).max())
        fa, fb = a.contact_state()[1], b.contact_state()[1]
        worst["f"] = max(worst["f"], np.abs(fa - fb).max())
        for name in ("l_ft", "r_ft"):
            for part in ("force", "torque"):
                x = getattr(obs[0].ft[name], part)
                y = getattr(obs[1].ft[name], part)
                worst["ft"] = max(worst["ft"], np.abs(x - y).max())
        for part in ("orientation", "angular_velocity", "linear_acceleration"):
            x = getattr(obs[0].imu, part)
            y = getattr(obs[1].imu, part)
            worst["imu"] = max(worst["imu"], np.abs(x - y).max())
        ga, gb = a.ground_truth(), b.ground_truth()
        worst["tau"] = max(worst["tau"], np.abs(ga.joint_torques - gb.joint_torques).max())
        for field in (
            "momentum",
            "com",
            "com_velocity",
            "torso_orientation",
            "base_orientation",
            "base_linear_velocity",
            "base_angular_velocity",
        ):
            x, y = getattr(ga, field), getattr(gb, field)
            worst["gt"] = max(worst["gt"], np.abs(x - y).max())
        for name in ga.contact_forces:
            x, y = ga.contact_forces[name], gb.contact_forces[name]
            worst["f"] = max(worst["f"], np.abs(x - y).max())
            ca, cb = ga.contact_cops[name], gb.contact_cops[name]
            assert np.array_equal(np.isnan(ca), np.isnan(cb))
            if not np.isnan(ca).any() and x[2] > 1.0:  # (a CoP under a few mN is noise)
                worst["gt"] = max(worst["gt"], np.abs(ca - cb).max())
            pa, pb = ga.penetration_by_body[name], gb.penetration_by_body[name]
            worst["gt"] = max(worst["gt"], abs(pa - pb))
        for role in ga.frames:
            worst["gt"] = max(worst["gt"], np.abs(ga.frames[role] - gb.frames[role]).max())
        assert obs[0].t == obs[1].t
    return worst


def _check(worst, scale=1.0):
    """Tolerances: states ~1e-9, forces and torques (hundreds of N) ~1e-6."""
    assert worst["q"] < 1e-9 * scale, worst
    assert worst["v"] < 1e-8 * scale, worst
    assert worst["gt"] < 1e-8 * scale, worst
    assert worst["imu"] < 1e-6 * scale, worst
    assert worst["f"] < 1e-6 * scale, worst
    assert worst["ft"] < 1e-6 * scale, worst
    assert worst["tau"] < 1e-6 * scale, worst


def _stand_commands(robot, n):
    return [np.asarray(robot.q_stand[7:], dtype=float)] * n


def _scripted_commands(robot, n, amplitude=0.1):
    """Every joint on its own sine (a scripted whole-body motion)."""
    q = np.asarray(robot.q_stand[7:], dtype=float)
    phases = np.linspace(0.0, np.pi, q.size)
    return [q + amplitude * np.sin(2 * np.pi * 1.5 * 0.004 * k + phases) for k in range(n)]


def test_one_period_agrees_to_rounding(bhr6p):
    sims = _pair(bhr6p)
    worst = _run(bhr6p, sims, _scripted_commands(bhr6p, 1))
    assert worst["q"] < 1e-14 and worst["v"] < 1e-12, worst
    assert worst["f"] < 1e-9 and worst["ft"] < 1e-9, worst


def test_standing(bhr6p):
    _check(_run(bhr6p, _pair(bhr6p), _stand_commands(bhr6p, 125)))


@pytest.mark.parametrize("servo", ["second_order", "ideal"])
def test_scripted_joint_motion(bhr6p, servo):
    sims = _pair(bhr6p, SimConfig(servo=ServoConfig(model=servo)))
    _check(_run(bhr6p, sims, _scripted_commands(bhr6p, 125)))


def test_viscous_friction_and_cone_projection(bhr6p):
    contact = ContactConfig(friction_model="viscous", project_cone=True)
    sims = _pair(bhr6p, SimConfig(contact=contact))
    _check(_run(bhr6p, sims, _scripted_commands(bhr6p, 100)))


def test_anchor_friction_with_cone_projection_on_an_impact(bhr6p):
    q0 = np.array(bhr6p.q_stand, dtype=float)
    q0[2] += 0.03  # dropped from 3 cm: impact forces leave the cone without projection
    sims = _pair(bhr6p, SimConfig(contact=ContactConfig(project_cone=True)))
    _check(_run(bhr6p, sims, _stand_commands(bhr6p, 100), q0=q0))
    # the projection did act: without it the run differs
    plain = ContactSimulator(bhr6p, SimConfig(kernel="numba"))
    plain.reset(q0)
    for cmd in _stand_commands(bhr6p, 100):
        plain.step(cmd)
    assert np.abs(plain.q - sims[1].q).max() > 1e-6


def test_box_terrain_sole_on_an_edge(bhr6p):
    sole = bhr6p.frame_position(bhr6p.q_stand, "l_sole")
    # a 1 cm box whose back edge runs under the middle of the left sole
    box = BoxConfig(center=(sole[0] + 0.2, sole[1]), size=(0.4, 0.25), height=0.01)
    sims = _pair(bhr6p, terrain=TerrainConfig(boxes=(box,)))
    for sim in sims:
        sim.reset()
    worst = _run(bhr6p, sims, _scripted_commands(bhr6p, 125, 0.05))
    depth = sims[1].contact_state()[2]
    assert np.any(depth > 0.0)
    _check(worst)


def test_box_side_faces_and_viscous(bhr6p):
    sole = bhr6p.frame_position(bhr6p.q_stand, "r_sole")
    # the front of the right sole inside a box (pushed out by its side face)
    box = BoxConfig(center=(sole[0] + 0.3, sole[1]), size=(0.4, 0.25), height=0.05)
    contact = ContactConfig(friction_model="viscous", project_cone=True)
    sims = _pair(bhr6p, SimConfig(contact=contact), terrain=TerrainConfig(boxes=(box,)))
    _check(_run(bhr6p, sims, _stand_commands(bhr6p, 75)))


def test_push_and_hoist(bhr6p):
    actions = (
        PushConfig(name="push", frame="torso", force=(120.0, 40.0, 0.0), start=0.05, duration=0.2),
        HoistConfig(
            name="hoist",
            frame="torso",
            offset=(0.0, 0.0, 0.3),
            keyframes=((0.0, 0.0), (0.4, -0.02)),
        ),
    )
    sims = _pair(bhr6p, actions=actions)
    worst = _run(bhr6p, sims, _stand_commands(bhr6p, 100))
    assert np.any(sims[1].ground_truth().action_forces["hoist"] != 0.0)
    _check(worst)


def test_fall_with_saturated_torques(bhr6p):
    """A deep squat commanded at once: the knees and hips hit their torque limits."""
    q = np.asarray(bhr6p.q_stand[7:], dtype=float).copy()
    names = list(bhr6p.joint_names)
    for name, dq in (("knee_pitch", 1.6), ("hip_pitch", -0.8), ("ankle_pitch", -0.8)):
        for side in ("l_", "r_"):
            if side + name in names:
                q[names.index(side + name)] += dq
    sims = _pair(bhr6p)
    worst = _run(bhr6p, sims, [q] * 100)
    assert sims[0].saturated.any() and sims[1].saturated.any()
    assert np.array_equal(sims[0].saturated, sims[1].saturated)
    # contacts and active sets switch: differences may grow, but stay tiny
    _check(worst, scale=100.0)


def test_unwatched_command_jump_in_free_flight(bhr6p):
    """The first-substep torque check saturates an arm jump the same way in both kernels."""
    q0 = bhr6p.q_stand.copy()
    q0[2] += 5.0
    cmd = np.asarray(bhr6p.q_stand[7:], dtype=float).copy()
    jump = cmd.copy()
    names = list(bhr6p.joint_names)
    for name in ("l_shoulder_pitch", "r_shoulder_pitch", "l_elbow_pitch", "r_elbow_pitch"):
        jump[names.index(name)] -= 0.6
    sims = _pair(bhr6p)
    worst = _run(bhr6p, sims, [cmd] * 5 + [jump] * 20, q0=q0)
    assert sims[0].saturated.any()
    assert np.array_equal(sims[0].saturated, sims[1].saturated)
    _check(worst, scale=100.0)


def test_numpy_fallback_without_numba(bhr6p, monkeypatch):
    import wbcomp.sim.simulator as simulator

    monkeypatch.setattr(_kernels, "AVAILABLE", False)
    monkeypatch.setattr(simulator, "_NUMBA_WARNED", False)
    with pytest.warns(RuntimeWarning, match="numba"):
        sim = ContactSimulator(bhr6p)
    assert sim.kernel == "numpy"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ContactSimulator(bhr6p)  # one warning per process, not per simulator
    sim.step(np.asarray(bhr6p.q_stand[7:], dtype=float))


def test_kernel_from_task_dict():
    assert SimConfig.from_dict({"kernel": "numpy"}, path="sim").kernel == "numpy"
    with pytest.raises(ConfigError, match=r"sim\.kernel"):
        SimConfig.from_dict({"kernel": "fortran"}, path="sim")


def test_sensor_faults_see_the_same_readings(bhr6p):
    """Noise, bias, delay and a dropout applied to the kernel's read-only readings."""
    from wbcomp.sim import (
        ChannelFaults,
        DropoutWindow,
        EncoderFaults,
        FtFaults,
        ImuFaults,
        SensorsConfig,
    )

    sensors = SensorsConfig(
        l_ft=FtFaults(force=ChannelFaults(noise_std=2.0, bias=(0.0, 0.0, 20.0)), delay=0.008),
        imu=ImuFaults(
            orientation=ChannelFaults(noise_std=0.01),
            dropout=(DropoutWindow(start=0.1, duration=0.02, mode="stale"),),
        ),
        encoders=EncoderFaults(velocity=ChannelFaults(noise_std=0.01)),
    )
    sims = _pair(bhr6p, sensors=sensors, seed=3)
    _check(_run(bhr6p, sims, _scripted_commands(bhr6p, 60)))
    obs = [sim.step(np.asarray(bhr6p.q_stand[7:], dtype=float)) for sim in sims]
    for a, b in (
        (obs[0].ft["l_ft"].force, obs[1].ft["l_ft"].force),
        (obs[0].v_joints, obs[1].v_joints),
    ):
        np.testing.assert_allclose(a, b, atol=1e-6)
        assert not b.flags.writeable
    ideal = ContactSimulator(bhr6p, SimConfig(kernel="numba"), seed=3)
    ideal.reset()
    plain = ideal.step(np.asarray(bhr6p.q_stand[7:], dtype=float))
    assert not np.allclose(plain.ft["l_ft"].force, obs[1].ft["l_ft"].force, atol=1.0)


def test_observation_arrays_are_read_only_and_fresh(bhr6p):
    sim = ContactSimulator(bhr6p)
    assert sim.kernel == "numba"
    cmd = np.asarray(bhr6p.q_stand[7:], dtype=float)
    first = sim.step(cmd)
    gt = sim.ground_truth()
    kept = (first.q_joints.copy(), first.ft["r_ft"].torque.copy(), gt.com.copy())
    for x in (first.q_joints, first.imu.orientation, first.ft["l_ft"].force, gt.q, gt.com):
        assert not x.flags.writeable
    for _ in range(5):
        sim.step(cmd + 0.05)
    assert np.array_equal(first.q_joints, kept[0])
    assert np.array_equal(first.ft["r_ft"].torque, kept[1])
    assert np.array_equal(gt.com, kept[2])


def test_free_flyer_integration_matches_pinocchio(bhr6p):
    import pinocchio as pin

    rng = np.random.default_rng(0)
    model = bhr6p.model
    for _ in range(300):
        q = np.array(bhr6p.q_stand, dtype=float)
        q[:3] = rng.standard_normal(3)
        quat = rng.standard_normal(4)
        q[3:7] = quat / np.linalg.norm(quat)
        # from rest to fast spins: both Taylor branches of exp6/exp3 and the exact ones
        v = rng.standard_normal(model.nv) * 10.0 ** rng.uniform(-6.0, 2.5)
        qj = rng.standard_normal(model.nv - 6)
        expected = pin.integrate(model, q, 0.001 * v)
        expected[7:] = qj
        out = np.empty(model.nq)
        _kernels._integrate(q, v, 0.001, qj, out)
        np.testing.assert_allclose(out, expected, rtol=0.0, atol=1e-15)


def test_hard_stops_velocity_limits_and_command_delay(bhr6p):
    """Arm joints commanded past their range at once: velocity limits, then hard stops."""
    names = list(bhr6p.joint_names)
    arm = [i for i, n in enumerate(names) if "shoulder" in n or "elbow" in n]
    assert arm
    cmd = np.asarray(bhr6p.q_stand[7:], dtype=float).copy()
    cmd[arm] = np.asarray(bhr6p.q_max)[arm] + 0.3
    sims = _pair(bhr6p, SimConfig(command_delay=2))
    _check(_run(bhr6p, sims, [cmd] * 150))
    q_arm = sims[1].q[7:][arm]
    assert np.all(q_arm <= np.asarray(bhr6p.q_max)[arm] + 1e-12)
    assert np.any(q_arm >= np.asarray(bhr6p.q_max)[arm] - 1e-9)  # at the stop


def test_numpy_fallback_on_an_unexpected_pinocchio_layout(bhr6p, monkeypatch):
    import wbcomp.sim.simulator as simulator

    monkeypatch.setattr(simulator, "_placements_view", lambda data, njoints: None)
    monkeypatch.setattr(simulator, "_NUMBA_WARNED", False)
    with pytest.warns(RuntimeWarning, match="layout"):
        sim = ContactSimulator(bhr6p)
    assert sim.kernel == "numpy"
