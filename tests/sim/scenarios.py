"""Short simulator runs shared by the kernel tests (compiled and interpreted alike).

``python -m tests.sim.scenarios OUT.npz NAME...`` runs the named scenarios and saves
their trajectories; the tests run it with ``NUMBA_DISABLE_JIT=1`` (the kernels as plain
Python) and compare with the compiled run in the test process.
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

from wbcomp.robot import load_robot
from wbcomp.sim import (
    BoxConfig,
    ContactConfig,
    ContactSimulator,
    HoistConfig,
    PushConfig,
    ServoConfig,
    SimConfig,
    TerrainConfig,
)


def _scripted(robot: Any, n: int, amplitude: float = 0.1) -> list[np.ndarray]:
    """Every joint on its own sine (a scripted whole-body motion)."""
    q = np.asarray(robot.q_stand[7:], dtype=float)
    phases = np.linspace(0.0, np.pi, q.size)
    return [q + amplitude * np.sin(2 * np.pi * 1.5 * 0.004 * k + phases) for k in range(n)]


def _squat(robot: Any) -> np.ndarray:
    """A deep squat commanded at once: knees and hips hit their torque limits."""
    q = np.asarray(robot.q_stand[7:], dtype=float).copy()
    names = list(robot.joint_names)
    for name, dq in (("knee_pitch", 1.6), ("hip_pitch", -0.8), ("ankle_pitch", -0.8)):
        for side in ("l_", "r_"):
            q[names.index(side + name)] += dq
    return q


def scenario(robot: Any, name: str, n: int) -> tuple[ContactSimulator, list[np.ndarray], Any]:
    """``(simulator, commands, q0)`` of a named scenario of ``n`` periods."""
    stand = [np.asarray(robot.q_stand[7:], dtype=float)] * n
    sole = robot.frame_position(robot.q_stand, "l_sole")
    if name == "stand":
        return ContactSimulator(robot), stand, None
    if name == "scripted":
        return ContactSimulator(robot), _scripted(robot, n), None
    if name == "ideal":
        sim = ContactSimulator(robot, SimConfig(servo=ServoConfig(model="ideal")))
        return sim, _scripted(robot, n), None
    if name == "viscous_cone":
        contact = ContactConfig(friction_model="viscous", project_cone=True)
        return ContactSimulator(robot, SimConfig(contact=contact)), _scripted(robot, n), None
    if name == "box_edge":  # a 1 cm box whose back edge runs under the middle of the left sole
        box = BoxConfig(center=(sole[0] + 0.2, sole[1]), size=(0.4, 0.25), height=0.01)
        sim = ContactSimulator(robot, terrain=TerrainConfig(boxes=(box,)))
        return sim, _scripted(robot, n, 0.05), None
    if name == "push_hoist":
        actions = (
            PushConfig(name="push", frame="torso", force=(120.0, 40.0, 0.0), start=0.02),
            HoistConfig(name="hoist", frame="torso", keyframes=((0.0, 0.0), (0.4, -0.02))),
        )
        return ContactSimulator(robot, actions=actions), stand, None
    if name == "squat":
        return ContactSimulator(robot), [_squat(robot)] * n, None
    if name == "drop_cone":  # dropped from 3 cm: impact forces leave the cone unprojected
        q0 = np.array(robot.q_stand, dtype=float)
        q0[2] += 0.03
        sim = ContactSimulator(robot, SimConfig(contact=ContactConfig(project_cone=True)))
        return sim, stand, q0
    raise KeyError(name)


def trajectory(robot: Any, name: str, n: int) -> dict[str, np.ndarray]:
    """State, forces, readings and torques of every period of a scenario."""
    sim, commands, q0 = scenario(robot, name, n)
    sim.reset(q0)
    rows: dict[str, list[np.ndarray]] = {k: [] for k in ("q", "v", "f", "obs", "tau", "gt")}
    for cmd in commands:
        obs = sim.step(cmd)
        gt = sim.ground_truth()
        rows["q"].append(sim.q)
        rows["v"].append(sim.v)
        rows["f"].append(sim.contact_state()[1].ravel())
        ft = [getattr(obs.ft[s], p) for s in ("l_ft", "r_ft") for p in ("force", "torque")]
        imu = (obs.imu.orientation.ravel(), obs.imu.angular_velocity, obs.imu.linear_acceleration)
        rows["obs"].append(np.concatenate(ft + list(imu)))
        rows["tau"].append(gt.joint_torques.copy())
        rows["gt"].append(np.concatenate((gt.com, gt.momentum, gt.base_linear_velocity)))
    rows["saturated"] = [sim.saturated]
    return {k: np.array(v) for k, v in rows.items()}


if __name__ == "__main__":
    out, n_periods, *names = sys.argv[1:]
    bhr6p = load_robot("bhr6p")
    runs = {
        f"{name}/{k}": x
        for name in names
        for k, x in trajectory(bhr6p, name, int(n_periods)).items()
    }
    np.savez(out, **runs)
