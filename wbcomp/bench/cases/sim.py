"""Simulator cases: one control period of the built-in simulator, and of MuJoCo on the same model.

Walking (``sim.period`` / ``sim.mujoco``, the ratio ``sim.vs_mujoco``): the joint
commands of the recorded closed-loop ``walk_flat`` run are replayed open loop, from the
recorded initial state; the built-in simulator replays the recorded walk exactly (checked). MuJoCo,
on the model of :func:`~wbcomp.sim.mujoco.mjcf_from_robot`, is put (untimed)
into the built-in's recorded state of each tick and then steps one period with that tick's
command (held over the period): an open-loop replay would drift away from the walk and
fall (its servos are torque sources, not kinematic), and the contact situation — which points
touch, single or double support — would no longer be that of walking. Started from the
same states, both engines see the same contacts; the reports give the mean number of
touching points to check it. Standing (``sim.stand`` /
``sim.mujoco_stand``): both hold ``robot.q_stand`` on flat ground, both soles in contact.

Same in both: 27 DoF (free base + 21 joints), the same contact points (every point of
``robot.contact_bodies``, 43 on BHR-6P), the same substep (``sim.substep``, MuJoCo's
timestep) and simulated time per call (one control period, ``sim.dt``). Different: the built-in
simulator is a penalty-contact model with kinematic servos and anchor friction in numba
kernels around Pinocchio; MuJoCo solves soft constrained contacts (elliptic friction cones)
with torque-source servos in C (the rate demand of the MuJoCo backend's servo law,
computed at the start of the call and held over it). A built-in call includes the sensor
model and the observation it returns; MuJoCo's is ``mj_step`` only (the whole MuJoCo
backend with its sensors is timed end to end: ``e2e.walk_uneven_mujoco``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..context import BenchContext
from ..recording import make_simulator
from ..registry import BenchCase, Unavailable, Workload, register_case


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError as exc:
        raise Unavailable(f"needs the 'mujoco' extra: {exc}") from exc
    return mujoco


class _MujocoRobot:
    """MuJoCo model and data of the robot, with wbcomp's state conventions."""

    def __init__(self, robot: Any, sim_config: Any) -> None:
        from ...sim.mujoco import MujocoConfig, mjcf_from_robot

        mj = _mujoco()
        self.mj = mj
        servo = sim_config.servo
        mujoco_config = MujocoConfig(timestep=sim_config.substep)
        xml = mjcf_from_robot(robot, mujoco_config, servo, gravity=sim_config.gravity)
        self.model = mj.MjModel.from_xml_string(xml)
        self.data = mj.MjData(self.model)
        self.n_sub = int(sim_config.n_substeps)
        self.n_contact_geoms = sum(len(b.points) for b in robot.contact_bodies)
        self.integrator = mujoco_config.integrator
        self.rate_gain = np.pi * servo.bandwidth / servo.damping_ratio  # ω / (2ζ) [1/s]

    def hold(self, q_joints: np.ndarray) -> None:
        """``ctrl``: the servo's rate demand towards ``q_joints`` from the current state."""
        self.data.ctrl[:] = self.rate_gain * (q_joints - self.data.qpos[7:])

    def reset(self, q: np.ndarray, v: np.ndarray) -> None:
        """Reset, then :meth:`set_state` and ``ctrl = q[7:]``, and ``mj_forward``."""
        mj, d = self.mj, self.data
        mj.mj_resetData(self.model, d)
        self.set_state(q, v)
        self.hold(q[7:])
        mj.mj_forward(self.model, d)

    def set_state(self, q: np.ndarray, v: np.ndarray) -> None:
        """Pinocchio state -> MuJoCo (quaternion xyzw -> wxyz, base velocity to world)."""
        import pinocchio as pin

        d = self.data
        d.qpos[:3] = q[:3]
        d.qpos[3] = q[6]
        d.qpos[4:7] = q[3:6]
        d.qpos[7:] = q[7:]
        rot = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
        d.qvel[:3] = rot @ v[:3]
        d.qvel[3:6] = v[3:6]
        d.qvel[6:] = v[6:]

    def info(self) -> dict[str, Any]:
        m = self.model
        return {
            "engine": f"mujoco {self.mj.__version__}",
            "nv": int(m.nv),
            "contact_geoms": self.n_contact_geoms,
            "timestep_s": float(m.opt.timestep),
            "substeps_per_call": self.n_sub,
            "integrator": self.integrator,
        }


def _contacts_summary(counts: np.ndarray, base_z: np.ndarray | None = None) -> dict[str, Any]:
    out: dict[str, Any] = {
        "contacts_mean": round(float(counts.mean()), 2),
        "contacts_min": int(counts.min()),
        "contacts_max": int(counts.max()),
    }
    if base_z is not None:
        out["base_height_min_m"] = round(float(base_z.min()), 4)
    return out


def _walk_warning(rec: Any) -> dict[str, str]:
    if not rec.fallen:
        return {}
    t = rec.metrics.get("fall_time_s")
    return {"warning": f"the recorded {rec.task.name} run fell (t={t} s): not a walk"}


def _sim_walk(ctx: BenchContext, n: int) -> Workload:
    rec = ctx.walk
    sim = make_simulator(rec, ctx.robot)
    out: list[tuple[int, Any]] = []

    def before(i: int) -> None:
        if i > 0 and i % rec.n_ticks == 0:
            sim.reset(rec.q0, rec.v0)

    def call(i: int) -> None:
        k = i % rec.n_ticks
        out.append((k, sim.step(rec.commands[k])))

    def summary() -> dict[str, Any]:
        last = rec.n_ticks - 1
        err = max(
            (
                float(np.abs(o.q_joints - rec.observations[k + 1].q_joints).max())
                for k, o in out
                if k < last
            ),
            default=0.0,
        )
        ticks = np.array([k for k, _ in out])
        counts = rec.contacts[np.minimum(ticks + 1, last)]
        return {"replay_max_joint_difference_rad": err, **_contacts_summary(counts)}

    cfg = rec.task.config.sim
    return Workload(
        call,
        sim_time=cfg.dt,
        info={
            "engine": "wbcomp ContactSimulator",
            "task": rec.task.name,
            "nv": int(ctx.robot.nv),
            "contact_points": sum(len(b.points) for b in ctx.robot.contact_bodies),
            "substep_s": cfg.substep,
            "substeps_per_call": cfg.n_substeps,
            "servo": cfg.servo.model,
            **_walk_warning(rec),
        },
        before=before,
        summary=summary,
    )


def _mujoco_walk(ctx: BenchContext, n: int) -> Workload:
    _mujoco()
    rec = ctx.walk
    mjr = _MujocoRobot(ctx.robot, rec.task.config.sim)
    m, d, step, n_sub = mjr.model, mjr.data, mjr.mj.mj_step, mjr.n_sub
    mjr.reset(rec.q[0], rec.v[0])
    counts = np.zeros(n, dtype=np.int64)

    def before(i: int) -> None:
        k = i % rec.n_ticks
        mjr.set_state(rec.q[k], rec.v[k])

    def call(i: int) -> None:
        mjr.hold(rec.commands[i % rec.n_ticks])
        step(m, d, n_sub)
        counts[i] = d.ncon

    return Workload(
        call,
        sim_time=rec.dt,
        info={
            **mjr.info(),
            "task": rec.task.name,
            "states": "built-in's, every tick of the recorded walk (set untimed before each call)",
            **_walk_warning(rec),
        },
        before=before,
        summary=lambda: _contacts_summary(counts),
    )


def _sim_stand(ctx: BenchContext, n: int) -> Workload:
    from ...sim import ContactSimulator, SimConfig

    robot = ctx.robot
    sim = ContactSimulator(robot, SimConfig())
    sim.reset(robot.q_stand)
    cmd = np.array(robot.q_stand[7:], dtype=float)

    def call(i: int) -> None:
        sim.step(cmd)

    def summary() -> dict[str, Any]:
        depth = sim.contact_state()[2]
        return {"contacts_at_end": int(np.count_nonzero(depth > 0.0))}

    return Workload(
        call,
        sim_time=sim.dt,
        info={
            "engine": "wbcomp ContactSimulator",
            "nv": int(robot.nv),
            "contact_points": sum(len(b.points) for b in robot.contact_bodies),
            "substeps_per_call": sim.config.n_substeps,
        },
        summary=summary,
    )


def _mujoco_stand(ctx: BenchContext, n: int) -> Workload:
    from ...sim import SimConfig

    _mujoco()
    robot = ctx.robot
    mjr = _MujocoRobot(robot, SimConfig())
    q = np.array(robot.q_stand, dtype=float)
    mjr.reset(q, np.zeros(robot.nv))
    m, d, step, n_sub = mjr.model, mjr.data, mjr.mj.mj_step, mjr.n_sub
    counts = np.zeros(n, dtype=np.int64)
    base_z = np.zeros(n)

    def call(i: int) -> None:
        mjr.hold(q[7:])
        step(m, d, n_sub)
        counts[i] = d.ncon
        base_z[i] = d.qpos[2]

    return Workload(
        call,
        sim_time=SimConfig().dt,
        info=mjr.info(),
        summary=lambda: _contacts_summary(counts, base_z),
    )


register_case(
    BenchCase(
        "sim.period",
        "built-in simulator, one 4 ms period (all substeps), replaying the walk",
        _sim_walk,
        repeat=1000,
        warmup=100,
    )
)
register_case(
    BenchCase(
        "sim.mujoco",
        "MuJoCo, same model and commands, same simulated time",
        _mujoco_walk,
        repeat=1000,
        warmup=100,
    )
)
register_case(BenchCase("sim.stand", "built-in, one period, standing", _sim_stand, 1000, 100))
register_case(
    BenchCase("sim.mujoco_stand", "MuJoCo, one period, standing", _mujoco_stand, 1000, 100)
)
