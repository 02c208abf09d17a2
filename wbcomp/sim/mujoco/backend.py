"""The MuJoCo plant: the robot of :func:`~wbcomp.sim.mujoco.model.mjcf_from_robot` as a Backend.

:class:`MujocoBackend` has the constructor and the members of the built-in
:class:`~wbcomp.sim.ContactSimulator` that the runner, the metrics, the viewers, the
safety layer and the fault campaign use, so a task runs on it unchanged
(``sim.backend: mujoco``). What it shares with the built-in simulator: the control period
``sim.dt``, the command line (the straight line from the previous command to the new one
over the period), the servo configuration ``sim.servo``, the command delay, the contact
points, the terrain, the pushes and hoists (:class:`~wbcomp.sim.actions.Action`), the
sensor and fault model (:class:`~wbcomp.sim.sensors.SensorModel`) and the sensors'
frames and conventions. What differs is the physics: MuJoCo's soft constrained contacts
on plates and spheres (``sim.mujoco``, :mod:`~wbcomp.sim.mujoco.geoms`) and torque-source servos.

**Servos**: :class:`~wbcomp.sim.mujoco.servo.TrackingServo`, the built-in's servo law
(``sim.servo``) as a torque-limited velocity loop on each joint.

**Sensors** (once per control period, from the state at its end; contact forces are those
of the last MuJoCo step, like the built-in's last substep): encoders ``qpos``/``qvel``;
each F/T sensor reads the wrench of its sole's contacts (each at its own position)
transported to the sensor frame and expressed in it (the foot treated as massless, the
built-in's convention); the IMU reads ``R_world_imu``, the angular velocity in the IMU
frame and the specific force ``R_imuᵀ (a − g)`` with ``a`` the IMU point's acceleration
averaged over the period. The frames are evaluated on the Pinocchio model at MuJoCo's
state, so both plants use the same frame definitions. The readings go through the same
sensor model.

**Ground truth**: per-body contact forces (the period's mean over its MuJoCo steps, as the
built-in's period means) and centres of pressure (last step) from MuJoCo's
contacts, penetration from the contact distances, the joint torques are the actuator
forces of the last step.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from ...exceptions import ConfigError, ParameterError, SimulationError
from ...interfaces import Backend, GroundTruth, Observation, frozen_array
from ..actions import Action, ActionConfig, make_action
from ..plant_state import PlantState
from ..plates import sole_corners, sole_penetrations
from ..sensors import SensorModel, SensorsConfig
from ..simulator import FT_BODIES, SimConfig, resolve_frame
from ..terrain import Terrain, TerrainConfig
from .config import MujocoConfig
from .contacts import ContactReading, read_contacts
from .geoms import contact_geoms
from .model import mjcf_from_robot, velocity_gains
from .servo import TrackingServo

__all__ = ["MujocoBackend", "import_mujoco"]

_LOCAL = pin.ReferenceFrame.LOCAL


def import_mujoco() -> Any:
    """The ``mujoco`` module.

    Raises:
        ConfigError: MuJoCo is not installed (``pip install "wbcomp[mujoco]"``).
    """
    try:
        import mujoco
    except ImportError as exc:
        raise ConfigError(
            "sim.backend", f"mujoco needs the 'mujoco' extra (pip install 'wbcomp[mujoco]'): {exc}"
        ) from exc
    return mujoco


def _pin_state(qpos: np.ndarray, qvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo ``(qpos, qvel)`` -> Pinocchio ``(q, v)`` (quaternion wxyz -> xyzw, v local)."""
    q = np.array(qpos, dtype=float)
    q[3:6], q[6] = qpos[4:7], qpos[3]
    v = np.array(qvel, dtype=float)
    rot = pin.Quaternion(qpos[3], qpos[4], qpos[5], qpos[6]).toRotationMatrix()
    v[:3] = rot.T @ qvel[:3]
    return q, v


def _mujoco_state(q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pinocchio ``(q, v)`` -> MuJoCo ``(qpos, qvel)`` (free joint: world linear velocity)."""
    qpos = np.array(q, dtype=float)
    qpos[3], qpos[4:7] = q[6], q[3:6]
    qvel = np.array(v, dtype=float)
    rot = pin.Quaternion(q[6], q[3], q[4], q[5]).toRotationMatrix()
    qvel[:3] = rot @ v[:3]
    return qpos, qvel


class MujocoBackend(PlantState, Backend):
    """The robot simulated by MuJoCo (see the module docstring).

    Args:
        robot: The robot (``wbcomp.Robot``).
        config: Simulator settings; ``config.mujoco`` holds MuJoCo's options.
        terrain: Terrain description or object (default: flat ground at z = 0).
        actions: Pushes and hoists (configs or :class:`~wbcomp.sim.actions.Action`).
        sensors: Sensor faults (default: perfect sensors).
        seed: Seed of the sensor noise streams.

    Attributes:
        robot: The robot.
        config: Simulator settings.
        dt: [s] control period.
        terrain: The terrain.
        actions: The external actions.
        sensors: The sensor model.
        mj_model: The ``mujoco.MjModel``.
        mj_data: The ``mujoco.MjData``.

    Raises:
        ConfigError: MuJoCo missing, or a timestep that does not divide ``sim.dt``.
    """

    def __init__(
        self,
        robot: Any,
        config: SimConfig | None = None,
        terrain: TerrainConfig | Terrain | None = None,
        actions: Sequence[ActionConfig | Action] = (),
        sensors: SensorsConfig | None = None,
        seed: int = 0,
    ) -> None:
        mj = import_mujoco()
        self._mj = mj
        self.robot = robot
        self.config = cfg = config if config is not None else SimConfig()
        self.dt = cfg.dt
        n_sub = cfg.dt / cfg.mujoco.timestep
        if abs(n_sub - round(n_sub)) > 1e-6 * n_sub:
            raise ConfigError("sim.mujoco.timestep", f"must divide dt = {cfg.dt:g} s")
        self._n_sub = round(n_sub)
        self.seed = int(seed)
        self.terrain = terrain if isinstance(terrain, Terrain) else Terrain(terrain)
        xml = mjcf_from_robot(robot, cfg.mujoco, cfg.servo, self.terrain.config, cfg.gravity)
        self.mj_model = mj.MjModel.from_xml_string(xml)
        self.mj_data = mj.MjData(self.mj_model)
        self.model = pin.Model(robot.model)
        self.data = self.model.createData()
        self.nq, self.nv, self.nj = self.model.nq, self.model.nv, self.model.nv - 6
        self.mass = float(pin.computeTotalMass(self.model))
        self._g = np.array([0.0, 0.0, -cfg.gravity])
        rate = None
        if cfg.mujoco.servo_tracking == "stiff":
            rate = cfg.mujoco.servo_stiffness / velocity_gains(robot, cfg.servo, cfg.mujoco)
        self.servo = TrackingServo(
            cfg.servo, robot.q_min, robot.q_max, robot.v_max, robot.tau_max, rate
        )
        self._setup_contacts(robot, cfg.mujoco)
        self._setup_actions(robot, actions)
        frames = robot.frames.as_dict()
        self._roles = tuple(frames)
        self._role_fids = [self._frame_id(frames[r]) for r in self._roles]
        self._imu_fid = self._frame_id(frames["imu"])
        self._torso_fid = self._frame_id(frames["torso"])
        self._ft_fids = {s: self._frame_id(frames[s]) for s in FT_BODIES}
        self._ft_body = {}
        for sensor, body in FT_BODIES.items():
            if body not in self._body_names:
                raise ParameterError("robot.contact_bodies", self._body_names, f"needs {body!r}")
            self._ft_body[sensor] = self._body_names.index(body)
        self._sensor_config = sensors
        self.sensors = SensorModel(sensors, cfg.dt, self.nj, self.seed)
        self.reset()
        self._reset_done = False

    # ------------------------------------------------------------------ set-up
    def _frame_id(self, name: str) -> int:
        return int(self.model.getFrameId(resolve_frame(self.robot, name)))

    def _setup_contacts(self, robot: Any, config: MujocoConfig) -> None:
        mj, m = self._mj, self.mj_model
        bodies = tuple(robot.contact_bodies)
        self._body_names = tuple(b.name for b in bodies)
        self._sole_corners = sole_corners(robot)
        frames = robot.frames.as_dict()
        self._sole_fids = {r: self._frame_id(frames[r]) for r in ("l_sole", "r_sole")}
        geoms = contact_geoms(robot, config)
        slot_of_geom = np.full(m.ngeom, -1, dtype=int)
        for slot, g in enumerate(geoms):
            slot_of_geom[mj.mj_name2id(m, mj.mjtObj.mjOBJ_GEOM, g.name)] = slot
        self._slot_of_geom = slot_of_geom
        self._offsets = np.array([g.offset for g in geoms])
        self._body_of_geom = np.array([g.body for g in geoms])
        self._sum_by_body = np.zeros((len(geoms), len(bodies)))
        self._sum_by_body[np.arange(len(geoms)), self._body_of_geom] = 1.0
        # the MuJoCo body that carries each contact body's geoms (one each, distinct)
        owner: dict[int, set[int]] = {}
        for g, b in zip(geoms, self._body_of_geom, strict=True):
            owner.setdefault(int(b), set()).add(
                int(m.geom_bodyid[mj.mj_name2id(m, mj.mjtObj.mjOBJ_GEOM, g.name)])
            )
        ids = [owner[b].pop() if len(owner.get(b, ())) == 1 else -1 for b in range(len(bodies))]
        if -1 in ids or len(set(ids)) != len(ids):
            raise ParameterError(
                "robot.contact_bodies", self._body_names, "need one MuJoCo body each"
            )
        self._mj_body_of_contact = np.array(ids, dtype=int)
        self._point_fids = [self._frame_id(b.frame) for b in bodies]
        self._body_points = [np.asarray(b.points, dtype=float).reshape(-1, 3) for b in bodies]
        self._body_of_point = np.concatenate(
            [np.full(len(p), b) for b, p in enumerate(self._body_points)]
        )

    def _setup_actions(self, robot: Any, actions: Sequence[ActionConfig | Action]) -> None:
        mj, m = self._mj, self.mj_model
        self.actions: tuple[Action, ...] = tuple(
            a if isinstance(a, Action) else make_action(a, resolve_frame(robot, a.frame))
            for a in actions
        )
        names = [a.name for a in self.actions]
        if len(set(names)) != len(names):
            raise ParameterError("actions", names, "action names must be unique")
        self._action_hooks = []  # (body id, R_body_frame, point in body frame)
        for a in self.actions:
            frame = robot.model.frames[self._frame_id(a.frame)]
            bid = mj.mj_name2id(m, mj.mjtObj.mjOBJ_BODY, robot.model.names[frame.parentJoint])
            placement = frame.placement
            point = placement.rotation @ a.offset + placement.translation
            self._action_hooks.append((int(bid), placement.rotation.copy(), point))

    # ------------------------------------------------------------------ Backend API
    def reset(self, q: np.ndarray | None = None, v: np.ndarray | None = None) -> Observation:
        """Put the robot in configuration ``q`` (default ``robot.q_stand``) at t = 0.

        Args:
            q: (nq,) configuration ``[xyz, quat(x, y, z, w), joints]``.
            v: (nv,) velocity (base twist in the base frame, joint rates); default rest.

        Returns:
            The observation at t = 0.
        """
        q = np.array(self.robot.q_stand if q is None else q, dtype=float)
        if q.shape != (self.nq,) or not np.all(np.isfinite(q)):
            raise ParameterError("q", q, f"must be a finite array of shape ({self.nq},)")
        norm = float(np.linalg.norm(q[3:7]))
        if not norm > 0:
            raise ParameterError("q", q, "base quaternion q[3:7] must be non-zero")
        q[3:7] /= norm
        v = np.zeros(self.nv) if v is None else np.array(v, dtype=float)
        if v.shape != (self.nv,) or not np.all(np.isfinite(v)):
            raise ParameterError("v", v, f"must be a finite array of shape ({self.nv},)")
        mj, m, d = self._mj, self.mj_model, self.mj_data
        mj.mj_resetData(m, d)
        d.qpos[:], d.qvel[:] = _mujoco_state(q, v)
        d.ctrl[:] = 0.0
        self.servo.reset(q[7:], v[6:])
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        for action in self.actions:
            oMf = self.data.oMf[self._frame_id(action.frame)]
            action.reset(oMf.translation + oMf.rotation @ action.offset, oMf.rotation)
        self._action_force = {a.name: np.zeros(3) for a in self.actions}
        mj.mj_forward(m, d)
        self._k = 0
        self._reset_done = True
        self._saturated = np.zeros(self.nj, dtype=bool)
        self._cmd = q[7:].copy()
        self._cmd_queue: deque[np.ndarray] = deque(
            [q[7:].copy() for _ in range(self.config.command_delay)]
        )
        self._bad_qacc = self._warnings()
        self._period_forces: np.ndarray | None = None  # (n_bodies, 3) [N] period means
        self.sensors = SensorModel(self._sensor_config, self.dt, self.nj, self.seed)
        self._imu_velocity_prev: np.ndarray | None = None
        return self._observe()

    def step(self, q_cmd: np.ndarray) -> Observation:
        """Apply joint position command ``q_cmd`` (n_joints,) [rad] for one period.

        Raises:
            SimulationError: Command of the wrong shape or not finite, or the
                simulation diverged (non-finite state, base speed above
                ``sim.max_speed``, or MuJoCo's bad-acceleration warning).
        """
        if not self._reset_done:
            self.reset()
        cmd = self._take_command(q_cmd)
        mj, m, d = self._mj, self.mj_model, self.mj_data
        prev = self._cmd
        slope = (cmd - prev) / self.dt
        h = float(m.opt.timestep)
        t0 = self._k * self.dt
        servo = self.servo
        impulse = np.zeros((len(self._body_names), 3))
        bodies = self._mj_body_of_contact
        for i in range(self._n_sub):
            mj.mj_step1(m, d)
            r_next = cmd if i == self._n_sub - 1 else prev + ((i + 1) * h) * slope
            d.ctrl[:] = servo.demand(d.qpos[7:], prev + (i * h) * slope, r_next, slope, h)
            if self.actions:
                self._apply_actions(t0 + (i + 0.5) * h)
            mj.mj_step2(m, d)
            self._saturated |= servo.saturated(d.actuator_force)
            # the terrain's force on each contact body in this step: its external force
            # less the pushes (MuJoCo's cfrc_ext, linear part, world frame)
            mj.mj_rnePostConstraint(m, d)
            impulse += d.cfrc_ext[bodies, 3:] - d.xfrc_applied[bodies, :3]
        self._period_forces = impulse / self._n_sub
        self._cmd = cmd
        self._k += 1
        self._check_state()
        return self._observe()

    def _take_command(self, q_cmd: np.ndarray) -> np.ndarray:
        """The validated command of this period (after the configured command delay)."""
        cmd = np.array(q_cmd, dtype=float)
        if cmd.shape != (self.nj,):
            raise SimulationError(f"q_cmd must have shape ({self.nj},), got {cmd.shape}")
        if not np.all(np.isfinite(cmd)):
            bad = [self.robot.joint_names[i] for i in np.flatnonzero(~np.isfinite(cmd))]
            raise SimulationError(f"q_cmd is not finite at t={self.t:.4f} s for {bad}")
        if self.config.command_delay:
            self._cmd_queue.append(cmd)
            cmd = self._cmd_queue.popleft()
        return cmd

    def _apply_actions(self, t: float) -> None:
        """``xfrc_applied`` of every push and hoist at time ``t`` (state of ``mj_step1``)."""
        mj, m, d = self._mj, self.mj_model, self.mj_data
        d.xfrc_applied[:] = 0.0
        vel = np.zeros(6)
        for action, (bid, rot_local, point) in zip(self.actions, self._action_hooks, strict=True):
            rot_body = d.xmat[bid].reshape(3, 3)
            arm = rot_body @ point
            position = d.xpos[bid] + arm
            mj.mj_objectVelocity(m, d, mj.mjtObj.mjOBJ_XBODY, bid, vel, 0)
            omega = vel[:3].copy()
            velocity = vel[3:] + np.cross(omega, arm)
            force, torque = action.wrench(t, position, rot_body @ rot_local, velocity, omega)
            self._action_force[action.name] = np.array(force, dtype=float)
            d.xfrc_applied[bid, :3] += force
            d.xfrc_applied[bid, 3:] += torque + np.cross(position - d.xipos[bid], force)

    def _warnings(self) -> int:
        return int(self.mj_data.warning[self._mj.mjtWarning.mjWARN_BADQACC].number)

    def _check_state(self) -> None:
        d = self.mj_data
        if self._warnings() > self._bad_qacc or not (
            np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))
        ):
            raise SimulationError(f"simulation diverged (MuJoCo: bad state) at t={self.t:.4f} s")
        speed = float(np.linalg.norm(d.qvel[:3]))
        if speed > self.config.max_speed:
            raise SimulationError(
                f"simulation diverged at t={self.t:.4f} s: base speed {speed:.1f} m/s "
                f"> max_speed {self.config.max_speed:g}"
            )

    # ------------------------------------------------------------------ sensors
    def _kinematics(self) -> None:
        """Pinocchio kinematics and MuJoCo's contacts at the current state."""
        d = self.mj_data
        self._q, self._v = _pin_state(d.qpos, d.qvel)
        pin.forwardKinematics(self.model, self.data, self._q, self._v)
        pin.updateFramePlacements(self.model, self.data)
        self._contacts: ContactReading = read_contacts(
            self._mj, self.mj_model, d, self._slot_of_geom, self._offsets, self.terrain
        )

    def _ft_wrenches(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Contact wrench of each sole at its F/T sensor, in the sensor frame."""
        c = self._contacts
        body_of_contact = self._body_of_geom[c.contact_geom]
        out = {}
        for sensor, b in self._ft_body.items():
            sel = body_of_contact == b
            oMs = self.data.oMf[self._ft_fids[sensor]]
            arm = c.contact_pos[sel] - oMs.translation
            force = c.contact_force[sel].sum(axis=0)
            torque = np.cross(arm, c.contact_force[sel]).sum(axis=0)
            torque = torque + c.contact_torque[sel].sum(axis=0)
            rot_t = oMs.rotation.T
            out[sensor] = (rot_t @ force, rot_t @ torque)
        return out

    def _imu(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(R_world_imu, angular velocity in the IMU frame, specific force)``."""
        rot = self.data.oMf[self._imu_fid].rotation.copy()
        twist = pin.getFrameVelocity(self.model, self.data, self._imu_fid, _LOCAL)
        vel = rot @ twist.linear
        prev = self._imu_velocity_prev
        acc = np.zeros(3) if prev is None else (vel - prev) / self.dt
        self._imu_velocity_prev = vel
        return rot, twist.angular.copy(), rot.T @ (acc - self._g)

    def _observe(self) -> Observation:
        self._kinematics()
        t = self.t
        ft = self._ft_wrenches()
        rot, gyro, specific = self._imu()
        return self.sensors.observe(t, self._q[7:], self._v[6:], ft, rot, gyro, specific)

    # ------------------------------------------------------------------ ground truth
    def contact_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-point contact data of the last MuJoCo step.

        Each contact's force is binned to the nearest point of its body (with spheres,
        the sphere's own point; with plates the per-body sums are exact and the split
        among the points is a binning). A point's depth is that of its deepest binned
        contact, else minus its clearance above the terrain.

        Returns:
            ``(points (n, 3) [m], forces (n, 3) [N], depth (n,) [m])`` in world frame,
            points stacked body after body (the order of ``robot.contact_bodies``).
        """
        c = self._contacts
        points = np.concatenate(
            [
                p @ self.data.oMf[f].rotation.T + self.data.oMf[f].translation
                for f, p in zip(self._point_fids, self._body_points, strict=True)
            ]
        )
        forces = np.zeros_like(points)
        depth = np.minimum(self.terrain.penetration(points)[0], 0.0)
        if c.contact_geom.size:
            body = self._body_of_geom[c.contact_geom]
            gap = np.linalg.norm(c.contact_pos[:, None, :] - points[None, :, :], axis=2)
            gap[body[:, None] != self._body_of_point[None, :]] = np.inf
            nearest = gap.argmin(axis=1)
            np.add.at(forces, nearest, c.contact_force)
            depth[np.unique(nearest)] = -np.inf
            np.maximum.at(depth, nearest, c.contact_depth)
        return points, forces, depth

    def ground_truth(self) -> GroundTruth:
        """The true state at the time of the last observation.

        ``contact_forces`` are the period's mean contact force per body (the mean over its
        MuJoCo steps), as on the built-in simulator; the CoPs and penetrations are those of
        the last step.
        """
        model, data, q, v = self.model, self.data, self._q, self._v
        c = self._contacts
        sel = self._sum_by_body
        forces = sel.T @ c.forces if self._period_forces is None else self._period_forces
        normal = c.normal_forces @ sel
        weighted = (c.contact_points * c.normal_forces[:, None]).T @ sel
        cops = np.where(normal > 0.0, weighted / np.maximum(normal, 1e-300), np.nan).T
        poses = {
            r: (data.oMf[f].rotation, data.oMf[f].translation) for r, f in self._sole_fids.items()
        }
        plates = sole_penetrations(self.terrain, self._sole_corners, poses)
        depth_body = [
            max(float(c.depth[self._body_of_geom == b].max()), 0.0, plates.get(name, 0.0))
            for b, name in enumerate(self._body_names)
        ]
        pin.computeCentroidalMomentum(model, data, q, v)
        momentum = np.concatenate((data.hg.linear, data.hg.angular))
        rot = data.oMi[1].rotation.copy()
        names = self._body_names
        return GroundTruth(
            t=self.t,
            q=frozen_array(q),
            v=frozen_array(v),
            base_position=frozen_array(q[:3]),
            base_orientation=frozen_array(rot),
            base_linear_velocity=frozen_array(self.mj_data.qvel[:3]),
            base_angular_velocity=frozen_array(rot @ v[3:6]),
            com=frozen_array(data.com[0]),
            com_velocity=frozen_array(momentum[:3] / self.mass),
            momentum=frozen_array(momentum),
            torso_orientation=frozen_array(data.oMf[self._torso_fid].rotation),
            contact_forces=dict(zip(names, frozen_array(forces), strict=True)),
            contact_cops=dict(zip(names, frozen_array(cops), strict=True)),
            penetration=max(depth_body),
            penetration_by_body=dict(zip(names, depth_body, strict=True)),
            joint_torques=frozen_array(self.mj_data.actuator_force),
            frames={
                r: frozen_array(data.oMf[f].translation)
                for r, f in zip(self._roles, self._role_fids, strict=True)
            },
            action_forces={k: frozen_array(f) for k, f in self._action_force.items()},
        )
