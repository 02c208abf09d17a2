"""The simulator's compiled kernels against the same functions run as plain Python.

The kernels are the one implementation of the simulator's laws; numba compiles them, and
``NUMBA_DISABLE_JIT=1`` (or a missing numba) runs them interpreted. Both must give the
same runs to rounding (compiled code may contract or reorder floating-point operations).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from wbcomp.sim import ContactSimulator, SimConfig, _kernels

from .scenarios import trajectory

ROOT = Path(__file__).resolve().parents[2]
#: Absolute tolerances by quantity: states ~1e-9, forces and torques (hundreds of N) ~1e-6.
TOL = {"q": 1e-9, "v": 1e-8, "gt": 1e-8, "obs": 1e-6, "f": 1e-6, "tau": 1e-6}


def _interpreted(tmp_path, names, n):
    """The scenarios run in a fresh process with the kernels interpreted."""
    out = tmp_path / "interpreted.npz"
    env = dict(os.environ, NUMBA_DISABLE_JIT="1", PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "tests.sim.scenarios", str(out), str(n), *names]
    subprocess.run(cmd, check=True, cwd=ROOT, env=env, timeout=600)
    return np.load(out)


def _compare(bhr6p, tmp_path, names, n, scale=1.0):
    ref = _interpreted(tmp_path, names, n)
    for name in names:
        run = trajectory(bhr6p, name, n)
        for key, tol in TOL.items():
            np.testing.assert_allclose(
                run[key], ref[f"{name}/{key}"], rtol=0.0, atol=tol * scale, err_msg=f"{name}/{key}"
            )
        np.testing.assert_array_equal(run["saturated"], ref[f"{name}/saturated"])


def test_compiled_equals_interpreted_standing_and_moving(bhr6p, tmp_path):
    _compare(bhr6p, tmp_path, ["stand", "scripted"], 10)


@pytest.mark.slow
def test_compiled_equals_interpreted_every_feature(bhr6p, tmp_path):
    """Servo models, friction models, cone projection, boxes, actions, torque saturation."""
    names = ["ideal", "viscous_cone", "box_edge", "push_hoist", "drop_cone"]
    _compare(bhr6p, tmp_path, names, 40)
    # contacts and active sets switch during the squat: differences may grow, but stay tiny
    _compare(bhr6p, tmp_path, ["squat"], 40, scale=100.0)


def test_free_flyer_integration_matches_pinocchio(bhr6p):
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
        _kernels.integrate(q, v, 0.001, qj, out)
        np.testing.assert_allclose(out, expected, rtol=0.0, atol=1e-14)


def test_placements_follow_pinocchio(bhr6p):
    """The placements the kernels read are Pinocchio's, at every configuration."""
    sim = ContactSimulator(bhr6p)
    sim.reset()
    q_cmd = np.asarray(bhr6p.q_stand[7:], dtype=float) + 0.05
    for _ in range(3):
        sim.step(q_cmd)
    data = sim.model.createData()
    pin.forwardKinematics(sim.model, data, sim.q)
    for joint in range(sim.model.njoints):
        np.testing.assert_allclose(sim.kin.oR[joint], data.oMi[joint].rotation, atol=1e-14)
        np.testing.assert_allclose(sim.kin.op[joint], data.oMi[joint].translation, atol=1e-14)
    sim._update_active()  # every contact point from the placements
    points, _, _ = sim.contact_state()
    pin.updateFramePlacements(sim.model, data)
    for b, body in enumerate(bhr6p.contact_bodies):
        oMf = data.oMf[sim._body_fids[b]]
        expected = oMf.rotation @ np.asarray(body.points, dtype=float).reshape(-1, 3).T
        expected = expected.T + oMf.translation
        rows = sim.contact.body_index == b
        np.testing.assert_allclose(points[rows], expected, atol=1e-12, err_msg=body.name)


def test_runs_are_deterministic(bhr6p):
    """Same inputs, same machine: the same run."""
    runs = [trajectory(bhr6p, "scripted", 20) for _ in range(2)]
    for key in runs[0]:
        np.testing.assert_array_equal(runs[0][key], runs[1][key])


def test_observation_arrays_are_read_only_and_fresh(bhr6p):
    sim = ContactSimulator(bhr6p)
    cmd = np.asarray(bhr6p.q_stand[7:], dtype=float)
    first = sim.step(cmd)
    gt = sim.ground_truth()
    kept = (first.q_joints.copy(), first.ft["r_ft"].torque.copy(), gt.com.copy())
    for x in (first.q_joints, first.imu.orientation, first.ft["l_ft"].force, gt.q, gt.com):
        assert not x.flags.writeable
    for _ in range(5):
        sim.step(cmd + 0.05)
    np.testing.assert_array_equal(first.q_joints, kept[0])
    np.testing.assert_array_equal(first.ft["r_ft"].torque, kept[1])
    np.testing.assert_array_equal(gt.com, kept[2])


def test_hard_stops_velocity_limits_and_command_delay(bhr6p):
    """Arm joints commanded past their range at once: velocity limits, then hard stops."""
    names = list(bhr6p.joint_names)
    arm = [i for i, n in enumerate(names) if "shoulder" in n or "elbow" in n]
    cmd = np.asarray(bhr6p.q_stand[7:], dtype=float).copy()
    cmd[arm] = np.asarray(bhr6p.q_max)[arm] + 0.3
    sim = ContactSimulator(bhr6p, SimConfig(command_delay=2))
    sim.reset()
    q_prev = sim.q[7:]
    for k in range(150):
        obs = sim.step(cmd)
        if k < 2:  # the command delay: the reset posture is held meanwhile
            np.testing.assert_allclose(obs.q_joints[arm], q_prev[arm], atol=1e-6)
        # (a saturated joint is a torque source: the other arm joints' motion can carry it
        # a little past the rate its servo asks for)
        assert np.all(np.abs(obs.v_joints) <= 1.1 * np.asarray(bhr6p.v_max))
    q_arm = sim.q[7:][arm]
    assert np.all(q_arm <= np.asarray(bhr6p.q_max)[arm] + 1e-12)
    assert np.any(q_arm >= np.asarray(bhr6p.q_max)[arm] - 1e-9)  # at the stop


def test_period_kernel_equals_substep_by_substep(bhr6p):
    """One kernel call per period gives the run of the substep-by-substep path."""
    fast = ContactSimulator(bhr6p)
    slow = ContactSimulator(bhr6p)
    n, h = slow._n_sub, slow._h

    def one_by_one(i: int, refresh: bool) -> int:
        slow._substep(i * h, slow.t + i * h, i == n - 1, refresh and i == 0)
        return i + 1

    slow._compiled_substeps = one_by_one  # type: ignore[method-assign]
    fast.reset()
    slow.reset()
    rng = np.random.default_rng(5)
    q_cmd = np.asarray(bhr6p.q_stand[7:], dtype=float)
    for _ in range(40):
        q_cmd = q_cmd + rng.normal(0.0, 3e-3, q_cmd.shape)
        a, b = fast.step(q_cmd), slow.step(q_cmd)
        np.testing.assert_allclose(a.q_joints, b.q_joints, rtol=0.0, atol=1e-12)
        np.testing.assert_allclose(a.ft["l_ft"].force, b.ft["l_ft"].force, rtol=0.0, atol=1e-8)
        np.testing.assert_allclose(
            a.imu.linear_acceleration, b.imu.linear_acceleration, rtol=0.0, atol=1e-8
        )
    np.testing.assert_allclose(fast.q, slow.q, rtol=0.0, atol=1e-12)
    ga, gb = fast.ground_truth(), slow.ground_truth()
    np.testing.assert_allclose(ga.joint_torques, gb.joint_torques, rtol=0.0, atol=1e-8)
    assert ga.contact_forces["l_sole"][2] > 100.0  # standing: the contacts did work
