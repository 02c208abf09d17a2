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

Layout and cost: every contact point is a column of the kernels' arrays; the laws run in
the compiled kernels of :mod:`wbcomp.sim._kernels` (servo, points, twists, terrain,
forces, implicit step, free-flyer integration, the rigid-body kinematics, the centroidal
map and inverse dynamics, sensors). A control period without actions and without
torque-saturated joints is one kernel call (:func:`~wbcomp.sim._kernels.period`); the
others go substep by substep (:mod:`wbcomp.sim.builtin.stepping`). Bodies whose lowest
point is more than ``activation_margin`` above the terrain are not refreshed (their
points cannot touch it before the next check, two periods later). The torque-saturated
active-set solve (rare: falls, overloads) is numpy (:mod:`wbcomp.sim.builtin.saturation`).
The parts of the simulator are in :mod:`wbcomp.sim.builtin`.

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

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np
import pinocchio as pin

from ..config import ConfigBase, NonNegative, Positive, Range, fail
from ..exceptions import FrameError, ParameterError
from ..interfaces import Backend, GroundTruth, Observation
from . import _kernels as _k
from .actions import Action, ActionConfig, make_action
from .builtin import arrays as _arrays
from .builtin import contact as _contact
from .builtin import readout as _readout
from .builtin import saturation as _saturation
from .builtin import servo as _servo
from .builtin import stepping as _stepping
from .builtin.kinematics import Kinematics
from .builtin.readout import FT_BODIES
from .contact import ContactConfig, ContactModel
from .mujoco.config import MujocoConfig
from .plant_state import PlantState
from .plates import sole_corners
from .sensors import SensorModel, SensorsConfig
from .servo import Servo, ServoConfig
from .terrain import Terrain, TerrainConfig

__all__ = ["ContactSimulator", "SimConfig", "resolve_frame"]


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
        armature: [kg·m²] rotor inertia of every actuated joint, reflected to its axis
            (0, off, by default; MuJoCo's own is ``sim.mujoco.armature``, 0.2, wbcomp's
            estimate of a geared joint's): it adds ``I_a q̈_j`` to the torque a joint needs
            to follow its servo, and a torque-saturated joint accelerates with it.
        joint_damping: [N·m·s/rad] viscous friction of every actuated joint (0, off, by
            default; MuJoCo's own is ``sim.mujoco.joint_damping``, 5): the actuator
            overcomes ``d q̇_j``; it brakes a back-driven, torque-saturated joint.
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
    armature: Annotated[float, NonNegative] = 0.0
    joint_damping: Annotated[float, NonNegative] = 0.0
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


def _make_actions(robot: Any, actions: Sequence[ActionConfig | Action]) -> tuple[Action, ...]:
    """The actions of configs (their frames resolved) or objects.

    Raises:
        ParameterError: Two actions share a name.
    """
    out = tuple(
        a if isinstance(a, Action) else make_action(a, resolve_frame(robot, a.frame))
        for a in actions
    )
    names = [a.name for a in out]
    if len(set(names)) != len(names):
        raise ParameterError("actions", names, "action names must be unique")
    return out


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

    # The kernels' arrays and the state between periods (set up by the builtin parts).
    _action_wrench_com: np.ndarray
    _body_com: np.ndarray
    _body_force: np.ndarray
    _body_moment: np.ndarray
    _body_starts: np.ndarray
    _cmd: np.ndarray
    _com: np.ndarray
    _depth: np.ndarray
    _f: np.ndarray
    _fn: np.ndarray
    _ft_body: np.ndarray
    _ft_role: np.ndarray
    _g3: np.ndarray
    _gen_force: np.ndarray
    _gf: np.ndarray
    _impulse: np.ndarray
    _jc: np.ndarray
    _kFL: np.ndarray
    _kJA: np.ndarray
    _kP: np.ndarray
    _kPI: np.ndarray
    _kPL: np.ndarray
    _kST: np.ndarray
    _mats: np.ndarray
    _momentum: np.ndarray
    _own: np.ndarray
    _points: np.ndarray
    _role_joint: np.ndarray
    _role_pos: np.ndarray
    _role_rot: np.ndarray
    _role_rot_local: np.ndarray
    _role_trans_local: np.ndarray
    _sat: np.ndarray
    _tau: np.ndarray
    _tau_sign: np.ndarray
    _TQ: np.ndarray
    _twists: np.ndarray
    _wrench: np.ndarray
    _wrenches: np.ndarray
    _normal: np.ndarray | None
    _kargs: tuple[Any, ...]
    _pargs: tuple[Any, ...]
    _trial: tuple[np.ndarray, np.ndarray]
    _vbufs: tuple[np.ndarray, np.ndarray]
    _ft_names: tuple[str, ...]
    _threshold: float
    _gt_size: int
    _obs_size: int
    _imu: int
    _torso: int
    _any_sat: bool
    _watch: bool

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
        self.model.armature[6:] = cfg.armature  # (pin.crba and pin.rnea include it)
        self.model.damping[6:] = cfg.joint_damping
        self._joint_damping = np.array(self.model.damping[6:])
        self.data = self.model.createData()
        self.nq, self.nv, self.nj = self.model.nq, self.model.nv, self.model.nv - 6
        self.mass = float(pin.computeTotalMass(self.model))
        self._g = np.array([0.0, 0.0, -cfg.gravity])
        self._impact_force = 0.5 * self.mass * cfg.gravity  # net upward force of 1.5 m g
        self.servo = Servo(cfg.servo, robot.q_min, robot.q_max, robot.v_max, robot.tau_max)
        self._tau_watch = self.TORQUE_WATCH * self.servo.tau_max
        self._tau_limit_tol = self.servo.tau_max * (1.0 + 1e-9)
        self._plate_bodies, self._contact_bodies = _contact.contact_bodies(
            robot, cfg.contact, self._flat
        )
        self.contact = ContactModel(self._contact_bodies, cfg.contact)
        self._project_cone = bool(cfg.contact.project_cone)
        self.actions = _make_actions(robot, actions)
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

    _setup_points = _contact.setup_points
    _setup_plates = _contact.setup_plates
    _setup_state_arrays = _arrays.setup_state_arrays
    _setup_readout = _readout.setup_readout
    # ------------------------------------------------------------------ dynamics core
    _update_active = _contact.update_active
    _actions_wrench = _stepping.actions_wrench
    _aggregate = _stepping.aggregate
    _joint_torques = _stepping.joint_torques
    _check_torques = _stepping.check_torques
    # ------------------------------------------------------------------ torque limits
    _saturated_setup = _saturation.saturated_setup
    _saturated_step = _saturation.saturated_step
    _stopped = _saturation.stopped
    _saturated_solve = _saturation.saturated_solve
    # ------------------------------------------------------------------ stepping
    _substep = _stepping.substep
    _finish_substep = _stepping.finish_substep
    _compiled_substeps = _stepping.compiled_substeps
    _take_command = _servo.take_command

    def step(self, q_cmd: np.ndarray) -> Observation:
        """Apply joint position command ``q_cmd`` (n_joints,) [rad] for one period.

        Raises:
            SimulationError: Command of the wrong shape or not finite, or the
                simulation diverged.
        """
        return _stepping.step(self, q_cmd)

    _end_period = _stepping.end_period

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
    _observe = _readout.observe

    # ------------------------------------------------------------------ ground truth
    def contact_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per-point contact data of the last substep.

        A sole's plate contacts (``contact.plates``) are binned to its nearest own point:
        the per-body sums are exact, their split among the points is a binning.

        Returns:
            ``(points (n, 3) [m], forces (n, 3) [N], depth (n,) [m])`` in world frame,
            the robot's points stacked body after body (``robot.contact_bodies``).
        """
        return _contact.contact_state(self)

    _with_plates = _contact.with_plates

    def body_wrenches(self) -> tuple[np.ndarray, np.ndarray]:
        """Contact force (n_bodies, 3) [N] and moment about the world origin [N·m] per body."""
        return _contact.body_wrenches(self)

    def ground_truth(self) -> GroundTruth:
        """The true state at the time of the last observation (one read-only buffer).

        ``contact_forces`` are the period's mean contact force per body (its contact
        impulse over the period divided by ``dt``), like a force plate read through an
        anti-aliasing filter: a sample of the last substep alone would catch a stiff
        impact at a random phase, and its peaks would depend on the substep. The CoPs,
        penetrations and the F/T readings are those of the last substep.
        """
        return _readout.ground_truth(self)
