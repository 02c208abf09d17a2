"""Whole-body inverse kinematics on PlaCo: task-space targets -> actuated joint commands.

The compliance controllers of the paper output task-space corrections (sole height, roll and
pitch offsets; CoM offsets) and joint-space corrections (arm offsets); the new position command
``p* = p^d + Δp`` "will be mapped to joint position command by inverse kinematics in task space
or direct mapping in joint space" (Sec. II-C, Fig. 3). :class:`WholeBodyIK` is that mapping.

It is a differential IK: every call linearises the tasks at the IK's current configuration and
solves one quadratic program (PlaCo's ``KinematicsSolver``, eiquadprog underneath)

    min_dq  Σ_soft w_i ||J_i dq - e_i||² + w_reg ||dq||²
    s.t.    J_h dq = e_h                     (hard tasks)
            q_min <= q + dq <= q_max         (joint position limits)
            |dq| <= v_max dt                 (joint velocity limits)

then integrates ``q <- q ⊕ dq``. Called once per control tick with smoothly moving targets it
tracks them; ``solve(targets, converge=True)`` iterates the same step to convergence (static
IK, velocity limits off) for tests and initialisation.

The IK owns an internal model of the whole robot: the floating base is a free variable, so the
IK finds the pelvis pose that puts the soles and the CoM where the targets say, in the motion
generator's world frame. Only the joint part of that configuration is the command
(``robot.joint_names`` order, shape ``(robot.n_joints,)``); the base part is the IK's own
estimate (:attr:`WholeBodyIK.q`), not a measurement.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import (
    FrameError,
    IKError,
    NameLookupError,
    ParameterError,
    RobotDescriptionError,
)
from .config import IKConfig, TaskConfig
from .targets import IKTargets

_SIDES = ("left", "right")


@dataclass(frozen=True)
class _Check:
    """One residual bound checked after each solve."""

    name: str
    task: Any
    bound: float


class WholeBodyIK:
    """Differential whole-body IK (soles, CoM, torso, arms, posture) on PlaCo.

    Args:
        robot: A :class:`wbcomp.Robot` (anything honouring its contract: ``urdf_path``,
            ``description_dir``, ``model``, ``joint_names``, ``frames``, ``arm_joints``,
            ``q_stand``, ``q_min``, ``q_max``, ``v_max``).
        config: Task priorities, weights, tolerances and limits (defaults: :class:`IKConfig`).

    Raises:
        FrameError: A frame role used by the IK (``l_sole``, ``r_sole``, ``torso``) names a
            frame the model does not have; the message lists the valid frames.
        NameLookupError: An arm joint of ``robot.arm_joints`` is unknown.
        RobotDescriptionError: PlaCo's model of ``robot.urdf_path`` does not match
            ``robot.model`` (joint names or mass).

    Example:
        >>> ik = WholeBodyIK(robot)                       # doctest: +SKIP
        >>> targets = ik.targets_at(robot.q_stand)        # doctest: +SKIP
        >>> q_cmd = ik.solve(targets)                     # doctest: +SKIP
    """

    def __init__(self, robot: Any, config: IKConfig | None = None) -> None:
        import placo  # deferred: keeps ``import wbcomp`` light

        self.robot = robot
        self.config = config if config is not None else IKConfig()
        if not isinstance(self.config, IKConfig):
            raise ParameterError("config", config, "must be an IKConfig")
        cfg = self.config

        self._wrapper = placo.RobotWrapper(
            str(robot.description_dir),
            placo.Flags.ignore_collisions,
            _kinematic_urdf(Path(robot.urdf_path)),
        )
        w = self._wrapper
        self._check_model()
        self._nq = int(w.model.nq)
        self._joint_names: tuple[str, ...] = tuple(robot.joint_names)
        self._q_index = np.array([w.get_joint_offset(n) for n in self._joint_names], dtype=int)
        self._robot_q_index = np.array(
            [robot.model.joints[robot.model.getJointId(n)].idx_q for n in self._joint_names],
            dtype=int,
        )
        self._q_min = np.asarray(robot.q_min, dtype=float).copy()
        self._q_max = np.asarray(robot.q_max, dtype=float).copy()
        self._v_max = np.asarray(robot.v_max, dtype=float).copy()
        for name, lo, hi, v in zip(
            self._joint_names, self._q_min, self._q_max, self._v_max, strict=True
        ):
            w.set_joint_limits(name, float(lo), float(hi))
            w.set_velocity_limit(name, float(v))

        s = placo.KinematicsSolver(w)
        s.mask_fbase(False)
        s.enable_joint_limits(cfg.joint_limits)
        s.enable_velocity_limits(cfg.velocity_limits)
        s.dt = cfg.dt
        self._solver = s
        self._add_frame_tasks()
        self._add_joint_tasks()
        self._checks = self._make_checks()
        # (task, bound, is the torso task) per check: the per-solve loop reads these
        self._check_rows = [(c.task, c.bound, c.task is self._torso) for c in self._checks]
        self._residuals = np.zeros(len(self._checks))
        # Arm targets last sent to PlaCo per side (None: unknown); equal values are not
        # sent again (setting a joints-task target is idempotent).
        self._arm_sent: dict[str, tuple[float, ...] | None] = {}
        self._q_ref = np.zeros(len(self._joint_names))
        self.set_reference_posture(np.asarray(robot.q_stand, dtype=float)[self._robot_q_index])

        #: Ticks whose QP was solved without velocity limits (``best_effort``).
        self._relaxed = 0
        self._q_valid = np.zeros(self._nq)
        self._ok = True
        self._error: IKError | None = None
        self._iterations = 0
        self.reset(robot.q_stand)

    def _add_frame_tasks(self) -> None:
        """The sole pose, CoM and torso orientation tasks (targets set per solve)."""
        s, cfg = self._solver, self.config
        frames = self.robot.frames
        eye = np.eye(4)
        self._lsole_frame, self._lsole_offset = self._placo_frame(frames.l_sole)
        self._rsole_frame, self._rsole_offset = self._placo_frame(frames.r_sole)
        self._torso_frame, torso_offset = self._placo_frame(frames.torso)
        self._torso_R_offset = None if torso_offset is None else torso_offset[:3, :3]

        self._lsole = s.add_frame_task(self._lsole_frame, eye)
        self._rsole = s.add_frame_task(self._rsole_frame, eye)
        for task, name in ((self._lsole, "l_sole"), (self._rsole, "r_sole")):
            task.configure(
                name,
                cfg.soles.priority,
                cfg.soles.weight,
                _or(cfg.soles.orientation_weight, cfg.soles.weight),
            )
        self._com = s.add_com_task(np.zeros(3))
        self._com.configure("com", cfg.com.priority, cfg.com.weight)
        self._torso = s.add_orientation_task(self._torso_frame, np.eye(3))
        self._torso.configure("torso", cfg.torso.priority, cfg.torso.weight)
        self._torso_active = True

    def _add_joint_tasks(self) -> None:
        """The arm tasks, the posture regularisation, held joints and damping."""
        s, cfg, robot = self._solver, self.config, self.robot
        # Arms: one joints task per side, always active. Without a target for a side, its
        # joints are held at the reference posture with the arm weight.
        self._arm_joints: dict[str, tuple[str, ...]] = {}
        self._arm_tasks: dict[str, Any] = {}
        arm_set: set[str] = set()
        for side, names in dict(robot.arm_joints).items():
            for n in names:
                if n not in self._joint_names:
                    raise NameLookupError("joint", n, self._joint_names)
            self._arm_joints[side] = tuple(names)
            task = s.add_joints_task()
            task.configure(f"{side}_arm", cfg.arms.priority, cfg.arms.weight)
            self._arm_tasks[side] = task
            arm_set.update(names)

        # Posture regularisation on every other joint.
        self._posture_joints = tuple(n for n in self._joint_names if n not in arm_set)
        self._posture = None
        if cfg.posture_weight > 0 and self._posture_joints:
            self._posture = s.add_joints_task()
            self._posture.configure("posture", "soft", cfg.posture_weight)
        # Extra per-joint posture tasks (one soft joints task per listed joint).
        self._held: dict[str, Any] = {}
        for n, w in cfg.joint_weights.items():
            if n not in self._joint_names:
                raise NameLookupError("joint", n, self._joint_names)
            task = s.add_joints_task()
            task.configure(f"hold_{n}", "soft", float(w))
            self._held[n] = task
        if cfg.damping > 0:
            s.add_regularization_task(cfg.damping)

    # ------------------------------------------------------------------ public API

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Order of the command vector (``robot.joint_names``)."""
        return self._joint_names

    @property
    def ok(self) -> bool:
        """False when the last :meth:`solve` failed and held the previous command."""
        return self._ok

    @property
    def last_error(self) -> IKError | None:
        """The failure of the last :meth:`solve` (``None`` after a success)."""
        return self._error

    @property
    def iterations(self) -> int:
        """QP steps taken by the last :meth:`solve`."""
        return self._iterations

    @property
    def residuals(self) -> dict[str, float]:
        """Checked task residuals after the last solve, name -> value [m or rad].

        Contains the hard tasks (and soft tasks given a ``max_residual``): ``l_sole.position``,
        ``l_sole.orientation``, ``r_sole.*``, ``com``, ``torso``, ``left_arm``, ``right_arm``.
        """
        return {c.name: float(r) for c, r in zip(self._checks, self._residuals, strict=True)}

    @property
    def q(self) -> np.ndarray:
        """The IK's full configuration (nq,) in Pinocchio layout ``[xyz, quat xyzw, joints]``.

        The base part is the IK's own floating-base solution, not a measurement.
        """
        q_full = np.empty(self.robot.model.nq)
        q_placo = self._wrapper.state.q
        q_full[:7] = q_placo[:7]
        q_full[self._robot_q_index] = q_placo[self._q_index]
        return q_full

    @property
    def nq(self) -> int:
        """Size of the IK's configuration in PlaCo's layout (:meth:`copy_configuration`)."""
        return self._nq

    def copy_configuration(self, out: np.ndarray) -> None:
        """Copy the IK's configuration, in PlaCo's joint order, into ``out`` (:attr:`nq`,).

        A cheap per-tick record of the rollout (no allocation); :meth:`to_pinocchio` maps
        such records to Pinocchio's layout (what :attr:`q` returns), all rows at once.
        """
        out[...] = self._wrapper.state.q

    def to_pinocchio(self, q_placo: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Configurations recorded by :meth:`copy_configuration`, in Pinocchio's layout.

        Args:
            q_placo: (..., :attr:`nq`) configurations in PlaCo's joint order.
            out: Optional (..., robot nq) array receiving the result.

        Returns:
            (..., robot nq) configurations ``[xyz, quat xyzw, joints]``, as :attr:`q`.
        """
        q_placo = np.asarray(q_placo, dtype=float)
        if q_placo.shape[-1] != self._nq:
            raise ParameterError("q_placo", q_placo.shape, f"last axis must be {self._nq}")
        shape = (*q_placo.shape[:-1], self.robot.model.nq)
        if out is None:
            out = np.empty(shape)
        elif out.shape != shape:
            raise ParameterError("out", out.shape, f"must have shape {shape}")
        out[..., :7] = q_placo[..., :7]
        out[..., self._robot_q_index] = q_placo[..., self._q_index]
        return out

    @property
    def q_cmd(self) -> np.ndarray:
        """Current joint command (n_joints,) [rad], ``robot.joint_names`` order."""
        return self._wrapper.state.q[self._q_index]

    def reset(self, q: np.ndarray) -> None:
        """Re-seed the IK (warm start of the next solve) and clear the failure flag.

        Args:
            q: Full configuration (nq,) in Pinocchio layout, or joint positions (n_joints,)
                [rad] (the base pose is then taken from ``robot.q_stand``). Joint values are
                clamped into ``[q_min, q_max]``, so the limits stay feasible.
        """
        q = np.asarray(q, dtype=float)
        n = len(self._joint_names)
        if q.shape == (self.robot.model.nq,):
            base, joints = q[:7], q[self._robot_q_index]
        elif q.shape == (n,):
            base, joints = np.asarray(self.robot.q_stand, dtype=float)[:7], q
        else:
            raise ParameterError(
                "q", q, f"must have shape ({self.robot.model.nq},) or ({n},), got {q.shape}"
            )
        if not np.isfinite(q).all():
            raise ParameterError("q", q, "must be finite")
        q_placo = np.zeros(self._nq)
        q_placo[:7] = base
        q_placo[3:7] /= np.linalg.norm(q_placo[3:7])
        q_placo[self._q_index] = np.clip(joints, self._q_min, self._q_max)
        self._wrapper.state.q = q_placo
        self._wrapper.state.qd = np.zeros(self._wrapper.model.nv)
        self._wrapper.update_kinematics()
        self._q_valid = q_placo.copy()
        self._ok = True
        self._error = None

    def set_reference_posture(self, q_joints: np.ndarray) -> None:
        """Change the posture the regularisation (and target-less arms) pull towards.

        Args:
            q_joints: Joint positions (n_joints,) [rad], ``robot.joint_names`` order.
        """
        q_joints = np.asarray(q_joints, dtype=float)
        if q_joints.shape != self._q_ref.shape:
            raise ParameterError(
                "q_joints", q_joints, f"must have shape {self._q_ref.shape}, got {q_joints.shape}"
            )
        self._q_ref = q_joints.copy()
        ref = dict(zip(self._joint_names, (float(v) for v in q_joints), strict=True))
        if self._posture is not None:
            self._posture.set_joints({n: ref[n] for n in self._posture_joints})
        for n, task in self._held.items():
            task.set_joints({n: ref[n]})
        for side, names in self._arm_joints.items():
            self._arm_tasks[side].set_joints({n: ref[n] for n in names})
        self._arm_ref = {side: [ref[n] for n in names] for side, names in self._arm_joints.items()}
        self._arm_sent = dict.fromkeys(self._arm_joints, None)

    def targets_at(self, q: np.ndarray) -> IKTargets:
        """Targets that a configuration reaches exactly (its own FK through ``robot``).

        Args:
            q: Full configuration (nq,) in Pinocchio layout.
        """
        robot = self.robot
        frames = robot.frames
        q_arms = {
            side: np.array([q[robot.model.joints[robot.model.getJointId(n)].idx_q] for n in names])
            for side, names in self._arm_joints.items()
        }
        return IKTargets(
            T_world_lsole=robot.frame_placement(q, frames.l_sole).homogeneous,
            T_world_rsole=robot.frame_placement(q, frames.r_sole).homogeneous,
            com_world=robot.com(q),
            R_world_torso=robot.frame_placement(q, frames.torso).rotation,
            q_arms=q_arms,
        )

    def solve(self, targets: IKTargets, iterations: int = 1, converge: bool = False) -> np.ndarray:
        """Joint command for the given targets, warm-started from the previous one.

        Args:
            targets: Task-space targets of this tick.
            iterations: QP steps to take (1 per control tick; more to track a jump faster).
            converge: Iterate (velocity limits off, joint limits on) until the joint step is
                below ``config.convergence_tolerance`` or ``config.max_iterations`` steps.

        Returns:
            Joint position command (n_joints,) [rad] in ``robot.joint_names`` order. On a
            failure with ``on_failure="hold"``, the last valid command (and :attr:`ok` is
            False, :attr:`last_error` tells why).

        Raises:
            IKError: (``on_failure="raise"``) the QP failed, or a checked task residual exceeds
                its tolerance; ``.residuals`` holds the residuals.
        """
        if isinstance(iterations, bool) or not isinstance(iterations, int) or iterations < 1:
            raise ParameterError("iterations", iterations, "must be an integer >= 1")
        self._set_targets(targets)
        s = self._solver
        w = self._wrapper
        failure: str | None = None
        steps = 0
        if converge:
            limit, tol = self.config.max_iterations, self.config.convergence_tolerance
            s.enable_velocity_limits(False)
        else:
            limit, tol = iterations, -1.0
        best_effort = self.config.on_failure == "best_effort"
        try:
            while steps < limit:
                try:
                    dq = s.solve(True)
                except RuntimeError as err:  # PlaCo raises QPError as RuntimeError
                    failure = f"QP failed at step {steps + 1}: {err}"
                    if not (best_effort and self.config.velocity_limits and not converge):
                        break
                    # best effort: a target beyond one velocity-limited step made the QP
                    # infeasible; take the step without the velocity limits (the runner's
                    # safety layer still clamps the joint velocities)
                    s.enable_velocity_limits(False)
                    try:
                        dq = s.solve(True)
                        failure = None  # the residual checks below decide
                        self._relaxed += 1
                    except RuntimeError as err2:
                        failure = f"QP failed at step {steps + 1}: {err2}"
                        break
                    finally:
                        s.enable_velocity_limits(True)
                w.update_kinematics()
                steps += 1
                if tol > 0 and float(np.abs(dq[6:]).max()) < tol:
                    break
        finally:
            if converge:
                s.enable_velocity_limits(self.config.velocity_limits)
        self._iterations = steps
        values = []
        torso_active = self._torso_active
        for task, bound, is_torso in self._check_rows:
            if is_torso and not torso_active:
                value = 0.0
            else:
                task.update()
                value = task.error_norm()
            values.append(value)
            # "not <=" is NaN-safe: a NaN residual is a failure.
            if failure is None and not value <= bound:
                name = self._checks[len(values) - 1].name
                failure = f"task {name} missed its target by {value:.3g} (tolerance {bound:.3g})"
        self._residuals[:] = values
        q = w.state.q
        missed = failure is not None and not failure.startswith("QP failed")
        if not math.isfinite(q @ q):
            failure, missed = "non-finite configuration (non-finite targets?)", False
        if failure is not None and missed and self.config.on_failure == "best_effort":
            self._q_valid = q.copy()
            self._ok = False
            self._error = IKError(f"whole-body IK: {failure}", self.residuals)
            return q[self._q_index]
        if failure is None:
            self._q_valid = q.copy()  # state.q is a view into PlaCo's memory
            self._ok = True
            self._error = None
            return q[self._q_index]
        error = IKError(f"whole-body IK: {failure}", self.residuals)
        self._ok = False
        self._error = error
        if self.config.on_failure == "raise":
            self._restore()
            raise error
        self._restore()
        return self._q_valid[self._q_index]

    # ------------------------------------------------------------------ internals

    def _restore(self) -> None:
        """Roll the internal state back to the last valid configuration."""
        self._wrapper.state.q = self._q_valid
        self._wrapper.state.qd = np.zeros(self._wrapper.model.nv)
        self._wrapper.update_kinematics()

    def _set_targets(self, t: IKTargets) -> None:
        if not isinstance(t, IKTargets):
            raise ParameterError("targets", t, "must be an IKTargets")
        if self._lsole_offset is None:
            self._lsole.T_world_frame = t.T_world_lsole
        else:
            self._lsole.T_world_frame = t.T_world_lsole @ self._lsole_offset
        if self._rsole_offset is None:
            self._rsole.T_world_frame = t.T_world_rsole
        else:
            self._rsole.T_world_frame = t.T_world_rsole @ self._rsole_offset
        self._com.target_world = t.com_world
        R = t.R_world_torso
        if R is None:
            if self._torso_active:
                self._torso.configure("torso", "soft", 0.0)
                self._torso_active = False
        else:
            if not self._torso_active:
                c = self.config.torso
                self._torso.configure("torso", c.priority, c.weight)
                self._torso_active = True
            self._torso.R_world_frame = (
                R if self._torso_R_offset is None else R @ self._torso_R_offset
            )
        q_arms = t.q_arms
        sent = self._arm_sent
        for side, names in self._arm_joints.items():
            values = self._arm_ref[side] if q_arms is None or side not in q_arms else q_arms[side]
            targets = (float(values[0]), float(values[1]), float(values[2]))
            # (NaN never compares equal, and a zero is always sent: -0.0 == 0.0)
            if targets != sent[side] or 0.0 in targets:
                task = self._arm_tasks[side]
                task.set_joint(names[0], targets[0])
                task.set_joint(names[1], targets[1])
                task.set_joint(names[2], targets[2])
                sent[side] = targets
        if q_arms is not None:
            for side in q_arms:
                if side not in self._arm_joints:
                    raise NameLookupError("side", side, tuple(self._arm_joints))

    def _placo_frame(self, name: str) -> tuple[str, np.ndarray | None]:
        """PlaCo frame carrying ``name`` and the fixed offset ``T_frame_placoframe``.

        A frame the Robot added to its Pinocchio model (not in the URDF) is attached to its
        parent joint's frame, which PlaCo does have.
        """
        robot = self.robot
        valid = tuple(robot.frame_names)
        if name not in valid:
            raise FrameError(name, valid)
        placo_frames = set(self._wrapper.frame_names())
        if name in placo_frames:
            return name, None
        model = robot.model
        frame = model.frames[model.getFrameId(name)]
        joint = model.names[frame.parentJoint]
        if joint not in placo_frames:
            raise FrameError(name, sorted(placo_frames))
        return joint, frame.placement.inverse().homogeneous

    def _make_checks(self) -> list[_Check]:
        cfg = self.config
        checks: list[_Check] = []

        def bound(task_cfg: TaskConfig, default: float) -> float | None:
            if task_cfg.max_residual is not None:
                return task_cfg.max_residual
            return default if task_cfg.hard else None

        b_pos = bound(cfg.soles, cfg.position_tolerance)
        b_rot = bound(cfg.soles, cfg.orientation_tolerance)
        for prefix, task in (("l_sole", self._lsole), ("r_sole", self._rsole)):
            if b_pos is not None:
                checks.append(_Check(f"{prefix}.position", task.position(), b_pos))
            if b_rot is not None:
                checks.append(_Check(f"{prefix}.orientation", task.orientation(), b_rot))
        b = bound(cfg.com, cfg.position_tolerance)
        if b is not None:
            checks.append(_Check("com", self._com, b))
        b = bound(cfg.torso, cfg.orientation_tolerance)
        if b is not None:
            checks.append(_Check("torso", self._torso, b))
        b = bound(cfg.arms, cfg.joint_tolerance)
        if b is not None:
            for side, task in self._arm_tasks.items():
                checks.append(_Check(f"{side}_arm", task, b))
        return checks

    def _check_model(self) -> None:
        """PlaCo's model must be the Robot's model (same joints, same mass)."""
        robot = self.robot
        w = self._wrapper
        placo_joints = set(w.joint_names())
        missing = [n for n in robot.joint_names if n not in placo_joints]
        if missing or len(placo_joints) != len(robot.joint_names):
            raise RobotDescriptionError(
                f"PlaCo's model of {robot.urdf_path} has joints {sorted(placo_joints)}, "
                f"robot.joint_names are {list(robot.joint_names)}"
            )
        for n in robot.joint_names:
            if w.get_joint_size(n) != 1:
                raise RobotDescriptionError(f"joint {n!r}: only 1-DoF joints are supported")
        mass = float(w.total_mass())
        if abs(mass - float(robot.mass)) > 1e-6 * max(1.0, mass):
            raise RobotDescriptionError(
                f"PlaCo's model of {robot.urdf_path} weighs {mass} kg, robot.mass is {robot.mass}"
            )


def _or(value: float | None, default: float) -> float:
    return default if value is None else value


def _kinematic_urdf(path: Path) -> str:
    """URDF text without visual/collision elements (the IK needs no meshes)."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as err:
        raise RobotDescriptionError(f"cannot read URDF {path}: {err}") from err
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    return ET.tostring(root, encoding="unicode")
