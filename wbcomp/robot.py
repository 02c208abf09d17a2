"""Robot kinematics on Pinocchio: frames, Jacobians, CoM and the arm quantities of Sec. IV.

:func:`load_robot` builds a :class:`Robot` from a robot description (``robots/<name>/``
with ``robot.urdf`` and ``robot.yaml``, see :mod:`wbcomp.robot_description`). The model
has a floating base: ``q = [x, y, z, qx, qy, qz, qw, joints...]`` (nq = 7 + n_joints),
``v = [v_base (6, local frame), joint velocities]`` (nv = 6 + n_joints), Pinocchio
conventions.

All kinematic queries take the full configuration ``q`` and share one cache: the
forward kinematics, joint Jacobians and CoM of the last ``q`` are kept, so asking for
several frames, Jacobians and the CoM of the same ``q`` within a control tick computes
them once. The cache lives in a private ``pin.Data``; ``robot.data`` is free for callers
who run Pinocchio algorithms themselves.

Example:
    >>> robot = load_robot("bhr6p")
    >>> q = robot.q_stand
    >>> robot.frame_placement(q, robot.frames.l_sole).translation
    >>> robot.arm_joint_torques(q, "left", np.array([0.0, 0.0, 100.0]))
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from types import MappingProxyType
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .exceptions import FrameError, NameLookupError, ParameterError, RobotDescriptionError
from .paths import robots_dir
from .robot_description import (
    SIDES,
    ContactBody,
    Posture,
    RobotDescription,
    RobotFrames,
    SoleGeometry,
    StandRecipe,
    check_side,
    load_description,
)

__all__ = [
    "ContactBody",
    "HandHeight",
    "Posture",
    "Robot",
    "RobotFrames",
    "SoleGeometry",
    "available_robots",
    "load_robot",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class HandHeight(NamedTuple):
    """Hand height above the knee contact height and its rate (input of Eq. (32)).

    Attributes:
        height: h_hand [m].
        rate: dh_hand/dt [m/s].
    """

    height: float
    rate: float


class Robot:
    """A floating-base robot model with the frames and quantities wbcomp needs.

    Build it with :func:`load_robot`. Attributes (read-only by convention):

    Attributes:
        name: Robot name ("bhr6p", "talos").
        description: The parsed robot description.
        model: Pinocchio model (JointModelFreeFlyer root).
        data: A Pinocchio data for the caller's own use (never used by this class).
        urdf_path: URDF file of the model.
        description_dir: Folder holding ``robot.urdf`` (for ``placo.RobotWrapper``).
        mass: Total mass [kg].
        nq: Configuration size (7 + n_joints).
        nv: Velocity size (6 + n_joints).
        n_joints: Number of actuated joints.
        joint_names: Actuated joints in ``q[7:]`` / ``v[6:]`` order.
        frame_names: All model frame names.
        frames: Frame roles (``frames.l_sole`` -> model frame name).
        joint_roles: Joint role (``l_hip_pitch``...) -> model joint name; every method
            taking a joint name also takes a role.
        postures: Named postures of the description (``kneel_on_hands``).
        arm_joints: "left"/"right" -> (shoulder pitch, shoulder roll, elbow pitch).
        sole: Sole rectangle in the sole frames [m].
        contact_bodies: Contact pads for the penalty simulator.
        q_min: Lower joint position limits (n_joints,) [rad].
        q_max: Upper joint position limits (n_joints,) [rad].
        v_max: Joint velocity limits (n_joints,) [rad/s].
        tau_max: Joint effort limits (n_joints,) [N·m].
        q_stand: Standing configuration (nq,): knees bent, soles flat on z = 0, CoM over
            the midpoint of the soles.
    """

    def __init__(self, description: RobotDescription) -> None:
        """Build the model of ``description`` (prefer :func:`load_robot`)."""
        self.description = description
        self.name = description.name
        self.urdf_path = description.urdf_path
        self.description_dir = description.description_dir
        try:
            self.model: pin.Model = pin.buildModelFromUrdf(
                str(self.urdf_path), pin.JointModelFreeFlyer()
            )
        except (RuntimeError, ValueError) as exc:
            raise RobotDescriptionError(f"cannot parse {self.urdf_path}: {exc}") from exc
        self.data: pin.Data = self.model.createData()
        model = self.model
        self.nq = int(model.nq)
        self.nv = int(model.nv)
        self.n_joints = self.nv - 6
        for joint in model.joints[2:]:
            if joint.nq != 1 or joint.nv != 1:
                raise RobotDescriptionError(
                    f"{self.urdf_path}: only 1-DoF actuated joints are supported"
                )
        if self.nq - 7 != self.n_joints:
            raise RobotDescriptionError(f"{self.urdf_path}: inconsistent nq/nv")
        self.joint_names: tuple[str, ...] = tuple(model.names[2:])
        self.frame_names: tuple[str, ...] = tuple(f.name for f in model.frames)
        self._frame_ids: dict[str, int] = {}
        for i, frame_name in enumerate(self.frame_names):
            self._frame_ids.setdefault(frame_name, i)  # first of a name, like getFrameId
        self.mass = float(pin.computeTotalMass(model))

        self.q_min = np.array(model.lowerPositionLimit[7:])
        self.q_max = np.array(model.upperPositionLimit[7:])
        self.v_max = np.array(model.velocityLimit[6:])
        self.tau_max = np.array(model.effortLimit[6:])
        for arr in (self.q_min, self.q_max, self.v_max, self.tau_max):
            arr.setflags(write=False)

        self.frames: RobotFrames = description.frames
        for role, frame in self.frames.as_dict().items():
            if not model.existFrame(frame):
                raise RobotDescriptionError(
                    f"{description.yaml_path}: frames.{role} = {frame!r} "
                    f"is not a frame of {self.urdf_path.name}"
                )
        self.joint_roles = MappingProxyType(dict(description.joint_roles))
        for role, joint_name in self.joint_roles.items():
            if joint_name not in self.joint_names:
                raise RobotDescriptionError(
                    f"{description.yaml_path}: joint_roles.{role} = {joint_name!r} "
                    f"is not a joint of {self.urdf_path.name}"
                )
        self.postures = MappingProxyType(dict(description.postures))
        for posture_name, posture in self.postures.items():
            self._check_posture(posture_name, posture)
        self.arm_joints = MappingProxyType(dict(description.arm_joints))
        self.sole: SoleGeometry = description.sole
        self.contact_bodies: tuple[ContactBody, ...] = description.contact_bodies
        for body in self.contact_bodies:
            self.frame_id(body.frame)

        self._arm_v_idx = {
            side: np.array([self.joint_v_index(j) for j in self.arm_joints[side]]) for side in SIDES
        }
        self._hand_fid = {side: self.frame_id(self.frames.hand(side)) for side in SIDES}
        self._knee_fid = (self.frame_id(self.frames.l_knee), self.frame_id(self.frames.r_knee))

        # kinematics cache
        self._kd = model.createData()
        self._cache_q = np.full(self.nq, np.nan)
        self._have_jac = False
        self._have_com = False

        q_stand = solve_stand(self, description.stand)
        q_stand.setflags(write=False)
        self.q_stand: np.ndarray = q_stand

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, n_joints={self.n_joints}, mass={self.mass:.2f} kg)"

    # ------------------------------------------------------------------ names
    def frame_id(self, frame: str) -> int:
        """Model index of ``frame``; raises FrameError listing the valid frames."""
        try:
            return self._frame_ids[frame]
        except KeyError:
            raise FrameError(frame, self.frame_names) from None

    def joint_name(self, name: str) -> str:
        """Model joint name of ``name``: a joint of the model or a joint role.

        Raises:
            NameLookupError: Neither (the message lists the roles and the joints).
        """
        if name in self.joint_names:
            return name
        try:
            return self.joint_roles[name]
        except KeyError:
            valid = (*self.joint_roles, *(j for j in self.joint_names if j not in self.joint_roles))
            raise NameLookupError("joint", name, valid) from None

    def joint_index(self, name: str) -> int:
        """Index of joint or role ``name`` in ``joint_names`` (and in ``q[7:]``, ``v[6:]``)."""
        return self.joint_names.index(self.joint_name(name))

    def joint_id(self, name: str) -> int:
        """Pinocchio joint index (``model.joints``) of joint or role ``name``."""
        return int(self.model.getJointId(self.joint_name(name)))

    def posture(self, name: str) -> Posture:
        """The named posture ``name`` of the robot description.

        Raises:
            NameLookupError: The description has no such posture (lists those it has).
        """
        try:
            return self.postures[name]
        except KeyError:
            raise NameLookupError(f"{self.name} posture", name, self.postures) from None

    def _check_posture(self, name: str, posture: Posture) -> None:
        where = f"{self.description.yaml_path}: postures.{name}.joints"
        for joint, angle in posture.joints.items():
            try:
                j = self.joint_index(joint)
            except NameLookupError as exc:
                raise RobotDescriptionError(f"{where}.{joint}: {exc}") from None
            if not self.q_min[j] <= angle <= self.q_max[j]:
                raise RobotDescriptionError(
                    f"{where}.{joint}: {angle:g} rad is outside the joint range "
                    f"[{self.q_min[j]:g}, {self.q_max[j]:g}] rad"
                )

    def joint_q_index(self, name: str) -> int:
        """Index of actuated joint (or joint role) ``name`` in ``q``."""
        return int(self.model.joints[self.joint_id(name)].idx_q)

    def joint_v_index(self, name: str) -> int:
        """Index of actuated joint (or joint role) ``name`` in ``v``."""
        return int(self.model.joints[self.joint_id(name)].idx_v)

    def arm_v_indices(self, side: str) -> np.ndarray:
        """Indices in ``v`` of the 3 arm joints of ``side`` (shoulder pitch, roll, elbow)."""
        return self._arm_v_idx[check_side(side)].copy()

    # ------------------------------------------------------------------ configurations
    def _check_q(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.nq,):
            raise ParameterError("q", f"array of shape {q.shape}", f"must have shape ({self.nq},)")
        return q

    def _check_v(self, v: np.ndarray) -> np.ndarray:
        v = np.asarray(v, dtype=float)
        if v.shape != (self.nv,):
            raise ParameterError("v", f"array of shape {v.shape}", f"must have shape ({self.nv},)")
        return v

    def configuration(
        self,
        q_joints: np.ndarray,
        position: Sequence[float] = (0.0, 0.0, 0.0),
        rotation: np.ndarray | None = None,
    ) -> np.ndarray:
        """Full configuration from actuated joint angles and a base pose.

        Args:
            q_joints: Actuated joint angles (n_joints,) [rad], in ``joint_names`` order.
            position: Base position in the world [m].
            rotation: Base orientation R_world_base (3, 3); identity if None.

        Returns:
            q (nq,).
        """
        q_joints = np.asarray(q_joints, dtype=float)
        if q_joints.shape != (self.n_joints,):
            raise ParameterError(
                "q_joints",
                f"array of shape {q_joints.shape}",
                f"must have shape ({self.n_joints},)",
            )
        q = np.empty(self.nq)
        q[:3] = position
        quat = pin.Quaternion(np.eye(3) if rotation is None else np.asarray(rotation, dtype=float))
        quat.normalize()
        q[3:7] = quat.coeffs()
        q[7:] = q_joints
        return q

    # ------------------------------------------------------------------ cached kinematics
    def fk(self, q: np.ndarray) -> pin.Data:
        """Forward kinematics and frame placements of ``q``, cached.

        Returns the internal ``pin.Data`` (``oMi``, ``oMf`` filled) for read-only use; it
        is overwritten by the next query with another ``q``.
        """
        q = self._check_q(q)
        if not np.array_equal(q, self._cache_q):
            pin.forwardKinematics(self.model, self._kd, q)
            pin.updateFramePlacements(self.model, self._kd)
            self._cache_q[:] = q
            self._have_jac = False
            self._have_com = False
        return self._kd

    def _jacobians(self, q: np.ndarray) -> pin.Data:
        data = self.fk(q)
        if not self._have_jac:
            pin.computeJointJacobians(self.model, data, self._cache_q)
            self._have_jac = True
        return data

    def frame_placement(self, q: np.ndarray, frame: str) -> pin.SE3:
        """T_world_frame at ``q`` (a copy)."""
        fid = self.frame_id(frame)
        return pin.SE3(self.fk(q).oMf[fid])

    def frame_position(self, q: np.ndarray, frame: str) -> np.ndarray:
        """Position of ``frame`` in the world at ``q`` (3,) [m]."""
        fid = self.frame_id(frame)
        return self.fk(q).oMf[fid].translation.copy()

    def frame_jacobian(
        self, q: np.ndarray, frame: str, reference: pin.ReferenceFrame = _LWA
    ) -> np.ndarray:
        """Frame Jacobian (6, nv), rows [linear; angular], in ``reference``.

        The default reference is LOCAL_WORLD_ALIGNED: then ``J @ v`` is the frame origin's
        velocity and the frame's angular velocity, both in world axes, for ``v`` in
        Pinocchio's convention.
        """
        fid = self.frame_id(frame)
        data = self._jacobians(q)
        return pin.getFrameJacobian(self.model, data, fid, reference)

    def com(self, q: np.ndarray) -> np.ndarray:
        """Centre of mass in the world (3,) [m]."""
        data = self.fk(q)
        if not self._have_com:
            pin.centerOfMass(self.model, data, pin.KinematicLevel.POSITION, False)
            self._have_com = True
        return data.com[0].copy()

    def com_jacobian(self, q: np.ndarray) -> np.ndarray:
        """CoM Jacobian (3, nv) in world axes."""
        q = self._check_q(q)
        return pin.jacobianCenterOfMass(self.model, self.data, q, False).copy()

    # ------------------------------------------------------------------ arm quantities (Sec. IV)
    def arm_jacobian(
        self, q: np.ndarray, side: str, v_indices: np.ndarray | None = None
    ) -> np.ndarray:
        """Linear Jacobian (3, n) of the hand point w.r.t. arm joints of ``side``.

        Columns are the 3 arm joints (shoulder pitch, shoulder roll, elbow pitch), or the
        joints at ``v_indices`` (indices in ``v``); rows world x, y, z.
        """
        idx = self._arm_v_idx[check_side(side)] if v_indices is None else v_indices
        fid = self._hand_fid[side]
        return pin.getFrameJacobian(self.model, self._jacobians(q), fid, _LWA)[:3, idx]

    def arm_joint_torques(
        self, q: np.ndarray, side: str, force: np.ndarray, v_indices: np.ndarray | None = None
    ) -> np.ndarray:
        """Eq. (30) tau = J^T F: arm joint torques (n,) [N·m] of a hand force.

        Args:
            q: Configuration (nq,).
            side: "left" or "right".
            force: Force applied ON the hand, world axes (3,) [N].
            v_indices: Indices in ``v`` of the joints (default: the 3 arm joints).
        """
        force = np.asarray(force, dtype=float)
        if force.shape != (3,) or not np.isfinite(force).all():
            raise ParameterError("force", force, "must be a finite array of shape (3,) [N]")
        return self.arm_jacobian(q, side, v_indices).T @ force

    def knee_height(self, q: np.ndarray) -> float:
        """Mean world height of the two knee contact points [m] (the "ground" of Eq. (32))."""
        data = self.fk(q)
        return 0.5 * float(
            data.oMf[self._knee_fid[0]].translation[2] + data.oMf[self._knee_fid[1]].translation[2]
        )

    def hand_height(self, q: np.ndarray, side: str) -> float:
        """Hand height above the knees' contact height, h_hand of Eq. (32) [m].

        h_hand = z(hand contact point) - (z(l_knee) + z(r_knee)) / 2, from kinematics
        only: it depends on the base orientation and the joint angles, not on the base
        position. The mean of both knees is used (smooth, and equal to either knee when
        the robot kneels on both).
        """
        data = self.fk(q)
        return float(data.oMf[self._hand_fid[check_side(side)]].translation[2]) - self.knee_height(
            q
        )

    def hand_height_and_rate(self, q: np.ndarray, v: np.ndarray, side: str) -> HandHeight:
        """h_hand and its time derivative for velocity ``v`` (nv,) [m, m/s] (Eq. (32) inputs)."""
        v = self._check_v(v)
        data = self._jacobians(q)
        model = self.model
        j_hand = pin.getFrameJacobian(model, data, self._hand_fid[check_side(side)], _LWA)[2]
        j_l = pin.getFrameJacobian(model, data, self._knee_fid[0], _LWA)[2]
        j_r = pin.getFrameJacobian(model, data, self._knee_fid[1], _LWA)[2]
        rate = float((j_hand - 0.5 * (j_l + j_r)) @ v)
        return HandHeight(self.hand_height(q, side), rate)


# ----------------------------------------------------------------------------------
#: [rad] smallest distance of every ``q_stand`` joint angle from its limits (wbcomp's
#: choice: a posture held exactly on a limit leaves IK and filter rounding outside it).
STAND_LIMIT_MARGIN = 1e-6


def solve_stand(
    robot: Robot, recipe: StandRecipe, tol: float = 1e-10, max_iter: int = 30
) -> np.ndarray:
    """Standing configuration of ``recipe`` (see :class:`StandRecipe`).

    Unknowns: base position (x, y, z), a common offset of the hip-pitch joints and one of
    the ankle-pitch joints. Residuals: soles' midpoint at x = y = 0, mean sole height 0,
    mean sole tilt about y 0, CoM x over the soles' midpoint. Solved by Newton's method
    with a finite-difference Jacobian (once, at load).

    Raises:
        RobotDescriptionError: No solution, or the soles end up not flat on z = 0.
    """
    q0 = pin.neutral(robot.model)
    for name, angle in recipe.joints.items():
        q0[robot.joint_q_index(name)] = angle
    hip = np.array([robot.joint_q_index(n) for n in recipe.hip_pitch])
    ankle = np.array([robot.joint_q_index(n) for n in recipe.ankle_pitch])
    l_sole, r_sole = robot.frame_id(robot.frames.l_sole), robot.frame_id(robot.frames.r_sole)

    def config(u: np.ndarray) -> np.ndarray:
        q = q0.copy()
        q[:3] = u[:3]
        q[hip] += u[3]
        q[ankle] += u[4]
        return q

    def residual(u: np.ndarray) -> np.ndarray:
        q = config(u)
        data = robot.fk(q)
        tl, tr = data.oMf[l_sole], data.oMf[r_sole]
        mid = 0.5 * (tl.translation + tr.translation)
        tilt = 0.5 * (tl.rotation[0, 2] + tr.rotation[0, 2])
        return np.array([mid[0], mid[1], mid[2], tilt, robot.com(q)[0] - mid[0]])

    u = np.zeros(5)
    r = residual(u)
    for _ in range(max_iter):
        if np.max(np.abs(r)) < tol:
            break
        jac = np.empty((5, 5))
        for i in range(5):
            du = np.zeros(5)
            du[i] = 1e-7
            jac[:, i] = (residual(u + du) - residual(u - du)) / 2e-7
        u = u - np.linalg.lstsq(jac, r, rcond=None)[0]
        r = residual(u)
    q = config(u)
    data = robot.fk(q)
    for fid in (l_sole, r_sole):
        placement = data.oMf[fid]
        if (
            abs(placement.translation[2]) > 1e-8
            or np.linalg.norm(placement.rotation[:, 2] - [0, 0, 1]) > 1e-8
        ):
            raise RobotDescriptionError(
                f"{robot.name}: q_stand recipe does not put both soles flat on the ground "
                f"(sole {robot.frame_names[fid]} at z={placement.translation[2]:.3g}); "
                "make it left/right symmetric"
            )
    # Strictly inside: a joint held on a limit is clamped at every tick by rounding.
    margin = STAND_LIMIT_MARGIN
    outside = (q[7:] <= robot.q_min + margin) | (q[7:] >= robot.q_max - margin)
    if outside.any():
        names = [robot.joint_names[i] for i in np.flatnonzero(outside)]
        raise RobotDescriptionError(
            f"{robot.name}: q_stand is not strictly inside the joint limits of {names} "
            f"(keep it {STAND_LIMIT_MARGIN:g} rad inside)"
        )
    return q


def available_robots() -> tuple[str, ...]:
    """Names of the robot descriptions shipped in ``robots/``."""
    root = robots_dir()
    if not root.is_dir():
        return ()
    return tuple(sorted(p.name for p in root.iterdir() if (p / "robot.yaml").is_file()))


def load_robot(name_or_path: str | Path = "bhr6p") -> Robot:
    """Load a robot by name ("bhr6p", "talos") or from a description folder / file.

    Args:
        name_or_path: A shipped robot name, a folder holding ``robot.yaml`` (and
            ``robot.urdf``), a ``robot.yaml`` file, or a URDF file with a ``robot.yaml``
            beside it.

    Raises:
        NameLookupError: Unknown robot name (lists the shipped robots).
        RobotDescriptionError: Missing or invalid files.
    """
    if not isinstance(name_or_path, str | Path):
        raise ParameterError(
            "name_or_path", name_or_path, "must be a robot name or a path (str or Path)"
        )
    path = Path(name_or_path)
    # A bare name ("talos") always means a shipped robot, even if a folder of that name
    # exists in the working directory; pass "./talos" to load such a folder.
    if isinstance(name_or_path, str) and "/" not in name_or_path and path.suffix == "":
        candidate = robots_dir() / name_or_path / "robot.yaml"
        if candidate.is_file():
            return Robot(load_description(candidate))
        if not path.is_dir():
            raise NameLookupError("robot", name_or_path, available_robots())
    if path.is_dir():
        yaml_path = path / "robot.yaml"
    elif path.suffix in (".yaml", ".yml"):
        yaml_path = path
    elif path.suffix == ".urdf":
        yaml_path = path.parent / "robot.yaml"
    else:
        raise RobotDescriptionError(f"{path}: not a robot name, folder, robot.yaml or URDF")
    if not yaml_path.is_file():
        raise RobotDescriptionError(
            f"{yaml_path} not found: a robot needs a robot.yaml beside its URDF "
            "(frame roles, arm joints, contacts)"
        )
    description = load_description(yaml_path)
    if path.suffix == ".urdf" and path.resolve() != description.urdf_path:
        raise RobotDescriptionError(f"{yaml_path} describes {description.urdf_path}, not {path}")
    return Robot(description)
