"""The built-in penalty-contact simulator of a position-controlled humanoid, on Pinocchio.

Physics (one substep of length ``h = config.substep`` <= 1 ms):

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

Layout and cost: every contact point is a column of (3, n) arrays. Two implementations
of the substep, chosen by ``SimConfig.kernel``: ``"numba"`` (default) runs the work
between the Pinocchio calls in compiled kernels (:mod:`wbcomp.sim._kernels`: servo,
points, twists, terrain, forces, implicit step, free-flyer integration, sensors) reading
Pinocchio's joint placements and twists through numpy views of ``data.oMi``/``data.v``;
``"numpy"`` is the reference, one numpy call per operation on all points (no Python loop
over points or axes) and one frame placement per contact body near the ground. The
Pinocchio calls per substep are one ``computeJointJacobians`` and one ``ccrba`` (numpy:
and ``integrate``), plus ``rnea`` when torques are checked. Bodies whose lowest point is
more than ``activation_margin`` above the terrain are not refreshed (their points cannot
touch it before the next check, two periods later). The torque-saturated active-set
solve (rare: falls, overloads) is numpy in both.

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

import ctypes
import warnings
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
from ._fast import MINUS_ONE, NAN, ONE, TINY, ZERO, all_true, any_true
from ._fast import count_nonzero as _count_nonzero
from ._fast import scalar as _scalar
from ._fast import solve as _solve
from .actions import Action, ActionConfig, make_action
from .contact import ContactConfig, ContactModel
from .mujoco.config import MujocoConfig
from .sensors import SensorModel, SensorsConfig
from .servo import Servo, ServoConfig
from .terrain import Terrain, TerrainConfig

__all__ = ["ContactSimulator", "SimConfig", "resolve_frame"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_LOCAL = pin.ReferenceFrame.LOCAL


def _cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors, written out (np.cross is slow on 3-vectors)."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def _frozen(x: np.ndarray) -> np.ndarray:
    """Mark an array this module just created (and shares with nobody) read-only."""
    x.flags.writeable = False
    return x


_NUMBA_WARNED = False  # one warning per process when numba cannot be used


def _address(x: np.ndarray) -> int:
    return int(x.__array_interface__["data"][0])


def _placements_view(data: Any, njoints: int) -> np.ndarray | None:
    """A (njoints, 12) float view of ``data.oMi`` (rotation column-major, translation).

    Pinocchio stores the joint placements as one contiguous vector of SE3 (9 + 3
    doubles each); the view lets the kernels read them without a Python call per joint.
    Returns ``None`` if the memory layout is not that one (checked joint by joint).
    """
    base = _address(data.oMi[0].rotation)
    for j in range(njoints):
        rot, trans = data.oMi[j].rotation, data.oMi[j].translation
        if (
            _address(rot) != base + 96 * j
            or _address(trans) != base + 96 * j + 72
            or rot.strides != (8, 24)
            or trans.strides != (8,)
        ):
            return None
    view = np.ctypeslib.as_array((ctypes.c_double * (12 * njoints)).from_address(base))
    view = view.reshape(njoints, 12)
    for j in range(njoints):
        if not (
            np.array_equal(view[j, :9].reshape(3, 3, order="F"), data.oMi[j].rotation)
            and np.array_equal(view[j, 9:], data.oMi[j].translation)
        ):
            return None  # pragma: no cover
    return view


def _velocities_view(data: Any, njoints: int) -> np.ndarray | None:
    """A (njoints, 6) float view of ``data.v`` (joint twists: linear, angular), or ``None``."""
    base = _address(data.v[0].linear)
    for j in range(njoints):
        lin, ang = data.v[j].linear, data.v[j].angular
        if _address(lin) != base + 48 * j or _address(ang) != base + 48 * j + 24:
            return None
    view = np.ctypeslib.as_array((ctypes.c_double * (6 * njoints)).from_address(base))
    return view.reshape(njoints, 6)


#: Which contact body lies below which F/T sensor role.
FT_BODIES = {"l_ft": "l_sole", "r_ft": "r_sole"}


@dataclass(frozen=True)
class SimConfig(ConfigBase):
    """Simulator settings.

    Attributes:
        dt: [s] control period (one :meth:`ContactSimulator.step`); BHR-6P: 0.004.
        substep: [s] internal integration step, <= 0.001, dividing ``dt``.
        gravity: [m/s²] magnitude of gravity (along −z).
        servo: Joint servo model.
        contact: Contact and friction parameters.
        command_delay: Control periods between a command and its application (control
            latency); the posture at reset is held meanwhile.
        max_speed: [m/s] base speed above which the simulation is declared diverged.
        activation_margin: [m] a contact body whose lowest point is higher than this
            above the highest terrain point is skipped for the next two control periods
            (a speed-up; it would need a speed > margin / (2 dt) to hit the ground).
        kernel: Implementation of the substep: ``"numba"`` (default; compiled kernels of
            :mod:`wbcomp.sim._kernels`, several times faster) or ``"numpy"`` (the
            reference implementation). Both integrate the same equations; they differ by
            rounding (summation order), about 1e-12 relative after one period. Without
            numba installed (or with ``NUMBA_DISABLE_JIT=1``, which would interpret the
            kernels, slower than numpy), ``"numba"`` falls back to ``"numpy"`` with one
            warning.
        backend: The plant: ``"builtin"`` (this simulator) or ``"mujoco"``
            (:class:`wbcomp.sim.mujoco.MujocoBackend`); ``dt``, ``gravity``, ``servo``,
            ``command_delay`` and ``max_speed`` apply to both, ``substep``, ``contact``,
            ``activation_margin`` and ``kernel`` to the built-in one only.
        mujoco: MuJoCo's options (used with ``backend: mujoco``).
    """

    dt: Annotated[float, Positive] = 0.004
    substep: Annotated[float, Range(0.0, 0.001, lo_open=True)] = 0.001
    gravity: Annotated[float, NonNegative] = 9.81
    servo: ServoConfig = field(default_factory=ServoConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    command_delay: Annotated[int, NonNegative] = 0
    max_speed: Annotated[float, Positive] = 50.0
    activation_margin: Annotated[float, Positive] = 0.05
    kernel: Literal["numba", "numpy"] = "numba"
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


class ContactSimulator(Backend):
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
        self.config = config if config is not None else SimConfig()
        cfg = self.config
        self.dt = cfg.dt
        self._h = cfg.substep
        self._h0 = _scalar(cfg.substep)  # the substep as a 0-d array (see _scalar)
        self._dt0 = _scalar(cfg.dt)
        self._n_sub = cfg.n_substeps
        # Offsets i h of the substeps along the commanded line (i = 0..n), as 0-d arrays
        # holding exactly the Python products i * h.
        self._ih = [_scalar(i * cfg.substep) for i in range(self._n_sub + 1)]
        self._ih_f = [i * cfg.substep for i in range(self._n_sub + 1)]
        self.seed = int(seed)
        self.terrain = terrain if isinstance(terrain, Terrain) else Terrain(terrain)
        self._flat = self.terrain.flat
        self._ground = float(self.terrain.config.ground_height)

        self.model = pin.Model(robot.model)
        self.model.gravity.linear = np.array([0.0, 0.0, -cfg.gravity])
        self.data = self.model.createData()
        model = self.model
        self.nq, self.nv, self.nj = model.nq, model.nv, model.nv - 6
        self.mass = float(pin.computeTotalMass(model))
        self._mass0 = _scalar(self.mass)
        self._g = np.array([0.0, 0.0, -cfg.gravity])
        self._impact_force = 0.5 * self.mass * cfg.gravity  # net upward force of 1.5 m g
        self._weight = self.mass * self._g

        self.servo = Servo(cfg.servo, robot.q_min, robot.q_max, robot.v_max, robot.tau_max)
        self._tau_watch = self.TORQUE_WATCH * self.servo.tau_max
        self._tau_limit_tol = self.servo.tau_max * (1.0 + 1e-9)
        self._base_dofs = np.arange(6)
        self._upper = np.triu(np.ones((self.nv, self.nv), dtype=bool))
        self._strict_lower = ~self._upper

        # Contact bodies, then the frames external actions hook onto.
        bodies = tuple(robot.contact_bodies)
        self.contact = ContactModel(bodies, cfg.contact)
        self._project_cone = bool(cfg.contact.project_cone)
        self.actions: tuple[Action, ...] = tuple(
            a if isinstance(a, Action) else make_action(a, resolve_frame(robot, a.frame))
            for a in actions
        )
        names = [a.name for a in self.actions]
        if len(set(names)) != len(names):
            raise ParameterError("actions", names, "action names must be unique")
        self._body_names = tuple(b.name for b in bodies)
        self._body_fids = [self._frame_id(b.frame) for b in bodies]
        self._action_fids = [self._frame_id(a.frame) for a in self.actions]
        fids = self._body_fids + self._action_fids
        n_b, n_f = len(bodies), len(fids)
        n_pts = self.contact.n_points
        self._n_b = n_b
        # Block matrix: world points (3, n) = [R_b | p_b] stack (3, 4 n_b) @ _pblk.
        self._pblk = np.zeros((4 * n_b, n_pts))
        starts = []
        start = 0
        for b, body in enumerate(bodies):
            pts = np.asarray(body.points, dtype=float).reshape(-1, 3)
            sl = slice(start, start + pts.shape[0])
            self._pblk[4 * b : 4 * b + 3, sl] = pts.T
            self._pblk[4 * b + 3, sl] = 1.0
            starts.append(start)
            start = sl.stop
        self._body_starts = np.array(starts)
        self._stack = np.zeros((3, 4 * n_b))
        # Frame -> point selection (n_frames, n) and dof support mask (n_joints, n_frames).
        self._select = np.zeros((n_f, n_pts))
        self._select[self.contact.body_index, np.arange(n_pts)] = 1.0
        mask = np.zeros((self.nv, n_f))
        for b, fid in enumerate(fids):
            joint = model.frames[fid].parentJoint
            for j in model.supports[joint]:
                if j == 0:
                    continue
                jm = model.joints[j]
                mask[jm.idx_v : jm.idx_v + jm.nv, b] = 1.0
        self._mask = mask
        # G_i = [I; [r_i]x] (6 x 3) of every point, as one matmul: G (18, n) = L @ [r; 1].
        lmat = np.zeros((18, 4))
        for k in range(3):
            lmat[k * 3 + k, 3] = 1.0  # rows 0..2: identity
        skew_terms = {  # [r]x[row, k] = sign * r[axis]
            (0, 1): (-1.0, 2), (0, 2): (1.0, 1),
            (1, 0): (1.0, 2), (1, 2): (-1.0, 0),
            (2, 0): (-1.0, 1), (2, 1): (1.0, 0),
        }  # fmt: skip
        for (row, k), (sign, axis) in skew_terms.items():
            lmat[(3 + row) * 3 + k, axis] = sign
        self._lmat = lmat
        self._rh = np.ones((4, n_pts))
        self._gt_buf = np.empty((6, 3, n_pts))
        self._vel_buf = np.empty((3, n_pts))
        self._wrenches = np.zeros((6, n_f))
        self._action_wrench_com = np.zeros((6, len(self.actions)))
        # Λ, X_c and a work matrix in one (3, 6, 6) array (the kernels' MATS).
        self._mats = np.zeros((_k.N_MATS, 6, 6))
        self._lam = self._mats[_k.M_LAM]
        self._lam[:3, :3] = self.mass * np.eye(3)
        self._xc = self._mats[_k.M_XC]
        self._xc[...] = np.eye(6)
        self._active = list(range(n_b))

        frames = robot.frames.as_dict()
        self._role_fids = {role: self._frame_id(name) for role, name in frames.items()}
        # Role frames from their parent joints' placements in one matmul:
        # positions (3, n_roles) = [R_j | p_j] stack (3, 4 n_joints) @ _role_blk.
        self._roles = tuple(self._role_fids)
        parents: list[int] = [1]  # the floating base first
        for fid in self._role_fids.values():
            joint = int(model.frames[fid].parentJoint)
            if joint not in parents:
                parents.append(joint)
        self._role_joints = parents
        self._jstack = np.zeros((3, 4 * len(parents)))
        self._role_blk = np.zeros((4 * len(parents), len(self._roles)))
        # role -> (R_world_parent, a (3, 3) view into the stack; R_parent_frame)
        self._role_rot: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        for r, (role, fid) in enumerate(self._role_fids.items()):
            frame = model.frames[fid]
            u = parents.index(int(frame.parentJoint))
            self._role_blk[4 * u : 4 * u + 3, r] = frame.placement.translation
            self._role_blk[4 * u + 3, r] = 1.0
            rot_parent = self._jstack[:, 4 * u : 4 * u + 3]
            self._role_rot[role] = (rot_parent, frame.placement.rotation.copy())
        self._role_pos = np.zeros((3, len(self._roles)))
        self._ft_role = {sensor: self._roles.index(sensor) for sensor in FT_BODIES}
        self._ft_fids = {s: self._frame_id(frames[s]) for s in FT_BODIES}
        self._ft_body = {}
        for sensor, body in FT_BODIES.items():
            if body not in self._body_names:
                raise ParameterError("robot.contact_bodies", self._body_names, f"needs {body!r}")
            self._ft_body[sensor] = self._body_names.index(body)
        self._imu_fid = self._frame_id(frames["imu"])
        self._torso_fid = self._frame_id(frames["torso"])

        self._sensor_config = sensors
        self.sensors = SensorModel(sensors, cfg.dt, self.nj, self.seed)
        # Views of the centroidal map in self.data (Pinocchio updates them in place).
        self._ag: np.ndarray = self.data.Ag
        self._agj: np.ndarray = self._ag[:, 6:]
        self._agb: np.ndarray = self._ag[:, :6]
        # References into self.data that Pinocchio updates in place: the CoM (a view of
        # data.com[0]) and the centroidal composite inertia (data.Ig); reading them
        # through these saves the per-call conversions of ``data.com[0]`` / ``data.Ig``.
        self._com_view: np.ndarray = self.data.com[0]
        self._ig = self.data.Ig
        self._jac: np.ndarray = self.data.J  # (a view, updated in place like Ag)
        self._lam_inertia = self._lam[3:, 3:]  # the I_G block of Λ (a view)
        # Placements without SE3 objects: Pinocchio updates data.oMf / data.oMi in place,
        # and numpy views of their rotations and translations follow (a .homogeneous
        # per body costs ~3x more). Per contact body: (stack R block, stack p column,
        # R_world_body view, p_world_body view, frame id).
        data = self.data
        self._body_views = [
            (
                self._stack[:, 4 * b : 4 * b + 3],
                self._stack[:, 4 * b + 3],
                data.oMf[fid].rotation,
                data.oMf[fid].translation,
                fid,
            )
            for b, fid in enumerate(self._body_fids)
        ]
        # The role joints' [R | p] blocks, concatenated into _jstack in one call.
        self._joint_pieces: list[np.ndarray] = []
        for joint in self._role_joints:
            self._joint_pieces += [data.oMi[joint].rotation, data.oMi[joint].translation[:, None]]
        # Whether data.oMi holds the joint placements at self._q (ccrba at the end of each
        # substep computes them; computeJointJacobians then needs no second pass).
        self._placements_at_q = False
        # State (set by reset).
        self._q: np.ndarray = np.zeros(self.nq)
        self._v: np.ndarray = np.zeros(self.nv)
        self._momentum: np.ndarray = np.zeros(6)
        self._f: np.ndarray = np.zeros((3, n_pts))
        self._g3: np.ndarray = np.zeros((6, 3, n_pts))
        self._watch: bool = False
        self._sat: np.ndarray = np.zeros(self.nj, dtype=bool)
        self._tau_sign: np.ndarray = np.ones(self.nj)
        self._cmd: np.ndarray = np.zeros(self.nj)
        self._any_sat = False
        self._saturated: np.ndarray = np.zeros(self.nj, dtype=bool)
        self.active_set_fallbacks = 0
        self._reset_done = False
        self._kinematics_done = False
        self._use_numba = cfg.kernel == "numba" and self._init_kernels()
        self.reset()
        self._reset_done = False

    # ------------------------------------------------------------------ helpers
    def _frame_id(self, name: str) -> int:
        if not self.model.existFrame(name):
            raise FrameError(name, [f.name for f in self.model.frames])
        return int(self.model.getFrameId(name))

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return self._k * self.dt

    @property
    def q(self) -> np.ndarray:
        """Current configuration (nq,) (a copy)."""
        return self._q.copy()

    @property
    def v(self) -> np.ndarray:
        """Current velocity (nv,) (a copy)."""
        return self._v.copy()

    @property
    def kernel(self) -> str:
        """The substep implementation in use: ``"numba"`` or ``"numpy"`` (see SimConfig)."""
        return "numba" if self._use_numba else "numpy"

    @property
    def body_names(self) -> tuple[str, ...]:
        """Contact body names, in the order of the per-body outputs."""
        return self._body_names

    @property
    def saturated(self) -> np.ndarray:
        """(n_joints,) joints whose torque limit was reached since the last reset."""
        return self._saturated.copy()

    # ------------------------------------------------------------------ dynamics core
    def _centroidal(self, q: np.ndarray, v: np.ndarray) -> None:
        """Centroidal quantities at ``q``: A_G, locked inertia Λ, CoM, transport X_c."""
        data = self.data
        pin.ccrba(self.model, data, q, v)  # updates the views self._ag, self._agj in place
        self._lam_inertia[...] = self._ig.inertia
        c = self._com_view.copy()
        self._com = c
        # Spatial velocity at the origin -> at the CoM (v_c = v_o - [c]x w).
        c0, c1, c2 = c.tolist()
        xc = self._xc
        xc[0, 4], xc[0, 5], xc[1, 3] = c2, -c1, -c2
        xc[1, 5], xc[2, 3], xc[2, 4] = c0, c1, -c0

    def _joint_jacobians(self) -> None:
        """``computeJointJacobians`` at ``self._q`` (data.J and the joint placements).

        When the placements at ``self._q`` are already in ``self.data`` (the substep's
        final ``ccrba`` computed them with the same formula), only the Jacobian pass runs.
        ``self.data`` is the simulator's own: Pinocchio calls on it from outside at another
        configuration between two steps would make that shortcut wrong (call
        :meth:`reset`, which clears it).
        """
        if self._placements_at_q:
            pin.computeJointJacobians(self.model, self.data)
        else:
            pin.computeJointJacobians(self.model, self.data, self._q)

    def _refresh_bodies(self, bodies: Sequence[int]) -> None:
        """Placements of the listed contact bodies into the stack (kinematics done)."""
        model, data, views = self.model, self.data, self._body_views
        for b in bodies:
            rot, pos, R_world_body, p_world_body, fid = views[b]
            pin.updateFramePlacement(model, data, fid)  # into data.oMf[fid], seen by the views
            rot[...] = R_world_body
            pos[...] = p_world_body

    def _update_active(self) -> None:
        """Choose the contact bodies close enough to the terrain to touch it this period."""
        if self._use_numba:
            _k.update_active(self._kP, self._kPI, self._omi, self._kstarts, self._kthreshold)
        else:
            self._update_active_numpy()

    def _update_active_numpy(self) -> None:
        """:meth:`_update_active` in numpy (refreshes every body's placement)."""
        self._refresh_bodies(range(self._n_b))
        z = self._stack[2] @ self._pblk
        lowest = np.minimum.reduceat(z, self._body_starts)
        near = lowest < self.terrain.max_height + self.config.activation_margin
        self._active = [int(b) for b in np.flatnonzero(near)]

    def _actions_wrench(self, t: float, twists: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Force and moment about the CoM of the actions; their columns in _wrenches."""
        model, data = self.model, self.data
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
            oMf = pin.updateFramePlacement(model, data, self._action_fids[a])
            rot = oMf.rotation
            p = oMf.translation + rot @ action.offset
            omega = twists[3:, col]
            vp = twists[:3, col] + _cross3(omega, p - c)  # twists are at the CoM
            fa, ta = action.wrench(t, p, rot, vp, omega)
            fa = np.asarray(fa, dtype=float)
            m_origin = ta + _cross3(p, fa)
            force = force + fa
            moment = moment + ta + _cross3(p - c, fa)
            w[:3, col] = fa
            w[3:, col] = m_origin
            self._action_wrench_com[:3, a] = fa
            self._action_wrench_com[3:, a] = ta + _cross3(p - c, fa)
            self._action_force[action.name] = fa.copy()
        return force, moment

    def _aggregate(self, generalized: bool) -> None:
        """Per-body wrenches of the point forces; generalized forces J^T w if asked."""
        if self._use_numba:
            _k.aggregate(
                self._f, self._kG3, self._kPI, self._kST, self._mats, self._kbody_force,
                self._kbody_moment, self._wrenches, self._jac, self._kmask, self._kgen,
                generalized,
            )  # fmt: skip
            self._body_force, self._body_moment = self._kbody_force, self._kbody_moment
            self._body_com = self._kST[_k.S_BCOM : _k.S_BCOM + 3]
            self._gen_force = self._kgen
        else:
            self._aggregate_numpy(generalized)

    def _aggregate_numpy(self, generalized: bool) -> None:
        """:meth:`_aggregate` in numpy."""
        f = self._f
        sel = self.contact.sum_by_body
        body_force = f @ sel  # (3, n_b)
        g3 = self._g3
        body_moment = np.add.reduce(g3[3:] * f[None], axis=1) @ sel  # about the CoM
        self._body_force, self._body_moment, self._body_com = body_force, body_moment, self._com
        if generalized:
            n_b = self._n_b
            w = self._wrenches
            w[:3, :n_b] = body_force
            w[3:, :n_b] = body_moment - self._xc[:3, 3:] @ body_force  # + c x F: about origin
            self._gen_force = np.add.reduce((self._jac.T @ w) * self._mask, axis=1)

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
        that same ``rnea`` call (:meth:`_base_coupling`). Without it the torques are off
        by up to half an actuator limit in walk_uneven and a third in fall_forward.
        ``momentum_base=False``: ``v_new`` already satisfies the full base rows (the
        saturated solve).
        """
        self._aggregate(generalized=True)
        vdot = (v_new - self._v) / self._h0
        tau = pin.rnea(self.model, self.data, self._q, self._v, vdot)
        gen = self._gen_force
        if momentum_base:
            return np.asarray(tau[6:] - gen[6:] - self._base_coupling(tau[:6] - gen[:6]))
        return np.asarray(tau[6:] - gen[6:])

    def _base_coupling(self, r_b: np.ndarray) -> np.ndarray:
        """``M_jb M_bb⁻¹ r_b`` (n_joints,) for a base-row residual ``r_b`` (base frame) at ``q``.

        From the centroidal map at ``q`` (``A_G = X* M_b·`` with ``X*`` the wrench
        transform from the base frame to the CoM, world axes): ``δ = A_Gb⁻¹ X* r_b`` is
        ``M_bb⁻¹ r_b`` and ``M_jb δ = A_Gjᵀ X*⁻ᵀ δ`` (``X*⁻ᵀ`` the twist transform).
        """
        if self._use_numba:
            out = np.empty(self.nj)
            _k.base_coupling(self._omi, self._com, self._ag, r_b, self._mats[_k.M_WORK], out)
            return out
        oMb = self.data.oMi[1]  # the base placement at q (the substep's kinematics)
        rot = oMb.rotation
        arm = oMb.translation - self._com  # base origin - CoM
        f = rot @ r_b[:3]
        u = np.concatenate((f, rot @ r_b[3:] + _cross3(arm, f)))
        delta = _solve(self._agb, u)
        omega = rot @ delta[3:]
        twist = np.concatenate((rot @ delta[:3] + _cross3(arm, omega), omega))
        return np.asarray(twist @ self._agj)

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
            watch = self._watch = bool(_count_nonzero(np.abs(tau) > self._tau_watch))
        if not watch:
            return tau, None
        if tau is None:
            tau = self._joint_torques(v_new)
        over = np.abs(tau) > servo.tau_max
        if not _count_nonzero(over):
            return tau, None
        self._tau_sign = np.where(tau > ZERO, ONE, MINUS_ONE)
        return tau, over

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
        # np.triu(M) + np.triu(M, 1).T (the same where()s, with masks made once)
        m_full = data.M
        mass = np.where(self._upper, m_full, ZERO)
        mass += np.where(self._strict_lower, m_full.T, ZERO)
        g3 = self._g3
        n_pts = g3.shape[2]
        sel = self.contact.sum_by_body
        body_force = f @ sel
        body_moment = np.add.reduce(g3[3:] * f[None], axis=1) @ sel
        wn = gain_n - gain_t
        gn = g3[:, 2, :] if normal is None else np.add.reduce(g3 * normal[None], axis=1)
        kpts = np.einsum("rki,ski->rsi", g3 * gain_t, g3) + gn[:, None] * (gn * wn)[None]
        kbody = kpts.reshape(36, n_pts) @ sel
        kbody = np.ascontiguousarray(kbody.T).reshape(-1, 6, 6)  # (n_b, 6, 6), per body
        loaded = np.flatnonzero(body_force.any(axis=0)).tolist()  # NaN counts as loaded
        wrenches = [np.concatenate((body_force[:, b], body_moment[:, b])) for b in loaded]
        return mass, wn, kbody, loaded, wrenches

    def _saturated_step(
        self,
        sat: np.ndarray,
        v_star: np.ndarray,
        a0: np.ndarray,
        jc: np.ndarray,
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
        A saturated joint whose solved rate passes its velocity limit is stopped at it:
        its row is replaced by that prescribed acceleration and the rest re-solved
        (joints only added, at most once each); the stop's reaction is not an actuator
        torque (the servo's velocity limit holds like the hard stops hold the range, as
        before; without it, torque-driven arms under hand impacts were back-driven at
        over 100 rad/s and the fall simulation blew up).
        ``setup`` is :meth:`_saturated_setup` of this substep.

        Returns:
            ``(v_new (nv,), corrected point forces (3, n))``.
        """
        mass, wn, kbody, loaded, wrenches = setup
        q, v = self._q, self._v
        idx_s = np.flatnonzero(sat)
        x = np.concatenate((self._base_dofs, 6 + idx_s))
        a_u = a0.copy()
        a_u[6 + idx_s] = 0.0
        bias = pin.rnea(self.model, self.data, q, v, a_u)
        g3 = self._g3
        jx = jc[:, x]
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
        mat = mass.take(x, 0).take(x, 1) + self._h0 * kx
        xdd = _solve(mat, rhs)
        v_new = v_star.copy()
        v_new[x] = v_x + self._h0 * xdd
        if self.servo.limit_velocity and idx_s.size:
            # A saturated joint driven past its velocity limit stops at the limit (like a
            # hard stop, on the rate): its row becomes that prescribed acceleration and
            # the base and the other saturated joints are solved again with it.
            vmax = self.servo.v_max[idx_s]
            v_s = v_new[6 + idx_s]
            fast = np.abs(v_s) > vmax
            clamped = np.zeros(idx_s.size, dtype=bool)
            while _count_nonzero(fast):
                rows = 6 + np.flatnonzero(fast)
                clamped |= fast
                target = np.where(v_s[fast] > ZERO, vmax[fast], -vmax[fast])
                mat[rows] = 0.0
                mat[rows, rows] = 1.0
                rhs[rows] = (target - v_x[rows]) / self._h0
                xdd = _solve(mat, rhs)
                v_new[x] = v_x + self._h0 * xdd
                v_s = v_new[6 + idx_s]
                fast = (np.abs(v_s) > vmax * (1.0 + 1e-12)) & ~clamped
        dtw = (jx * (v_new[x] - v_star[x])) @ mask_x  # twist change of every frame at the CoM
        dv = np.add.reduce(g3 * (dtw @ self._select)[:, None, :], axis=0)
        f = f - gain_t * dv
        if normal is None:
            f[2] -= wn * dv[2]
        else:
            f -= (wn * np.add.reduce(dv * normal, axis=0)) * normal
        return v_new, f

    def _saturated_solve(
        self,
        sat: np.ndarray,
        v_star: np.ndarray,
        jc: np.ndarray,
        f_star: np.ndarray,
        gain_n: np.ndarray,
        gain_t: np.ndarray,
        normal: np.ndarray | None,
        points: np.ndarray,
        fn: np.ndarray,
        wrench: np.ndarray,
        gf: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool, np.ndarray]:
        """The torque-saturated substep (numpy, both kernels): active set on ``sat``.

        The torque limits are a complementarity problem on the linearised substep
        (:meth:`_saturated_step`): a free joint follows the servo's demand ``a0`` with
        ``|τ| ≤ τ_max``; a saturated one gets ``τ = ±τ_max`` and falls short of its demand
        in the direction of that torque. Its matrix (the joint block of
        ``(M + h JᵀCJ)⁻¹``'s Schur complement) is positive definite, and the torques
        checked (inverse dynamics of the solve) are exactly the solve's, so the active
        set is consistent: every iteration adds the free joints above their limit and
        drops the saturated ones that would overshoot their demand, until neither is
        left. The demand is the servo's acceleration *after* its velocity limits and
        hard stops. A saturated joint that the solve would drive past its velocity limit
        is held at the limit rate (:meth:`_saturated_step`: a stop on the rate, solved
        with the base and the other joints); its actuator torque stays at the limit.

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
        of a hard stop or of the rate stop is not an actuator torque.

        Sets ``self._f`` (the corrected forces), ``self._tau_sign`` and ``self._saturated``.

        Returns:
            ``(v_new, q_joints_new, momentum, sat, any_sat, tau)``.
        """
        q, v, servo = self._q, self._v, self.servo
        v_star = v_star.copy()
        v_star[:6] = v[:6]  # the trial forces' linearisation point (not a base re-solve)
        a0 = (v_star - v) / self._h0  # the servo's demand after its velocity limits, stops
        a0[:6] = 0.0
        a0_j = a0[6:]
        tol = self._tau_limit_tol
        setup = self._saturated_setup(f_star, gain_n, gain_t, normal)
        pivots = self.ACTIVE_SET_ITERATIONS
        no_release = np.zeros(self.nj, dtype=bool)
        for it in range(pivots + self.nj + 1):
            if it == pivots:
                self.active_set_fallbacks += 1  # from now on the set only grows
            v_new, f = self._saturated_step(sat, v_star, a0, jc, f_star, gain_t, normal, setup)
            self._f = f
            tau = self._joint_torques(v_new, momentum_base=False)
            over = (np.abs(tau) > tol) & ~sat
            if it < pivots:
                a_sat = (v_new[6:] - v[6:]) / self._h0
                release = sat & (self._tau_sign * (a_sat - a0_j) > ZERO)
            else:
                release = no_release
            if not (_count_nonzero(over) or _count_nonzero(release)):
                break
            sign = np.where(tau > ZERO, ONE, MINUS_ONE)
            self._tau_sign = np.where(over, sign, self._tau_sign)
            sat = (sat | over) & ~release
        else:  # pragma: no cover - the grow-only phase ends by n_joints additions
            raise SimulationError(f"torque-limit active set did not end at t={self.t:.4f} s")
        any_sat = bool(_count_nonzero(sat))
        tau[sat] = self._tau_sign[sat] * servo.tau_max[sat]  # (the solve's, exactly)
        self._saturated |= sat
        if self._project_cone and _count_nonzero(fn):
            projected = self.contact.project_cone(self._f, points, normal)
            if projected is not None:  # (the joint rates keep the unprojected solve)
                self._f = projected
                # The body wrenches (ground truth, F/T sensors) of the forces that act: the
                # last aggregation (in _joint_torques) was of the unprojected ones.
                self._aggregate(generalized=False)
        # Momentum by Newton-Euler with the corrected forces (exact, as above); the
        # base velocity follows from it and the joint rates.
        momentum = wrench - gf @ f_star.ravel() + gf @ self._f.ravel()
        momentum = self._momentum + self._h0 * momentum
        vj = v_new[6:]
        qj = q[7:] + self._h0 * vj
        if servo.limit_position:  # the stops first: the base moves with the joints' final rates
            qj, vj = servo.stop(qj, vj)
            v_new[6:] = vj
        v_new[:6] = _solve(self._agb, momentum - self._agj @ v_new[6:])
        return v_new, qj, momentum, sat, any_sat, tau

    def _substep(
        self,
        r: np.ndarray,
        r_dot: np.ndarray,
        r_next: np.ndarray,
        t: float,
        last: bool,
        first: bool = False,
    ) -> None:
        h = self._h
        model = self.model
        q, v = self._q, self._v
        servo = self.servo
        watch = self._watch
        # 1. Joints follow the servo (what it would do without torque limits).
        q_j, v_j = q[7:], v[6:]
        if servo.ideal:
            qj, vj = servo.track(q_j, r_next, h)
            acc = None
        else:
            acc = servo.acceleration(q_j, v_j, r, r_dot)
            qj, vj = servo.integrate(q_j, v_j, acc, h)
        v_star = np.concatenate((v[:6], vj))
        dvj = vj - v_j
        agj_dvj = self._agj @ dvj
        # 2. Kinematics at q: contact points, their velocities with the new joint rates.
        if self._kinematics_done:  # step() just computed them at this q
            self._kinematics_done = False
        else:
            self._joint_jacobians()
            self._refresh_bodies(self._active)
        points = self._stack @ self._pblk
        c = self._com
        rh = self._rh
        np.subtract(points, c[:, None], out=rh[:3])
        g18 = self._lmat @ rh
        n_pts = points.shape[1]
        g3 = g18.reshape(6, 3, n_pts)
        gf = g18.reshape(6, 3 * n_pts)
        self._g3 = g3
        jc = self._xc @ self._jac  # twists at the CoM per unit joint velocity
        twists = (jc * v_star) @ self._mask  # of every frame, at the CoM
        # point velocities v_i = G_iᵀ twist (into buffers: vel is read by the contact model only)
        np.multiply(g3, (twists @ self._select)[:, None, :], out=self._gt_buf)
        vel = np.add.reduce(self._gt_buf, axis=0, out=self._vel_buf)
        if self._flat:
            f_star, fn, gains = self.contact.forces_flat(points, vel, self._ground, h)
            normal = None
            if last:  # only the observation and the ground truth read it
                self._depth = self._ground - points[2]
            gain_t, gain_n = gains[0], gains[2]
        else:
            depth, normal = self.terrain.penetration_columns(points)
            f_star, fn, gain_n, gain_t = self.contact.forces(points, vel, depth, normal, h)
            self._depth = depth
        self._fn, self._points, self._normal = fn, points, normal
        wrench = gf @ f_star.ravel()
        wrench[:3] += self._weight
        if self.actions:  # evaluated mid-substep, held over it
            fa, ma = self._actions_wrench(t + 0.5 * h, twists)
            wrench[:3] += fa
            wrench[3:] += ma
        if not watch and servo.limit_torque and wrench[2] > self._impact_force:
            # An impact (contact force > 1.5 m g): watch the torques from now on.
            watch = self._watch = True
        sat = self._sat
        any_sat = self._any_sat
        tau = None
        if not any_sat:
            # 3. Linearly implicit momentum step: (Λ + h K) Δν = h W − A_Gj Δv_j.
            rhs = self._h0 * wrench - agj_dvj
            f = f_star  # (f_star is this substep's fresh array; the corrections make new ones)
            loaded = _count_nonzero(fn) > 0
            if normal is None and loaded:
                # C_i = diag(b, b, a) in world axes: K = Σ G_i C_i G_iᵀ in one product.
                kmat = (g3 * gains).reshape(6, 3 * n_pts) @ gf.T
                dnu = _solve(self._lam + self._h0 * kmat, rhs)
                f = f_star - gains * (dnu @ gf).reshape(3, n_pts)
            elif loaded:
                wn = gain_n - gain_t
                kmat = (g3 * gain_t).reshape(6, 3 * n_pts) @ gf.T
                gn = g3[:, 2, :] if normal is None else np.add.reduce(g3 * normal[None], axis=1)
                kmat += (gn * wn) @ gn.T
                dnu = _solve(self._lam + self._h0 * kmat, rhs)
                f = f_star - (gain_t * (dnu @ gf).reshape(3, n_pts) + (wn * (dnu @ gn)) * normal)
            else:
                dnu = _solve(self._lam, rhs)
            momentum = self._momentum + self._lam @ dnu + agj_dvj
            if loaded and self._project_cone:
                projected = self.contact.project_cone(f, points, normal)
                if projected is not None:  # momentum from the projected forces
                    momentum = momentum + self._h0 * (gf @ (projected - f).ravel())
                    f = projected
            v_new = v_star
            v_new[:6] = _solve(self._agb, momentum - self._agj @ vj)
            self._f = f
            tau, over = self._check_torques(v_new, first or last, watch)
            if over is not None:
                sat, any_sat = over, True
        if any_sat and acc is not None:
            # 3'. Torque-limited joints solved with the base (active set on S).
            v_new, qj, momentum, sat, any_sat, tau = self._saturated_solve(
                sat, v_star, jc, f_star, gain_n, gain_t, normal, points, fn, wrench, gf
            )
        self._sat = sat
        self._any_sat = any_sat
        self._momentum = momentum
        if last:
            self._tau = self._joint_torques(v_new) if tau is None else tau
        # 4. Positions with the new velocities; centroidal quantities at the new q.
        q_new = pin.integrate(model, q, self._h0 * v_new)
        q_new[7:] = qj
        self._centroidal(q_new, v_new)
        # Base velocity exactly consistent with the momentum at the new q.
        v_new[:6] = _solve(self._agb, self._momentum - self._agj @ v_new[6:])
        self._q, self._v = q_new, v_new
        self._placements_at_q = True

    # ------------------------------------------------------------------ numba kernels
    def _init_kernels(self) -> bool:
        """Arrays of the compiled kernels (:mod:`wbcomp.sim._kernels`); False: use numpy."""
        global _NUMBA_WARNED
        if not _k.AVAILABLE:
            if not _NUMBA_WARNED:
                warnings.warn(
                    f"numba is not available ({_k.IMPORT_ERROR}): the simulator uses its "
                    "numpy kernel (sim.kernel: numpy), several times slower",
                    RuntimeWarning,
                    stacklevel=3,
                )
                _NUMBA_WARNED = True
            return False
        omi = _placements_view(self.data, self.model.njoints)
        vel = _velocities_view(self.data, self.model.njoints)
        if omi is None or vel is None:  # pragma: no cover - another Pinocchio memory layout
            if not _NUMBA_WARNED:
                warnings.warn(
                    "unexpected layout of pinocchio Data.oMi / Data.v: the simulator uses its "
                    "numpy "
                    "kernel (sim.kernel: numpy)",
                    RuntimeWarning,
                    stacklevel=3,
                )
                _NUMBA_WARNED = True
            return False
        model, cfg, contact, servo = self.model, self.config, self.contact, self.servo
        n, nv, nj = contact.n_points, self.nv, self.nj
        h = cfg.substep
        P = np.zeros((_k.N_PROWS, n))
        P[_k.K_N] = contact.stiffness
        P[_k.C_N] = contact.damping
        P[_k.K_T] = contact._kt
        P[_k.C_T] = contact._ct
        P[_k.MU] = contact.friction
        P[_k.INV_KT] = contact._inv_kt
        P[_k.GAIN_N] = contact.damping + h * contact.stiffness  # as ContactModel._set_gains
        P[_k.GAIN_T] = contact._ct + h * contact._kt
        PI = np.zeros((3, n), dtype=np.int64)
        PI[_k.BODY] = contact.body_index
        PI[_k.ACTIVE] = 1
        for b, body in enumerate(self.robot.contact_bodies):
            frame = model.frames[self._body_fids[b]]
            sl = contact.body_index == b
            pts = np.asarray(body.points, dtype=float).reshape(-1, 3).T
            rot, pos = frame.placement.rotation, frame.placement.translation
            P[_k.LOC : _k.LOC + 3, sl] = rot @ pts + pos[:, None]  # in the parent joint
            PI[_k.JOINT, sl] = int(frame.parentJoint)
        JA = np.zeros((_k.N_JROWS, nj))
        JA[_k.QMIN], JA[_k.QMAX], JA[_k.VMAX] = servo.q_min, servo.q_max, servo.v_max
        ST = np.zeros(_k.N_STATE)
        ST[_k.S_WEIGHT : _k.S_WEIGHT + 3] = self._weight
        ST[_k.S_GRAV : _k.S_GRAV + 3] = self._g
        ST[_k.S_H] = h
        ST[_k.S_GROUND] = self._ground
        ST[_k.S_VEPS] = contact._v_eps
        ST[_k.S_KP], ST[_k.S_KD], ST[_k.S_FF] = servo._kp, servo._kd, servo._ff
        ST[_k.S_DT] = cfg.dt
        ST[_k.S_MASS] = self.mass
        terrain = self.terrain
        BX = np.zeros((5, max(terrain._n_boxes, 1)))[:, : terrain._n_boxes].copy()
        BX[_k.B_CX], BX[_k.B_CY] = terrain._cx, terrain._cy
        BX[_k.B_HX], BX[_k.B_HY], BX[_k.B_TOP] = terrain._hx, terrain._hy, terrain._top
        FL = np.zeros(_k.N_FLAGS, dtype=np.int64)
        FL[_k.F_FLAT] = self._flat
        FL[_k.F_ANCHOR] = contact._anchor_model
        FL[_k.F_PROJECT] = self._project_cone
        FL[_k.F_LIMIT_VEL] = servo.limit_velocity
        FL[_k.F_SIDE] = terrain._side
        n_f = self._wrenches.shape[1]
        self._kP, self._kPI, self._kJA, self._kST, self._kBX, self._kFL = P, PI, JA, ST, BX, FL
        self._kG3 = np.zeros((6, 3, n))
        self._kJC = np.zeros((6, nv))
        self._kTW = np.zeros((6, n_f))
        self._kmask = np.ascontiguousarray(self._mask)
        self._omi = omi
        self._kvel = vel
        self._kvbufs = (np.zeros(nv), np.zeros(nv))
        self._kbody_force = np.zeros((3, self._n_b))
        self._kbody_moment = np.zeros((3, self._n_b))
        self._kgen = np.zeros(nv)
        self._kthreshold = float(terrain.max_height + cfg.activation_margin)
        self._kstarts = np.ascontiguousarray(self._body_starts, dtype=np.int64)
        # Observation: the role frames from their parent joints, the F/T sensors.
        roles = self._roles
        self._krole_joint = np.array(
            [int(model.frames[self._role_fids[r]].parentJoint) for r in roles], dtype=np.int64
        )
        self._krole_rot_local = np.array(
            [model.frames[self._role_fids[r]].placement.rotation for r in roles]
        )
        self._krole_trans_local = np.array(
            [model.frames[self._role_fids[r]].placement.translation for r in roles]
        )
        self._krole_rot = np.zeros((len(roles), 3, 3))
        self._kbase_rot = np.zeros((3, 3))
        sensors = tuple(FT_BODIES)
        self._kft_names = sensors
        self._kft_body = np.array([self._ft_body[s] for s in sensors], dtype=np.int64)
        self._kft_role = np.array([self._ft_role[s] for s in sensors], dtype=np.int64)
        self._kimu = roles.index("imu")
        self._ktorso = roles.index("torso")
        self._kobs_size = 2 * nj + 6 * len(sensors) + 15
        n_roles, n_b = len(roles), self._n_b
        self._kgt_size = self.nq + nv + 18 + nj + 18 + 7 * n_b + 3 * n_roles
        # Views the rest of the simulator reads (kept bound; see _sync_kernel_state).
        contact.anchors = P[_k.ANC : _k.ANC + 3]
        self._kf = P[_k.FORCE : _k.FORCE + 3]
        self._kargs = (
            P,
            PI,
            self._kG3,
            self._kJC,
            self._kTW,
            self._kmask,
            JA,
            ST,
            self._mats,
            omi,
            self._jac,
            self._ag,
            BX,
            FL,
        )  # fmt: skip  (the kernel's leading arguments, the same objects every substep)
        self._kgf = self._kG3.reshape(6, 3 * n)
        return True

    def _sync_kernel_state(self) -> None:
        """Copy the state :meth:`reset` computed (numpy) into the kernels' arrays."""
        P, ST = self._kP, self._kST
        P[_k.PTS : _k.PTS + 3] = self._points
        P[_k.FORCE : _k.FORCE + 3] = self._f
        P[_k.FN] = self._fn
        P[_k.DEPTH] = self._depth
        if self._normal is not None:
            P[_k.NORMAL : _k.NORMAL + 3] = self._normal
        self._points = P[_k.PTS : _k.PTS + 3]
        self._f = self._kf
        self._fn = P[_k.FN]
        self._depth = P[_k.DEPTH]
        self._normal = None if self._flat else P[_k.NORMAL : _k.NORMAL + 3]
        self._kG3[...] = self._g3
        self._g3 = self._kG3
        ST[_k.S_MOM : _k.S_MOM + 6] = self._momentum
        ST[_k.S_MOMNEW : _k.S_MOMNEW + 6] = self._momentum
        self._momentum = ST[_k.S_MOM : _k.S_MOM + 6]
        ST[_k.S_COM : _k.S_COM + 3] = self._com
        self._com = ST[_k.S_COM : _k.S_COM + 3]
        ST[_k.S_HASPREV] = 0.0  # (the IMU has no previous velocity yet)
        active = np.zeros(self._n_b, dtype=np.int64)
        active[self._active] = 1
        self._kPI[_k.ACTIVE] = active[self.contact.body_index]
        self._aggregate(generalized=True)

    def _substep_numba(self, ih: float, t: float, last: bool) -> None:
        """:meth:`_substep` with the compiled kernels (the servo line is in ``_kJA``)."""
        h = self._h
        model, data = self.model, self.data
        q, v = self._q, self._v
        servo = self.servo
        watch = self._watch
        P, ST = self._kP, self._kST
        bufs = self._kvbufs
        v_new = bufs[0] if bufs[0] is not v else bufs[1]
        if self._kinematics_done:  # step() just computed them at this q
            self._kinematics_done = False
        else:
            self._joint_jacobians()
        any_sat = self._any_sat
        self._f = self._kf
        phase = 1 if (self.actions or any_sat) else 3
        q_new = np.empty(self.nq)  # (written by phase 2)
        args = (q, v, v_new, ih)
        flags = (servo.ideal, servo.limit_position and servo.check_position, last, q_new)
        _k.substep(*self._kargs, *args, phase, *flags)
        wrench = ST[_k.S_WRENCH : _k.S_WRENCH + 6]
        if self.actions:  # evaluated mid-substep, held over it
            fa, ma = self._actions_wrench(t + 0.5 * h, self._kTW)
            wrench[:3] += fa
            wrench[3:] += ma
        if not watch and servo.limit_torque and wrench[2] > self._impact_force:
            watch = self._watch = True
        sat = self._sat
        tau = None
        if not any_sat:
            if phase == 1:
                _k.substep(*self._kargs, *args, 2, *flags)
            tau, over = self._check_torques(v_new, ih == 0.0 or last, watch)
            if over is not None:
                sat, any_sat = over, True
        if any_sat and not servo.ideal:
            normal = None if self._flat else P[_k.NORMAL : _k.NORMAL + 3]
            v_new, qj, momentum, sat, any_sat, tau = self._saturated_solve(
                sat, v_new, self._kJC, P[_k.FSTAR : _k.FSTAR + 3], P[_k.GAINS + 2],
                P[_k.GAINS], normal, P[_k.PTS : _k.PTS + 3], P[_k.FN], wrench, self._kgf,
            )  # fmt: skip
            ST[_k.S_MOMNEW : _k.S_MOMNEW + 6] = momentum
            q_new = pin.integrate(model, q, self._h0 * v_new)
            q_new[7:] = qj
        self._sat = sat
        self._any_sat = any_sat
        if last:
            self._tau = self._joint_torques(v_new) if tau is None else tau
        pin.ccrba(model, data, q_new, v_new)
        _k.finish(self._ig.inertia, self._com_view, self._mats, ST, self._ag, v_new)
        self._q, self._v = q_new, v_new
        self._placements_at_q = True

    def _take_command(self, q_cmd: np.ndarray) -> np.ndarray:
        """The validated command of this period (after the configured command delay).

        Raises:
            SimulationError: Wrong shape or a non-finite entry (named by joint).
        """
        cmd = np.array(q_cmd, dtype=float)
        if cmd.shape != (self.nj,):
            raise SimulationError(f"q_cmd must have shape ({self.nj},), got {cmd.shape}")
        if not all_true(np.isfinite(cmd)):
            bad = [self.robot.joint_names[i] for i in np.flatnonzero(~np.isfinite(cmd))]
            raise SimulationError(f"q_cmd is not finite at t={self.t:.4f} s for {bad}")
        if self.config.command_delay:
            self._cmd_queue.append(cmd)
            cmd = self._cmd_queue.popleft()
        return cmd

    def _step_numba(self, q_cmd: np.ndarray) -> Observation:
        """:meth:`step` with the compiled kernels (same checks and errors)."""
        cmd = self._take_command(q_cmd)
        prev = self._cmd
        JA = self._kJA
        servo = self.servo
        servo.check_position = _k.begin_period(
            self._q, prev, cmd, JA, self._kST, servo.limit_position
        )
        if self._k % 2 == 0:  # bodies far from the ground cannot reach it in 2 periods
            self._joint_jacobians()
            self._update_active()  # every point at q: the first substep needs no more
            self._kinematics_done = True
        h = self._h
        t0 = self._k * self.dt
        n = self._n_sub
        for i in range(n):
            last = i == n - 1
            if servo.ideal:  # the line's point at the end of the substep
                r = cmd if last else prev + self._ih[i + 1] * JA[_k.SLOPE]
                qj, vj = servo.track(self._q[7:], r, h)
                JA[_k.QJ] = qj
                JA[_k.VJ] = vj
            self._substep_numba(self._ih_f[i], t0 + i * h, last)
        self._cmd = cmd
        self._k += 1
        finite, speed, over = _k.end_period(self._q, self._v, self._tau, self._tau_watch)
        if servo.limit_torque:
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
        return self._observe_numba()

    def _observe_numba(self) -> Observation:
        """:meth:`_observe` with the compiled kernel: one fresh buffer, read-only views."""
        pin.forwardKinematics(self.model, self.data, self._q, self._v)
        buf = np.empty(self._kobs_size)
        _k.observe(
            self._omi, self._kvel, self._krole_joint, self._krole_rot_local,
            self._krole_trans_local, self._role_pos, self._krole_rot, self._kbody_force,
            self._kbody_moment, self._kST, self._kft_body, self._kft_role, self._kimu,
            self._kbase_rot, self._q, self._v, buf,
        )  # fmt: skip
        buf.flags.writeable = False  # (the views below inherit it)
        nj = self.nj
        o = 2 * nj
        ft = {}
        for name in self._kft_names:
            ft[name] = (buf[o : o + 3], buf[o + 3 : o + 6])
            o += 6
        rot, gyro, specific = (
            buf[o : o + 9].reshape(3, 3),
            buf[o + 9 : o + 12],
            buf[o + 12 : o + 15],
        )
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
        quat = q[3:7]
        norm = float(np.sqrt(quat @ quat))
        if not norm > 0:
            raise ParameterError("q", q, "base quaternion q[3:7] must be non-zero")
        q[3:7] = quat / norm
        v = np.zeros(self.nv) if v is None else np.array(v, dtype=float)
        if v.shape != (self.nv,) or not np.all(np.isfinite(v)):
            raise ParameterError("v", v, f"must be a finite array of shape ({self.nv},)")
        model, data = self.model, self.data
        self._q, self._v = q, v
        self._placements_at_q = False
        self._k = 0
        self._reset_done = True
        self._kinematics_done = False
        self._action_force: dict[str, np.ndarray] = {a.name: np.zeros(3) for a in self.actions}
        self._saturated = np.zeros(self.nj, dtype=bool)
        self.active_set_fallbacks = 0
        self._tau = np.zeros(self.nj)
        self._gen_force = np.zeros(self.nv)
        self._any_sat = False
        self._tau_sign = np.ones(self.nj)
        self._sat = np.zeros(self.nj, dtype=bool)
        self._watch = self.servo.limit_torque
        self._centroidal(q, v)
        self._momentum = self._ag @ v
        # Anchors start under the points; forces of the initial state (no step).
        pin.computeJointJacobians(model, data, q)
        self._update_active_numpy()
        points = self._stack @ self._pblk
        self.contact.reset(points)
        for action, fid in zip(self.actions, self._action_fids, strict=True):
            oMf = pin.updateFramePlacement(model, data, fid)
            action.reset(oMf.translation + oMf.rotation @ action.offset, oMf.rotation)
        self._rh[:3] = points - self._com[:, None]
        g18 = self._lmat @ self._rh
        self._g3 = g18.reshape(6, 3, -1)
        twists = self._xc @ ((data.J * v) @ self._mask)
        vel = np.add.reduce(self._g3 * (twists @ self._select)[:, None, :], axis=0)
        depth, normal = self.terrain.penetration_columns(points)
        f, fn, _, _ = self.contact.forces(points, vel, depth, normal, 0.0)
        self.contact.reset(points)
        self._f, self._fn, self._points, self._depth, self._normal = f, fn, points, depth, normal
        if self.actions:
            self._actions_wrench(0.0, twists)
        self._aggregate_numpy(generalized=True)
        if self._use_numba:
            self._sync_kernel_state()
        self._cmd = q[7:].copy()
        self._cmd_queue: deque[np.ndarray] = deque(
            [q[7:].copy() for _ in range(self.config.command_delay)]
        )
        self.sensors = SensorModel(self._sensor_config, self.dt, self.nj, self.seed)
        self._imu_velocity_prev: np.ndarray | None = None
        return self._observe()

    def step(self, q_cmd: np.ndarray) -> Observation:
        """Apply joint position command ``q_cmd`` (n_joints,) [rad] for one period.

        Raises:
            SimulationError: Command of the wrong shape or not finite, or the
                simulation diverged.
        """
        if not self._reset_done:
            self.reset()
        if self._use_numba:
            return self._step_numba(q_cmd)
        cmd = self._take_command(q_cmd)
        prev = self._cmd
        slope = (cmd - prev) / self._dt0
        h = self._h
        ih = self._ih
        t0 = self._k * self.dt
        n = self._n_sub
        self.servo.begin_period(self._q[7:], prev, cmd, self.dt)
        if self._k % 2 == 0:  # bodies far from the ground cannot reach it in 2 periods
            self._joint_jacobians()
            self._update_active()  # refreshes every body: the first substep needs no more
            self._kinematics_done = True
        ideal = self.servo.ideal
        for i in range(n):
            last = i == n - 1
            if ideal:  # the line's point at the end of the substep
                r = cmd if last else prev + ih[i + 1] * slope
            else:  # at its start
                r = prev + ih[i] * slope
            self._substep(r, slope, r, t0 + i * h, last, i == 0)
        self._cmd = cmd
        self._k += 1
        if self.servo.limit_torque:
            self._watch = bool(self._any_sat or any_true(np.abs(self._tau) > self._tau_watch))
            if not self._watch:
                self._sat = np.zeros(self.nj, dtype=bool)
                self._any_sat = False
        if not (all_true(np.isfinite(self._q)) and all_true(np.isfinite(self._v))):
            raise SimulationError(f"simulation diverged (non-finite state) at t={self.t:.4f} s")
        speed = float(np.sqrt(self._v[:3] @ self._v[:3]))
        if speed > self.config.max_speed:
            raise SimulationError(
                f"simulation diverged at t={self.t:.4f} s: base speed {speed:.1f} m/s "
                f"> max_speed {self.config.max_speed:g}"
            )
        return self._observe()

    # ------------------------------------------------------------------ sensors
    def _role_rotation(self, role: str) -> np.ndarray:
        """``R_world_frame`` of a frame role (after :meth:`_observe`'s kinematics)."""
        if self._use_numba:
            return self._krole_rot[self._roles.index(role)]
        rot_parent, rot_local = self._role_rot[role]
        return rot_parent @ rot_local

    def _ft_wrenches(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Contact wrench of each sole body at its F/T sensor, in the sensor frame."""
        out = {}
        c0, c1, c2 = self._body_com.tolist()
        forces, moments = self._body_force.T.tolist(), self._body_moment.T.tolist()
        positions = self._role_pos.T.tolist()
        for sensor, b in self._ft_body.items():
            rot_t = self._role_rotation(sensor).T
            # moment about the sensor: m_b + (c - p_sensor) x f, on Python floats
            f0, f1, f2 = forces[b]
            m0, m1, m2 = moments[b]
            p0, p1, p2 = positions[self._ft_role[sensor]]
            a0, a1, a2 = c0 - p0, c1 - p1, c2 - p2
            torque = np.array(
                (m0 + (a1 * f2 - a2 * f1), m1 + (a2 * f0 - a0 * f2), m2 + (a0 * f1 - a1 * f0))
            )
            out[sensor] = (rot_t @ self._body_force[:, b], rot_t @ torque)
        return out

    def _observe(self) -> Observation:
        model, data = self.model, self.data
        if self._use_numba:
            return self._observe_numba()
        t = self.t
        pin.forwardKinematics(model, data, self._q, self._v)
        np.concatenate(self._joint_pieces, axis=1, out=self._jstack)  # [R | p] per joint
        self._role_pos = self._jstack @ self._role_blk
        ft = self._ft_wrenches()
        rot = self._role_rotation("imu")
        twist = pin.getFrameVelocity(model, data, self._imu_fid, _LOCAL)
        gyro = twist.angular
        vel = rot @ twist.linear
        prev = self._imu_velocity_prev
        acc = np.zeros(3) if prev is None else (vel - prev) / self._dt0
        self._imu_velocity_prev = vel
        specific = rot.T @ (acc - self._g)
        qj = self._q[7:]
        vj = self._v[6:]
        sensors = self.sensors
        if not sensors.enabled:
            # rot, specific and the wrenches are fresh arrays of this call: frozen in
            # place; q, v (state views) and gyro (a view into a Pinocchio Motion) copied.
            return Observation(
                t=t,
                q_joints=frozen_array(qj),
                v_joints=frozen_array(vj),
                ft={k: Wrench(_frozen(f), _frozen(m)) for k, (f, m) in ft.items()},
                imu=ImuReading(_frozen(rot), frozen_array(gyro), _frozen(specific)),
            )
        return self._faulty_observation(t, qj, vj, ft, rot, gyro, specific)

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

        Returns:
            ``(points (n, 3) [m], forces (n, 3) [N], depth (n,) [m])`` in world frame,
            points stacked body after body (see ``contact.body_index``).
        """
        return self._points.T.copy(), self._f.T.copy(), self._depth.copy()

    def body_wrenches(self) -> tuple[np.ndarray, np.ndarray]:
        """Contact force (n_bodies, 3) [N] and moment about the world origin [N·m] per body."""
        force = self._body_force.T.copy()
        moment = self._body_moment.T + np.cross(self._body_com, force)
        return force, moment

    def ground_truth(self) -> GroundTruth:
        """The true state at the time of the last observation."""
        if self._use_numba:
            return self._ground_truth_numba()
        q, v = self._q, self._v
        rot = self._jstack[:, 0:3]
        f = self._f
        fz = f[2] if self._normal is None else np.add.reduce(f * self._normal, axis=0)
        fz = np.maximum(fz, ZERO)
        sel = self.contact.sum_by_body
        total = fz @ sel
        weighted = (self._points * fz) @ sel
        cop = np.where(total > ZERO, weighted / np.maximum(total, TINY), NAN).T
        cop.flags.writeable = False
        forces = frozen_array(self._body_force.T)
        depth_body = np.maximum(np.maximum.reduceat(self._depth, self._body_starts), ZERO).tolist()
        positions = frozen_array(self._role_pos.T)
        # One read-only buffer, viewed by the vector fields.
        momentum = self._momentum
        buf = _frozen(
            np.concatenate(
                (
                    q,
                    v,
                    rot @ v[:3],
                    rot @ v[3:6],
                    self._com,
                    momentum[:3] / self._mass0,
                    momentum,
                    self._tau,
                    rot.ravel(),
                    self._role_rotation("torso").ravel(),
                )
            )
        )
        return self._ground_truth_from(buf, forces, cop, depth_body, positions)

    def _ground_truth_from(
        self,
        buf: np.ndarray,
        forces: np.ndarray,
        cops: np.ndarray,
        depth_body: list[float],
        frames: np.ndarray,
    ) -> GroundTruth:
        """The :class:`GroundTruth` viewing ``buf`` (both kernels' layout) and the per-body rows."""
        nq, nv, nj = self.nq, self.nv, self.nj
        o = nq + nv
        names = self._body_names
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
            contact_forces=dict(zip(names, forces, strict=True)),
            contact_cops=dict(zip(names, cops, strict=True)),
            penetration=max(depth_body),
            penetration_by_body=dict(zip(names, depth_body, strict=True)),
            joint_torques=buf[o + 18 : o + 18 + nj],
            frames=dict(zip(self._roles, frames, strict=True)),
            action_forces={k: frozen_array(f) for k, f in self._action_force.items()},
        )

    def _ground_truth_numba(self) -> GroundTruth:
        """:meth:`ground_truth` from one buffer filled by the compiled kernel."""
        nq, nv, nj, n_b = self.nq, self.nv, self.nj, self._n_b
        buf = np.empty(self._kgt_size)
        _k.ground_truth(
            self._kP, self._f, self._kstarts, self._flat, self._body_force, self._kST,
            self._kbase_rot, self._krole_rot[self._ktorso], self._role_pos, self._q, self._v,
            self._tau, buf,
        )  # fmt: skip
        buf.flags.writeable = False
        b = nq + nv + 36 + nj  # per-body blocks
        forces = buf[b : b + 3 * n_b].reshape(n_b, 3)
        cops = buf[b + 3 * n_b : b + 6 * n_b].reshape(n_b, 3)
        depth_body = buf[b + 6 * n_b : b + 7 * n_b].tolist()
        frames = buf[b + 7 * n_b :].reshape(-1, 3)
        return self._ground_truth_from(buf, forces, cops, depth_body, frames)
