"""The built-in penalty-contact simulator of a position-controlled humanoid, on Pinocchio.

Physics (one substep of length ``h = config.substep`` <= 1 ms, 0.5 ms by default):

* **Joints** follow the position commands through the servo model
  (:mod:`wbcomp.sim.servo`): the commanded trajectory is the straight line from the
  previous command to the new one over the control period.
* **Floating base**: its motion follows from the centroidal momentum
  ``h_G = A_G(q) v`` (linear momentum and angular momentum about the CoM), which is the
  simulator's state. Newton–Euler for the whole robot, ``ḣ_G = Σ W_ext + m g``, is
  integrated exactly as written, and the base velocity is recovered at each new
  configuration from ``A_Gb(q) v_b = h_G − A_Gj(q) v_j`` (``A_Gb`` is the 6×6 locked
  inertia, always invertible). These are exactly the base rows of
  ``M(q) v̇ + h(q, v) = Sᵀτ + Σ J_cᵀ f_c + J_extᵀ w_ext``: momentum changes only by
  gravity and by contact and external forces — in free flight the angular momentum about
  the CoM is constant to machine precision whatever the joints do.
* **Joint torques** are the joint rows of the same equation (inverse dynamics of the
  simulated motion, reported for the last substep of each period). With the
  second-order servo, a joint whose torque would exceed ``robot.tau_max`` becomes
  torque-driven at its limit: the base and the saturated joints are solved together
  (joint rows of the equations of motion, base rows in the Newton–Euler form the
  momentum integrates, contacts implicit; an active set: joints whose torque exceeds the
  limit enter, joints that would accelerate past the servo's demand leave, until
  consistent, with a documented grow-only fallback after ``ACTIVE_SET_ITERATIONS``), so
  an overloaded joint yields; the momentum is still integrated by Newton–Euler and the
  torques of the solve are the ones applied and reported, within the limits. Torques are
  checked every substep while some joint is above ``TORQUE_WATCH`` (80 %) of its limit
  at the end of a period, at the first substep of a period (where a new command line can
  jump the servo's demand) and at the last one (the reported torques), and while the
  contact force exceeds 1.5 m·g (an impact).
* **Contacts**: penalty springs and dampers on all contact points at once
  (:mod:`wbcomp.sim.contact`) against the terrain (:mod:`wbcomp.sim.terrain`), plus the
  scripted pushes and hoists (:mod:`wbcomp.sim.actions`, evaluated mid-substep).
* **Integration**: semi-implicit (symplectic) Euler — momentum and joint velocities
  first, then positions with the new velocities. The contact damping, the friction
  stick springs and the normal stiffness are treated linearly implicitly for the
  floating base: with ``K = Σ_i G_i C_i G_iᵀ`` (``G_i = [I; [p_i − c]×]``, ``C_i`` the
  point's velocity gain including ``h·``stiffness), the base step solves
  ``(Λ + h K) Δν = h W − A_Gj Δv_j`` for the change ``Δν`` of the locked twist at the CoM
  (``Λ = diag(m I, I_G)``) and corrects every point force by ``−C_i G_iᵀ Δν``. Explicit
  friction damping on the sole points (effective mass ~5 kg through the robot's pitch
  inertia) is unstable at 1 ms; the implicit step is stable for any stiffness/damping.

Layout and cost: every contact point is a column of the kernels' arrays; the work
between the Pinocchio calls runs in the compiled kernels of :mod:`wbcomp.sim._kernels`
(servo, points, twists, terrain, forces, implicit step, free-flyer integration,
sensors), which read the joint placements through the arrays Pinocchio's bindings return
for ``data.oMi[j].rotation`` / ``.translation``. The Pinocchio calls per substep are one
``computeJointJacobians`` and one ``ccrba``, plus ``rnea`` when torques are checked.
Bodies whose lowest point is more than ``activation_margin`` above the terrain are not
refreshed (their points cannot touch it before the next check, two periods later). The
torque-saturated active-set solve (rare: falls, overloads) is numpy.

Sensors (sampled once per control period, then passed through
:mod:`wbcomp.sim.sensors`):

* encoders: the joint positions and velocities;
* F/T sensors: the wrench of all contact points of the sole body below each sensor
  (``l_sole`` below ``l_ft``, ``r_sole`` below ``r_ft``) transported to the sensor frame
  and expressed in it. The foot below the sensor is treated as massless in the reading
  (its weight and inertia are not added), like a sensor tared with the foot hanging;
* IMU: orientation ``R_world_imu``, angular velocity in the IMU frame, and the specific
  force ``R_imuᵀ (a − g)`` where ``a`` is the IMU point's acceleration averaged over the
  last control period (finite difference of its velocity, like an accelerometer's
  anti-aliasing filter).
"""

from __future__ import annotations

import dataclasses
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np
import pinocchio as pin

from ..config import ConfigBase, NonNegative, Positive, Range, fail
from ..exceptions import FrameError, ParameterError, SimulationError
from ..interfaces import Backend, GroundTruth, ImuReading, Observation, Wrench, frozen_array
from . import _kernels as _k
from .actions import Action, ActionConfig, make_action
from .builtin.kinematics import Kinematics
from .contact import ContactConfig, ContactModel
from .mujoco.config import MujocoConfig
from .plant_state import PlantState
from .plates import sole_corners, sole_penetrations
from .sensors import SensorModel, SensorsConfig
from .servo import Servo, ServoConfig
from .terrain import Terrain, TerrainConfig

__all__ = ["ContactSimulator", "SimConfig", "resolve_frame"]


def _cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors, written out (np.cross is slow on 3-vectors)."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


#: Which contact body lies below which F/T sensor role.
FT_BODIES = {"l_ft": "l_sole", "r_ft": "r_sole"}


@dataclass(frozen=True)
class SimConfig(ConfigBase):
    """Simulator settings.

    Attributes:
        dt: [s] control period (one :meth:`ContactSimulator.step`); BHR-6P: 0.004.
        substep: [s] internal integration step, <= 0.001, dividing ``dt``. The default
            (0.5 ms, wbcomp's estimate) is the coarsest at which every shipped task's
            verdict, largest torso tilt and peak contact forces agree with a 4x finer
            substep (tests/sim/test_substep_convergence.py); at 1 ms walk_uneven's tilt
            was 44 % off.
        gravity: [m/s²] magnitude of gravity (along −z).
        servo: Joint servo model.
        contact: Contact and friction parameters.
        command_delay: Control periods between a command and its application (control
            latency); the posture at reset is held meanwhile.
        max_speed: [m/s] base speed above which the simulation is declared diverged.
        activation_margin: [m] a contact body whose lowest point is higher than this
            above the highest terrain point is skipped for the next two control periods
            (a speed-up; it would need a speed > margin / (2 dt) to hit the ground).
        backend: The plant: ``"builtin"`` (this simulator) or ``"mujoco"``
            (:class:`wbcomp.sim.mujoco.MujocoBackend`); ``dt``, ``gravity``, ``servo``,
            ``command_delay`` and ``max_speed`` apply to both, ``substep``, ``contact``
            and ``activation_margin`` to the built-in one only.
        mujoco: MuJoCo's options (used with ``backend: mujoco``).
    """

    dt: Annotated[float, Positive] = 0.004
    substep: Annotated[float, Range(0.0, 0.001, lo_open=True)] = 0.0005
    gravity: Annotated[float, NonNegative] = 9.81
    servo: ServoConfig = field(default_factory=ServoConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    command_delay: Annotated[int, NonNegative] = 0
    max_speed: Annotated[float, Positive] = 50.0
    activation_margin: Annotated[float, Positive] = 0.05
    backend: Literal["builtin", "mujoco"] = "builtin"
    mujoco: MujocoConfig = field(default_factory=MujocoConfig)

    @property
    def n_substeps(self) -> int:
        """Substeps per control period."""
        return round(self.dt / self.substep)

    def _validate(self, path: str) -> None:
        n = self.dt / self.substep
        if abs(n - round(n)) > 1e-6 * n:
            where = f"{path}.substep" if path else "substep"
            fail(where, f"must divide dt = {self.dt:g} s into a whole number of substeps")


def resolve_frame(robot: Any, name: str) -> str:
    """Model frame name of a frame role (``torso``, ``l_sole``...) or frame name.

    Raises:
        FrameError: ``name`` is neither a role of ``robot.frames`` nor a model frame.
    """
    roles = robot.frames.as_dict()
    if name in roles:
        return str(roles[name])
    if robot.model.existFrame(name):
        return name
    raise FrameError(name, list(roles) + list(robot.frame_names))


class ContactSimulator(PlantState, Backend):
    """Penalty-contact simulator of a position-controlled humanoid.

    Args:
        robot: The robot (``wbcomp.Robot``); its model is copied, never modified, and the
            simulator keeps its own ``pin.Data``.
        config: Simulator settings (default: :class:`SimConfig`).
        terrain: Terrain description or object (default: flat ground at z = 0).
        actions: Pushes and hoists (configs or :class:`~wbcomp.sim.actions.Action`).
        sensors: Sensor faults (default: perfect sensors).
        seed: Seed of the sensor noise streams.

    Attributes:
        robot: The robot.
        config: Simulator settings.
        dt: [s] control period.
        terrain: The terrain.
        contact: The contact model (stacked points of every contact body).
        actions: The external actions.
        sensors: The sensor model.
        saturated: (n_joints,) bool, joints whose torque limit was hit since reset.
        active_set_fallbacks: Substeps since reset whose torque-limit active set did not
            settle within ``ACTIVE_SET_ITERATIONS`` and was finished by only adding joints
            (all torques within their limits; see :meth:`_saturated_solve`).
    """

    #: Torques above this fraction of the limit switch on the per-substep torque check.
    TORQUE_WATCH = 0.8
    #: Active-set iterations on the torque-saturated joints per substep.
    ACTIVE_SET_ITERATIONS = 10

    def __init__(
        self,
        robot: Any,
        config: SimConfig | None = None,
        terrain: TerrainConfig | Terrain | None = None,
        actions: Sequence[ActionConfig | Action] = (),
        sensors: SensorsConfig | None = None,
        seed: int = 0,
    ) -> None:
        self.robot = robot
        self.config = cfg = config if config is not None else SimConfig()
        self.dt = cfg.dt
        self._h = cfg.substep
        self._n_sub = cfg.n_substeps
        self.seed = int(seed)
        self.terrain = terrain if isinstance(terrain, Terrain) else Terrain(terrain)
        self._flat = self.terrain.flat
        self.model = pin.Model(robot.model)
        self.model.gravity.linear = np.array([0.0, 0.0, -cfg.gravity])
        self.data = self.model.createData()
        self.nq, self.nv, self.nj = self.model.nq, self.model.nv, self.model.nv - 6
        self.mass = float(pin.computeTotalMass(self.model))
        self._g = np.array([0.0, 0.0, -cfg.gravity])
        self._impact_force = 0.5 * self.mass * cfg.gravity  # net upward force of 1.5 m g
        self.servo = Servo(cfg.servo, robot.q_min, robot.q_max, robot.v_max, robot.tau_max)
        self._tau_watch = self.TORQUE_WATCH * self.servo.tau_max
        self._tau_limit_tol = self.servo.tau_max * (1.0 + 1e-9)
        self._plate_bodies = (
            () if self._flat or not cfg.contact.plates else tuple(sole_corners(robot))
        )
        self._contact_bodies = tuple(
            dataclasses.replace(
                b, points=np.vstack([b.points, np.zeros((cfg.contact.plate_slots, 3))])
            )
            if b.name in self._plate_bodies
            else b
            for b in robot.contact_bodies
        )
        self.contact = ContactModel(self._contact_bodies, cfg.contact)
        self._project_cone = bool(cfg.contact.project_cone)
        self.actions: tuple[Action, ...] = tuple(
            a if isinstance(a, Action) else make_action(a, resolve_frame(robot, a.frame))
            for a in actions
        )
        names = [a.name for a in self.actions]
        if len(set(names)) != len(names):
            raise ParameterError("actions", names, "action names must be unique")
        self._setup_frames()
        self._setup_placements()
        self._setup_points()
        self._setup_state_arrays()
        self._setup_readout()
        self._sensor_config = sensors
        self.sensors = SensorModel(sensors, cfg.dt, self.nj, self.seed)
        # State (set by reset).
        self._q: np.ndarray = np.zeros(self.nq)
        self._v: np.ndarray = np.zeros(self.nv)
        self._k = 0
        self._cmd: np.ndarray = np.zeros(self.nj)
        self._sat: np.ndarray = np.zeros(self.nj, dtype=bool)
        self._any_sat = False
        self._watch = False
        self.reset()
        self._reset_done = False

    # ------------------------------------------------------------------ set-up
    def _frame_id(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise FrameError(name, [f.name for f in self.model.frames])
        return int(self.model.getFrameId(name))

    def _frame_pose(self, fid: int) -> tuple[np.ndarray, np.ndarray]:
        """``(R_world_frame, p_world_frame [m])`` of model frame ``fid`` at the current q."""
        frame = self.model.frames[fid]
        return self.kin.frame(int(frame.parentJoint), frame.placement)

    def _setup_frames(self) -> None:
        """Frame ids of the contact bodies, actions and roles; the frames' dof masks."""
        model, robot = self.model, self.robot
        self._body_names = tuple(b.name for b in robot.contact_bodies)
        self._sole_corners = sole_corners(robot)
        self._n_b = len(self._body_names)
        self._body_fids = [self._frame_id(b.frame) for b in robot.contact_bodies]
        self._action_fids = [self._frame_id(a.frame) for a in self.actions]
        frames = robot.frames.as_dict()
        self._role_fids = {role: self._frame_id(name) for role, name in frames.items()}
        self._roles = tuple(self._role_fids)
        for body in FT_BODIES.values():
            if body not in self._body_names:
                raise ParameterError("robot.contact_bodies", self._body_names, f"needs {body!r}")
        # dof support mask (nv, n_frames): which dofs move each body / action frame
        fids = self._body_fids + self._action_fids
        mask = np.zeros((self.nv, len(fids)))
        for b, fid in enumerate(fids):
            for j in model.supports[model.frames[fid].parentJoint]:
                if j != 0:
                    jm = model.joints[j]
                    mask[jm.idx_v : jm.idx_v + jm.nv, b] = 1.0
        self._mask = mask

    def _setup_placements(self) -> None:
        """The kinematic state the kernels fill and read (placements indexed by joint id)."""
        self.kin = kin = Kinematics(self.model)
        self._imu_joint = int(self.model.frames[self._role_fids["imu"]].parentJoint)
        self._ag: np.ndarray = kin.ag
        self._agj: np.ndarray = kin.ag[:, 6:]
        self._agb: np.ndarray = kin.ag[:, :6]

    def _setup_points(self) -> None:
        """The per-point array ``P`` (parameters, state) and its integer companion ``PI``."""
        contact, model, h = self.contact, self.model, self._h
        n = contact.n_points
        P = contact.point_array(h)
        PI = np.zeros((3, n), dtype=np.int64)
        PI[_k.BODY] = contact.body_index
        PI[_k.ACTIVE] = 1
        for b, body in enumerate(self._contact_bodies):
            frame = model.frames[self._body_fids[b]]
            sel = contact.body_index == b
            pts = np.asarray(body.points, dtype=float).reshape(-1, 3).T
            rot, pos = frame.placement.rotation, frame.placement.translation
            P[_k.LOC : _k.LOC + 3, sel] = rot @ pts + pos[:, None]  # in the parent joint
            PI[_k.JOINT, sel] = int(frame.parentJoint)
        starts = np.flatnonzero(np.diff(contact.body_index, prepend=-1))
        self._body_starts = np.ascontiguousarray(starts, dtype=np.int64)
        self._setup_plates(P, starts)
        self._kP, self._kPI = P, PI
        contact.anchors = P[_k.ANC : _k.ANC + 3]  # (the model's anchors are the kernel's)
        self._f = P[_k.FORCE : _k.FORCE + 3]
        self._points = P[_k.PTS : _k.PTS + 3]
        self._fn = P[_k.FN]
        self._depth = P[_k.DEPTH]
        self._normal = None if self._flat else P[_k.NORMAL : _k.NORMAL + 3]
        self._threshold = float(self.terrain.max_height + self.config.activation_margin)

    def _setup_plates(self, P: np.ndarray, starts: np.ndarray) -> None:
        """The plate array ``PL`` of the soles' slots, and the mask of the robot's own points."""
        cfg, model = self.config.contact, self.model
        corners = sole_corners(self.robot)
        rows = []
        own = np.ones(P.shape[1], dtype=bool)
        for b, body in enumerate(self._contact_bodies):
            if body.name not in self._plate_bodies:
                continue
            hi = int(starts[b + 1]) if b + 1 < len(starts) else P.shape[1]
            lo = hi - cfg.plate_slots
            own[lo:hi] = False
            frame = model.frames[self._body_fids[b]]
            local = corners[body.name][1] @ frame.placement.rotation.T + frame.placement.translation
            row = np.zeros(_k.N_PLCOLS)
            row[_k.PL_JOINT] = int(frame.parentJoint)
            row[_k.PL_LO], row[_k.PL_HI] = lo, hi
            row[_k.PL_CORNERS : _k.PL_CORNERS + 12] = local.ravel()
            row[_k.PL_DMAX], row[_k.PL_DRIFT] = cfg.plate_depth, cfg.plate_drift
            rows.append(row)
        self._kPL = np.array(rows).reshape(-1, _k.N_PLCOLS)
        self._own = own
        P[_k.FEAT] = -1.0

    def _setup_state_arrays(self) -> None:
        """Joint rows ``JA``, state ``ST``, boxes ``BX``, flags ``FL``, matrices, buffers."""
        cfg, servo, contact, terrain = self.config, self.servo, self.contact, self.terrain
        JA = np.zeros((_k.N_JROWS, self.nj))
        JA[_k.QMIN], JA[_k.QMAX], JA[_k.VMAX] = servo.q_min, servo.q_max, servo.v_max
        ST = np.zeros(_k.N_STATE)
        ST[_k.S_WEIGHT : _k.S_WEIGHT + 3] = self.mass * self._g
        ST[_k.S_GRAV : _k.S_GRAV + 3] = self._g
        ST[_k.S_H] = cfg.substep
        ST[_k.S_GROUND] = terrain.config.ground_height
        ST[_k.S_VEPS] = contact.config.slip_velocity
        ST[_k.S_KP], ST[_k.S_KD], ST[_k.S_FF] = servo.kp, servo.kd, servo.ff
        ST[_k.S_DT] = cfg.dt
        ST[_k.S_MASS] = self.mass
        FL = np.zeros(_k.N_FLAGS, dtype=np.int64)
        FL[_k.F_FLAT] = self._flat
        FL[_k.F_ANCHOR] = contact.config.friction_model == "anchor"
        FL[_k.F_PROJECT] = self._project_cone
        FL[_k.F_LIMIT_VEL] = servo.limit_velocity
        FL[_k.F_SIDE] = terrain.config.side_faces
        self._mats = np.zeros((_k.N_MATS, 6, 6))
        self._mats[_k.M_LAM, :3, :3] = self.mass * np.eye(3)
        self._mats[_k.M_XC] = np.eye(6)
        n, n_f = self.contact.n_points, self._mask.shape[1]
        self._g3 = np.zeros((6, 3, n))
        self._gf = self._g3.reshape(6, 3 * n)
        self._jc = np.zeros((6, self.nv))
        self._twists = np.zeros((6, n_f))
        self._kJA, self._kST, self._kFL = JA, ST, FL
        self._momentum = ST[_k.S_MOM : _k.S_MOM + 6]
        self._com = ST[_k.S_COM : _k.S_COM + 3]
        self._wrenches = np.zeros((6, n_f))
        self._action_wrench_com = np.zeros((6, len(self.actions)))
        self._body_force = np.zeros((3, self._n_b))
        self._impulse = np.zeros((3, self._n_b))  # contact impulse of the period [N·s]
        self._body_moment = np.zeros((3, self._n_b))
        self._body_com = ST[_k.S_BCOM : _k.S_BCOM + 3]
        self._gen_force = np.zeros(self.nv)
        self._vbufs = (np.zeros(self.nv), np.zeros(self.nv))
        self._TQ = np.zeros((_k.N_TROWS, self.nj))
        self._TQ[_k.T_MAX], self._TQ[_k.T_WATCH] = self.servo.tau_max, self._tau_watch
        # The kernels' leading arguments: the same objects every substep.
        self._kargs = (
            self._kP, self._kPI, self._g3, self._jc, self._twists, self._mask, JA, ST,
            self._mats, self.kin.oR, self.kin.op, self.kin.jac, self._ag, terrain.boxes, FL,
            self._kPL, self._impulse, self._body_starts, self._threshold,
        )  # fmt: skip
        self._wrench = ST[_k.S_WRENCH : _k.S_WRENCH + 6]

    def _setup_readout(self) -> None:
        """The role frames and F/T sensors the observation and the ground truth read."""
        model, roles = self.model, self._roles
        frames = [model.frames[self._role_fids[r]] for r in roles]
        self._role_joint = np.array([int(f.parentJoint) for f in frames], dtype=np.int64)
        self._role_rot_local = np.array([f.placement.rotation for f in frames])
        self._role_trans_local = np.array([f.placement.translation for f in frames])
        self._role_rot = np.zeros((len(roles), 3, 3))
        self._role_pos = np.zeros((3, len(roles)))
        self._ft_names = tuple(FT_BODIES)
        self._ft_body = np.array([self._body_names.index(FT_BODIES[s]) for s in FT_BODIES])
        self._ft_role = np.array([roles.index(s) for s in FT_BODIES])
        self._imu = roles.index("imu")
        self._torso = roles.index("torso")
        self._obs_size = 2 * self.nj + 6 * len(FT_BODIES) + 15
        self._gt_size = self.nq + self.nv + 36 + self.nj + 7 * self._n_b + 3 * len(roles)

    # ------------------------------------------------------------------ dynamics core
    def _update_active(self) -> None:
        """Every contact point at q; the bodies close enough to the terrain to touch it."""
        _k.update_active(
            self._kP, self._kPI, self.kin.oR, self.kin.op, self._body_starts, self._threshold
        )

    def _actions_wrench(self, t: float, twists: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Force [N] and moment about the CoM [N·m] of the actions; their columns in _wrenches."""
        force = np.zeros(3)
        moment = np.zeros(3)
        c = self._com
        w = self._wrenches
        for a, action in enumerate(self.actions):
            col = self._n_b + a
            if not action.active(t):
                self._action_force[action.name] = np.zeros(3)
                w[:, col] = 0.0
                self._action_wrench_com[:, a] = 0.0
                continue
            rot, pos = self._frame_pose(self._action_fids[a])
            p = pos + rot @ action.offset
            omega = twists[3:, col]
            vp = twists[:3, col] + _cross3(omega, p - c)  # twists are at the CoM
            fa, ta = action.wrench(t, p, rot, vp, omega)
            fa = np.asarray(fa, dtype=float)
            moment_com = ta + _cross3(p - c, fa)
            force += fa
            moment += moment_com
            w[:3, col] = fa
            w[3:, col] = ta + _cross3(p, fa)  # about the origin
            self._action_wrench_com[:3, a] = fa
            self._action_wrench_com[3:, a] = moment_com
            self._action_force[action.name] = fa.copy()
        return force, moment

    def _aggregate(self, generalized: bool) -> None:
        """Per-body wrenches of the point forces; generalized forces J^T w if asked."""
        _k.aggregate(
            self._f, self._g3, self._kPI, self._kST, self._mats, self._body_force,
            self._body_moment, self._wrenches, self.kin.jac, self._mask, self._gen_force,
            generalized,
        )  # fmt: skip

    def _joint_torques(self, v_new: np.ndarray, momentum_base: bool = True) -> np.ndarray:
        """Joint torques [N·m] of the substep from ``self._v`` to ``v_new``: inverse dynamics.

        With ``momentum_base`` (the unsaturated substep), the base velocity of ``v_new``
        is the one the momentum gives at ``q``: ``A_G(q) (v_new − v) = h (Σ W_ext + m g)``,
        the base rows of ``M v̇ + g = Sᵀτ + Jᵀf`` *without* the velocity-product terms
        ``c_b = (n(q, v) − g(q))_b`` (the centroidal ``Ȧ_G v``). Those come back through
        ``A_G`` at the next configuration, where the base velocity is solved again: the
        base accelerates as the full equations of motion say, by ``M_bb⁻¹ c_b`` less
        than the base rows at ``q``. The joint torques of that motion are the joint rows
        at the full base acceleration: the rows of ``rnea`` at ``v̇ = (v_new − v) / h``
        minus the coupling ``M_jb M_bb⁻¹ c_b``, where ``c_b`` is the base-row residual of
        that same ``rnea`` call (``base_coupling`` in :mod:`wbcomp.sim._kernels`). Without
        it the torques are off by up to half an actuator limit in walk_uneven and a third
        in fall_forward.
        ``momentum_base=False``: ``v_new`` already satisfies the full base rows (the
        saturated solve).
        """
        out = np.empty(self.nj)
        _k.substep_torques(
            self._kP, self._g3, self._kPI, self._kST, self._mats, self._body_force,
            self._body_moment, self._wrenches, self._gen_force, self._mask, self.kin.arrays,
            self._v, v_new, momentum_base, out,
        )  # fmt: skip
        return out

    def _check_torques(
        self, v_new: np.ndarray, check: bool, watch: bool
    ) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Joint torques of the substep to ``v_new`` when checked, and the joints over limit.

        Torques are checked while the period is watched and at the first and the last
        substep of every period (``check``): the servo's demand can jump at a period
        boundary (a new command line) without any contact impact, so an unwatched period
        whose first-substep torques are above ``TORQUE_WATCH`` of a limit is watched from
        this substep on, and a demand beyond the actuators is saturated; the last
        substep's torques are the logged ones (computed anyway), so they are never above
        the limits either.

        Returns:
            ``(tau, over)``: ``tau`` (n_joints,) [N·m] or ``None`` (not checked); ``over``
            the joints above their limit (their sign in ``_tau_sign``), or ``None``.
        """
        servo = self.servo
        tau = None
        if check and not watch and servo.limit_torque:
            tau = self._joint_torques(v_new)
            watch = self._watch = bool((np.abs(tau) > self._tau_watch).any())
        if not watch:
            return tau, None
        if tau is None:
            tau = self._joint_torques(v_new)
        over = np.abs(tau) > servo.tau_max
        if not over.any():
            return tau, None
        self._tau_sign = np.where(tau > 0.0, 1.0, -1.0)
        return tau, over

    # ------------------------------------------------------------------ torque limits
    def _saturated_setup(
        self,
        f: np.ndarray,
        gain_n: np.ndarray,
        gain_t: np.ndarray,
        normal: np.ndarray | None,
    ) -> tuple[Any, ...]:
        """What :meth:`_saturated_step` needs that does not depend on the saturated set.

        Computed once per substep (the active-set iterations only change the set): the
        symmetrised mass matrix at ``q``, the contact gains per body and the wrenches of
        the uncorrected point forces ``f`` per loaded body.
        """
        data = self.data
        pin.crba(self.model, data, self._q)  # fills the upper triangle
        mass = np.triu(data.M) + np.triu(data.M, 1).T
        g3 = self._g3
        n_pts = g3.shape[2]
        sel = self.contact.sum_by_body
        body_force = f @ sel
        body_moment = (g3[3:] * f[None]).sum(axis=1) @ sel
        wn = gain_n - gain_t
        gn = g3[:, 2, :] if normal is None else (g3 * normal[None]).sum(axis=1)
        kpts = np.einsum("rki,ski->rsi", g3 * gain_t, g3) + gn[:, None] * (gn * wn)[None]
        kbody = np.ascontiguousarray((kpts.reshape(36, n_pts) @ sel).T).reshape(-1, 6, 6)
        loaded = np.flatnonzero(body_force.any(axis=0)).tolist()  # NaN counts as loaded
        wrenches = [np.concatenate((body_force[:, b], body_moment[:, b])) for b in loaded]
        return mass, wn, kbody, loaded, wrenches

    def _saturated_step(
        self,
        sat: np.ndarray,
        v_star: np.ndarray,
        a0: np.ndarray,
        f: np.ndarray,
        gain_t: np.ndarray,
        normal: np.ndarray | None,
        setup: tuple[Any, ...],
    ) -> tuple[np.ndarray, np.ndarray]:
        """Base and saturated joints solved together, torque-limited, contacts implicit.

        With ``x`` the base and the saturated joints ``S`` (the other joints keep the
        servo's accelerations ``a_U``) and ``K_x = J_xᵀ C J_x`` the contact gains seen by
        ``x``, solves the rows ``x`` of the equations of motion linearised about ``v*``:
        ``(M_xx + h K_x) ẍ = [0; τ_S,lim] + J_xᵀ f* + K_x (v*_x − v_x) − (M_xU a_U + n(q, v))_x``.
        The base rows are those of the equations of motion, with their velocity-product
        terms: the base acceleration of the simulated motion (the base velocity the
        momentum gives at the *next* configuration; see :meth:`_joint_torques`), so the
        joint torques of the solve (inverse dynamics of ``v_new``) are the ones of the
        motion the substep makes. ``v*`` is the linearisation point of the trial forces
        ``f`` (the old base velocity and the servo's joint rates), ``a0`` (nv,) the
        servo's accelerations after its velocity limits and stops (zero on the base).
        A saturated joint is a torque source at its limit: a load that overcomes the limit
        back-drives it, past its velocity limit if need be (the velocity limit bounds what
        the servo demands, not what a load can impose). ``setup`` is
        :meth:`_saturated_setup` of this substep.

        Returns:
            ``(v_new (nv,), corrected point forces (3, n))``.
        """
        mass, wn, kbody, loaded, wrenches = setup
        v, h = self._v, self._h
        idx_s = np.flatnonzero(sat)
        x = np.concatenate((np.arange(6), 6 + idx_s))
        a_u = a0.copy()
        a_u[6 + idx_s] = 0.0
        bias = self.kin.rnea(v, a_u)
        jx = self._jc[:, x]
        mask_x = self._mask[x]  # (x, n_frames)
        kx = np.zeros((x.size, x.size))
        rhs = -bias[x]
        rhs[6:] += self._tau_sign[idx_s] * self.servo.tau_max[idx_s]
        for b, wrench in zip(loaded, wrenches, strict=True):
            jb = jx * mask_x[:, b]
            kx += jb.T @ kbody[b] @ jb
            rhs += jb.T @ wrench
        for a in range(len(self.actions)):
            rhs += (jx * mask_x[:, self._n_b + a]).T @ self._action_wrench_com[:, a]
        v_x = v[x]
        rhs += kx @ (v_star[x] - v_x)
        mat = mass.take(x, 0).take(x, 1) + h * kx
        xdd = np.linalg.solve(mat, rhs)
        v_new = v_star.copy()
        v_new[x] = v_x + h * xdd
        if self.servo.limit_position and idx_s.size:
            v_new = self._stopped(idx_s, x, mat, rhs, v_new)
        dtw = (jx * (v_new[x] - v_star[x])) @ mask_x  # twist change of every frame at the CoM
        dv = (self._g3 * dtw[:, self.contact.body_index][:, None, :]).sum(axis=0)
        f = f - gain_t * dv
        if normal is None:
            f[2] -= wn * dv[2]
        else:
            f -= (wn * (dv * normal).sum(axis=0)) * normal
        return v_new, f

    def _stopped(
        self,
        idx_s: np.ndarray,
        x: np.ndarray,
        mat: np.ndarray,
        rhs: np.ndarray,
        v_new: np.ndarray,
    ) -> np.ndarray:
        """The saturated joints that the solve drives through a hard stop, stopped on it.

        A mechanical stop takes whatever torque it must: a saturated joint whose new rate
        would carry it past its range within the substep gets the rate that ends the
        substep on the stop, as a row of the solve (``mat``, ``rhs`` of
        :meth:`_saturated_step`), and the base and the other joints are solved again with
        it (joints only added, at most once each), so the contact forces see the stopped
        joint. Returns the new velocity (nv,).
        """
        h, servo = self._h, self.servo
        q_s, v_x = self._q[7 + idx_s], self._v[x]
        q_min, q_max = servo.q_min[idx_s], servo.q_max[idx_s]
        clamped = np.zeros(idx_s.size, dtype=bool)
        while True:
            v_s = v_new[6 + idx_s]
            q_next = q_s + h * v_s
            hit = ((q_next < q_min) & (v_s < 0.0)) | ((q_next > q_max) & (v_s > 0.0))
            hit &= ~clamped
            if not hit.any():
                return v_new
            clamped |= hit
            rows = 6 + np.flatnonzero(hit)
            target = (np.clip(q_next[hit], q_min[hit], q_max[hit]) - q_s[hit]) / h
            mat[rows] = 0.0
            mat[rows, rows] = 1.0
            rhs[rows] = (target - v_x[rows]) / h
            v_new[x] = v_x + h * np.linalg.solve(mat, rhs)

    def _saturated_solve(
        self, sat: np.ndarray, v_star: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool, np.ndarray]:
        """The torque-saturated substep (numpy): active set on ``sat``.

        The torque limits are a complementarity problem on the linearised substep
        (:meth:`_saturated_step`): a free joint follows the servo's demand ``a0`` with
        ``|τ| ≤ τ_max``; a saturated one gets ``τ = ±τ_max`` and falls short of its demand
        in the direction of that torque. Its matrix (the joint block of
        ``(M + h JᵀCJ)⁻¹``'s Schur complement) is positive definite, and the torques
        checked (inverse dynamics of the solve) are exactly the solve's, so the active
        set is consistent: every iteration adds the free joints above their limit and
        drops the saturated ones that would overshoot their demand, until neither is
        left. The demand is the servo's acceleration *after* its velocity limits and
        hard stops: a joint that its own actuator would drive past its velocity limit
        falls back to that demand (released), one that a load back-drives stays at its
        torque limit.

        Block pivoting of several joints at once can cycle: after
        ``ACTIVE_SET_ITERATIONS`` iterations the set only grows (joints above their
        limit enter, none leaves), which ends within ``n_joints`` more iterations with
        every torque within its limit; a saturated joint may then overshoot its demand
        for that substep. Such substeps are counted in ``active_set_fallbacks``.

        After the solve the momentum is integrated by Newton–Euler with the corrected
        forces, the hard stops act on the joint rates, and the base velocity follows
        from the momentum (at ``q``: it differs from the solve's by the ``h Ȧ_G v`` that
        the next configuration's ``A_G`` brings back, see :meth:`_joint_torques`). The
        torques returned are the actuators' of the solve (the limit on the saturated
        joints, inverse dynamics on the free ones), never above the limits; the impulse
        of a hard stop is not an actuator torque.

        Sets the corrected forces, ``self._tau_sign`` and ``self._saturated``.

        Returns:
            ``(v_new, q_new, momentum, sat, any_sat, tau)``.
        """
        q, v, h, P = self._q, self._v, self._h, self._kP
        f_star, gain_n, gain_t = P[_k.FSTAR : _k.FSTAR + 3], P[_k.GAINS + 2], P[_k.GAINS]
        v_star = v_star.copy()
        v_star[:6] = v[:6]  # the trial forces' linearisation point (not a base re-solve)
        a0 = (v_star - v) / h  # the servo's demand after its velocity limits, stops
        a0[:6] = 0.0
        setup = self._saturated_setup(f_star, gain_n, gain_t, self._normal)
        pivots = self.ACTIVE_SET_ITERATIONS
        for it in range(pivots + self.nj + 1):
            if it == pivots:
                self.active_set_fallbacks += 1  # from now on the set only grows
            v_new, f = self._saturated_step(sat, v_star, a0, f_star, gain_t, self._normal, setup)
            self._f[...] = f
            tau = self._joint_torques(v_new, momentum_base=False)
            over = (np.abs(tau) > self._tau_limit_tol) & ~sat
            release = np.zeros(self.nj, dtype=bool)
            if it < pivots:
                a_sat = (v_new[6:] - v[6:]) / h
                release = sat & (self._tau_sign * (a_sat - a0[6:]) > 0.0)
            if not (over.any() or release.any()):
                break
            self._tau_sign = np.where(over, np.where(tau > 0.0, 1.0, -1.0), self._tau_sign)
            sat = (sat | over) & ~release
        else:  # pragma: no cover - the grow-only phase ends by n_joints additions
            raise SimulationError(f"torque-limit active set did not end at t={self.t:.4f} s")
        tau[sat] = self._tau_sign[sat] * self.servo.tau_max[sat]  # (the solve's, exactly)
        self._saturated |= sat
        # Pulling points released (with project_cone: every force onto its cone); the
        # joint rates keep the solve, the momentum below has the forces that act.
        if _k.project_cone(P, self._g3, self._flat, h, np.zeros(6), self._project_cone):
            self._aggregate(generalized=False)  # the wrenches of the forces that act
        # Momentum by Newton-Euler with the corrected forces; the base velocity follows.
        gf = self._gf
        wrench = self._kST[_k.S_WRENCH : _k.S_WRENCH + 6]
        momentum = self._momentum + h * (wrench - gf @ f_star.ravel() + gf @ self._f.ravel())
        vj = v_new[6:]
        qj = q[7:] + h * vj
        if self.servo.limit_position:  # the stops first: the base moves with the final rates
            _k.hard_stops(qj, vj, self._kJA)
        v_new[:6] = np.linalg.solve(self._agb, momentum - self._agj @ vj)
        q_new = np.empty(self.nq)
        _k.integrate(q, v_new, h, qj, q_new)
        return v_new, q_new, momentum, sat, bool(sat.any()), tau

    # ------------------------------------------------------------------ stepping
    def _substep(self, ih: float, t: float, last: bool, refresh: bool) -> None:
        """One substep ``ih`` [s] into the period starting at ``t - ih`` (see the module).

        ``refresh``: every contact point and the bodies near the terrain first. The
        substep of the actions and of the torque-saturated joints; the others run in
        :func:`~wbcomp.sim._kernels.period`.
        """
        servo = self.servo
        q, v = self._q, self._v
        v_new = self._vbufs[0] if self._vbufs[0] is not v else self._vbufs[1]
        any_sat = self._any_sat
        phase = (1 if (self.actions or any_sat) else 3) | (8 if refresh else 0)
        q_new = np.empty(self.nq)  # (written by phase 2)
        args = (q, v, v_new, ih)
        flags = (servo.ideal, servo.limit_position and servo.check_position, last)
        ig = (self.kin.inertia, self.kin.com, q_new)
        _k.substep(*self._kargs, *args, phase, *flags, *ig)
        wrench = self._wrench
        if self.actions:  # evaluated mid-substep, held over it
            fa, ma = self._actions_wrench(t + 0.5 * self._h, self._twists)
            wrench[:3] += fa
            wrench[3:] += ma
        if not self._watch and servo.limit_torque and wrench[2] > self._impact_force:
            self._watch = True  # an impact (contact force > 1.5 m g)
        tau = None
        if not any_sat:
            if phase & 1 and not phase & 2:
                _k.substep(*self._kargs, *args, 2, *flags, *ig)
            tau, over = self._check_torques(v_new, ih == 0.0 or last, self._watch)
            if over is not None:
                self._sat, self._any_sat = over, True
        self._finish_substep(v_new, q_new, tau, last)

    def _finish_substep(
        self, v_new: np.ndarray, q_new: np.ndarray, tau: np.ndarray | None, last: bool
    ) -> None:
        """The saturated solve if some joint is saturated; the reported torques; commit."""
        if self._any_sat and not self.servo.ideal:
            v_new, q_new, momentum, sat, any_sat, tau = self._saturated_solve(self._sat, v_new)
            self._kST[_k.S_MOMNEW : _k.S_MOMNEW + 6] = momentum
            self._sat, self._any_sat = sat, any_sat
        if last:
            self._tau = self._joint_torques(v_new) if tau is None else tau
        kin = self.kin
        _k.commit(
            *kin.arrays, self._mats, self._kST, self._kPI, self._f, self._impulse, q_new, v_new
        )
        self._q, self._v = q_new, v_new

    def _compiled_substeps(self, i: int, refresh: bool) -> int:
        """Substeps ``i ..`` in one kernel call, up to the period's end or a saturated one.

        Returns the next substep to run (a saturated one has been finished here).
        """
        servo = self.servo
        q_new, v_new = np.empty(self.nq), np.empty(self.nv)
        flags = (
            refresh, servo.ideal, servo.limit_position and servo.check_position,
            servo.limit_torque, self._watch, self._impact_force,
        )  # fmt: skip
        readout = (self._body_force, self._body_moment, self._wrenches, self._gen_force)
        k = self._kargs
        kargs = (*k[:9], *k[13:19])  # (without the placements, Jacobians and A_G)
        stop, self._watch = _k.period(
            *kargs, self.kin.arrays, readout, self._TQ, self._q, self._v, q_new, v_new, i,
            self._n_sub, flags,
        )  # fmt: skip
        if stop == self._n_sub:
            self._tau = self._TQ[_k.T_TAU].copy()
            return stop
        tau = self._TQ[_k.T_TRIAL].copy()
        self._tau_sign = np.where(tau > 0.0, 1.0, -1.0)
        self._sat, self._any_sat = np.abs(tau) > servo.tau_max, True
        self._finish_substep(v_new, q_new, tau, stop == self._n_sub - 1)
        return stop + 1

    def _take_command(self, q_cmd: np.ndarray) -> np.ndarray:
        """The validated command of this period (after the configured command delay).

        Raises:
            SimulationError: Wrong shape or a non-finite entry (named by joint).
        """
        cmd = np.array(q_cmd, dtype=float)
        if cmd.shape != (self.nj,):
            raise SimulationError(f"q_cmd must have shape ({self.nj},), got {cmd.shape}")
        finite = np.isfinite(cmd)
        if not finite.all():
            bad = [self.robot.joint_names[i] for i in np.flatnonzero(~finite)]
            raise SimulationError(f"q_cmd is not finite at t={self.t:.4f} s for {bad}")
        if self.config.command_delay:
            self._cmd_queue.append(cmd)
            cmd = self._cmd_queue.popleft()
        return cmd

    def step(self, q_cmd: np.ndarray) -> Observation:
        """Apply joint position command ``q_cmd`` (n_joints,) [rad] for one period.

        Raises:
            SimulationError: Command of the wrong shape or not finite, or the
                simulation diverged.
        """
        if not self._reset_done:
            self.reset()
        cmd = self._take_command(q_cmd)
        servo = self.servo
        servo.check_position = _k.begin_period(
            self._q, self._cmd, cmd, self._kJA, self._kST, servo.limit_position
        )
        refresh = self._k % 2 == 0  # bodies far from the ground cannot reach it in 2 periods
        t0 = self._k * self.dt
        n, h = self._n_sub, self._h
        self._impulse[:] = 0.0
        i = 0
        while i < n:
            if self.actions or self._any_sat:
                self._substep(i * h, t0 + i * h, i == n - 1, refresh and i == 0)
                i += 1
            else:
                i = self._compiled_substeps(i, refresh)
        self._cmd = cmd
        self._k += 1
        self._end_period()
        return self._observe()

    def _end_period(self) -> None:
        """The torque watch of the next period; divergence checks."""
        finite, speed, over = _k.end_period(self._q, self._v, self._tau, self._tau_watch)
        if self.servo.limit_torque:
            self._watch = bool(self._any_sat or over)
            if not self._watch:
                self._sat = np.zeros(self.nj, dtype=bool)
                self._any_sat = False
        if not finite:
            raise SimulationError(f"simulation diverged (non-finite state) at t={self.t:.4f} s")
        if speed > self.config.max_speed:
            raise SimulationError(
                f"simulation diverged at t={self.t:.4f} s: base speed {speed:.1f} m/s "
                f"> max_speed {self.config.max_speed:g}"
            )

    # ------------------------------------------------------------------ Backend API
    def reset(self, q: np.ndarray | None = None, v: np.ndarray | None = None) -> Observation:
        """Put the robot in configuration ``q`` (default ``robot.q_stand``) at t = 0.

        Args:
            q: (nq,) configuration ``[xyz, quat(x, y, z, w), joints]``.
            v: (nv,) velocity (base twist in the base frame, joint rates); default rest.

        Returns:
            The observation at t = 0.
        """
        q, v = self._checked_state(q, v)
        self._q, self._v = q, v
        self._k = 0
        self._reset_done = True
        self._action_force: dict[str, np.ndarray] = {a.name: np.zeros(3) for a in self.actions}
        self._saturated = np.zeros(self.nj, dtype=bool)
        self.active_set_fallbacks = 0
        self._tau = np.zeros(self.nj)
        self._any_sat = False
        self._tau_sign = np.ones(self.nj)
        self._sat = np.zeros(self.nj, dtype=bool)
        self._watch = self.servo.limit_torque
        self.kin.update(q)
        _k.centroidal(self.kin.inertia, self.kin.com, self._mats, self._kST)
        self._momentum[:] = self._ag @ v
        self._kST[_k.S_MOMNEW : _k.S_MOMNEW + 6] = self._momentum
        self._kST[_k.S_HASPREV] = 0.0  # (the IMU has no previous velocity yet)
        # Anchors start under the points; forces of the initial state (no step).
        self._update_active()
        self.contact.reset(self._points)
        P, PI, G3, JC, TW, MASK, _, ST, MATS, rots, trans, jac, _, BX, FL, PL = self._kargs[:16]
        P[_k.FEAT] = -1.0
        _k.contact_forces(
            P, PI, G3, JC, TW, MASK, ST, MATS, rots, trans, jac, BX, FL, PL, v, True
        )  # fmt: skip
        self.contact.reset(self._points)
        self._f[...] = self._kP[_k.FSTAR : _k.FSTAR + 3]
        for action, fid in zip(self.actions, self._action_fids, strict=True):
            rot, pos = self._frame_pose(fid)
            action.reset(pos + rot @ action.offset, rot)
        if self.actions:
            self._actions_wrench(0.0, self._twists)
        self._aggregate(generalized=True)
        self._impulse[:] = self.dt * self._body_force
        self._cmd = q[7:].copy()
        self._cmd_queue: deque[np.ndarray] = deque(
            [q[7:].copy() for _ in range(self.config.command_delay)]
        )
        self.sensors = SensorModel(self._sensor_config, self.dt, self.nj, self.seed)
        return self._observe()

    def _checked_state(
        self, q: np.ndarray | None, v: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(q, v)`` of :meth:`reset` validated, the quaternion normalised (copies)."""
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
        return q, v

    # ------------------------------------------------------------------ sensors
    def _observe(self) -> Observation:
        """The observation now: one fresh buffer filled by the kernel, read-only views."""
        imu_twist = self.kin.joint_twist(self._v, self._imu_joint)
        buf = np.empty(self._obs_size)
        _k.observe(
            self.kin.oR, self.kin.op, *imu_twist, self._role_joint, self._role_rot_local,
            self._role_trans_local, self._role_pos, self._role_rot, self._body_force,
            self._body_moment, self._kST, self._ft_body, self._ft_role, self._imu, self._q,
            self._v, buf,
        )  # fmt: skip
        buf.flags.writeable = False  # (the views below inherit it)
        nj = self.nj
        o = 2 * nj
        ft = {}
        for name in self._ft_names:
            ft[name] = (buf[o : o + 3], buf[o + 3 : o + 6])
            o += 6
        rot, gyro, specific = buf[o : o + 9].reshape(3, 3), buf[o + 9 : o + 12], buf[o + 12 :]
        if self.sensors.enabled:
            return self._faulty_observation(
                self.t, buf[:nj], buf[nj : 2 * nj], ft, rot, gyro, specific
            )
        return Observation(
            t=self.t,
            q_joints=buf[:nj],
            v_joints=buf[nj : 2 * nj],
            ft={k: Wrench(f, m) for k, (f, m) in ft.items()},
            imu=ImuReading(rot, gyro, specific),
        )

    def _faulty_observation(
        self,
        t: float,
        qj: np.ndarray,
        vj: np.ndarray,
        ft: dict[str, tuple[np.ndarray, np.ndarray]],
        rot: np.ndarray,
        gyro: np.ndarray,
        specific: np.ndarray,
    ) -> Observation:
        """The true readings through the sensor model (faults enabled), copied read-only."""
        sensors = self.sensors
        lf = sensors.l_ft.apply(t, ft["l_ft"])
        rf = sensors.r_ft.apply(t, ft["r_ft"])
        rot, gyro, specific = sensors.imu.apply(t, (rot, gyro.copy(), specific))
        qj, vj = sensors.encoders.apply(t, (qj.copy(), vj.copy()))
        ft = {"l_ft": (lf[0], lf[1]), "r_ft": (rf[0], rf[1])}
        return Observation(
            t=t,
            q_joints=frozen_array(qj),
            v_joints=frozen_array(vj),
            ft={k: Wrench(frozen_array(f), frozen_array(m)) for k, (f, m) in ft.items()},
            imu=ImuReading(frozen_array(rot), frozen_array(gyro), frozen_array(specific)),
        )

    # ------------------------------------------------------------------ ground truth
    def contact_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-point contact data of the last substep.

        A sole's plate contacts (``contact.plates``) are binned to its nearest own point:
        the per-body sums are exact, their split among the points is a binning.

        Returns:
            ``(points (n, 3) [m], forces (n, 3) [N], depth (n,) [m])`` in world frame,
            the robot's points stacked body after body (``robot.contact_bodies``).
        """
        own = self._own
        points, forces = self._points.T[own], self._f.T[own].copy()
        depth = self._depth[own].copy()
        if not own.all():
            body = self.contact.body_index
            slots = np.flatnonzero(~own & (self._depth > 0.0))
            ids = np.flatnonzero(own)
            for c in slots:
                mine = np.flatnonzero(body[ids] == body[c])
                k = mine[np.argmin(np.linalg.norm(points[mine] - self._points[:, c], axis=1))]
                forces[k] += self._f[:, c]
                depth[k] = max(depth[k], self._depth[c])
        return points.copy(), forces, depth

    def _with_plates(self, depth_body: list[float]) -> list[float]:
        """Per-body depths [m], a sole's raised to the terrain's depth through its plate."""
        poses = {
            r: (self._role_rot[u], self._role_pos[:, u])
            for u, r in enumerate(self._roles)
            if r in ("l_sole", "r_sole")
        }
        plates = sole_penetrations(self.terrain, self._sole_corners, poses)
        names = self._body_names
        return [max(d, plates.get(n, 0.0)) for n, d in zip(names, depth_body, strict=True)]

    def body_wrenches(self) -> tuple[np.ndarray, np.ndarray]:
        """Contact force (n_bodies, 3) [N] and moment about the world origin [N·m] per body."""
        force = self._body_force.T.copy()
        moment = self._body_moment.T + np.cross(self._body_com, force)
        return force, moment

    def ground_truth(self) -> GroundTruth:
        """The true state at the time of the last observation (one read-only buffer).

        ``contact_forces`` are the period's mean contact force per body (its contact
        impulse over the period divided by ``dt``), like a force plate read through an
        anti-aliasing filter: a sample of the last substep alone would catch a stiff
        impact at a random phase, and its peaks would depend on the substep. The CoPs,
        penetrations and the F/T readings are those of the last substep.
        """
        nq, nv, nj, n_b = self.nq, self.nv, self.nj, self._n_b
        buf = np.empty(self._gt_size)
        _k.ground_truth(
            self._kP, self._f, self._body_starts, self._flat, self._impulse / self.dt, self._kST,
            self.kin.oR[1], self._role_rot[self._torso], self._role_pos, self._q, self._v,
            self._tau, buf,
        )  # fmt: skip
        buf.flags.writeable = False
        o = nq + nv
        b = o + 36 + nj  # per-body blocks
        names = self._body_names
        depth_body = self._with_plates(buf[b + 6 * n_b : b + 7 * n_b].tolist())
        return GroundTruth(
            t=self.t,
            q=buf[:nq],
            v=buf[nq:o],
            base_position=buf[:3],
            base_orientation=buf[o + 18 + nj : o + 27 + nj].reshape(3, 3),
            base_linear_velocity=buf[o : o + 3],
            base_angular_velocity=buf[o + 3 : o + 6],
            com=buf[o + 6 : o + 9],
            com_velocity=buf[o + 9 : o + 12],
            momentum=buf[o + 12 : o + 18],
            torso_orientation=buf[o + 27 + nj : o + 36 + nj].reshape(3, 3),
            contact_forces=dict(zip(names, buf[b : b + 3 * n_b].reshape(n_b, 3), strict=True)),
            contact_cops=dict(
                zip(names, buf[b + 3 * n_b : b + 6 * n_b].reshape(n_b, 3), strict=True)
            ),
            penetration=max(depth_body),
            penetration_by_body=dict(zip(names, depth_body, strict=True)),
            joint_torques=buf[o + 18 : o + 18 + nj],
            frames=dict(zip(self._roles, buf[b + 7 * n_b :].reshape(-1, 3), strict=True)),
            action_forces={k: frozen_array(f) for k, f in self._action_force.items()},
        )
