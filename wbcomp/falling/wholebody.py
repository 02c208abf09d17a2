"""Link between the robot and the reduced fall models: parameters and whole-body mapping.

:class:`WholeBodyFallMap` reads the reduced-model parameters off a :class:`wbcomp.Robot` in
its standing posture (sagittal plane of the left leg; the motion is symmetric) and maps a
reduced-model state back to whole-body joint angles and a base placement:

* knees: the interior knee angle κ of the model's leg triangle (toe edge, knee contact
  point, standing CoM fixed in the thigh) changes the knee joint by Δq = −Δκ / s_knee;
* ankles: held at their standing angle (the foot and shank form the rigid lower leg);
* hips and waist: the flywheel angle ψ (upper body relative to the thigh line) is split,
  a fraction ``waist_share`` on the waist pitch joint and the rest on both hip pitch joints;
* arms: moved from the standing posture to a protective posture (see
  :mod:`wbcomp.falling.protective_motion` and :mod:`wbcomp.falling.arm_posture`);
* base: the whole body is placed so that the soles pivot about their front edge (the
  model's toe pivot, fixed in the world at its standing position) with the lower leg at the
  model's angle. With this placement the knee contact points, hip and waist joint centres
  and the chest contact point are exactly where the reduced model puts them.

The signs s_* are read from the joint axes (world y component of each pitch joint's axis),
so no joint-sign convention is hard-coded; the arms are posed by inverse kinematics, so
they need no shoulder pitch joint.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import RobotDescriptionError
from .arm_posture import arm_chain, shoulder_centre
from .config import ProtectiveMotionConfig
from .pendulum import FallModel, SagittalGeometry

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _rot_y(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


class WholeBodyFallMap:
    """Reduced fall model of a robot and the map from model states to whole-body postures.

    Args:
        robot: the :class:`wbcomp.Robot`.
        config: protective-motion configuration (joint names, margins, overrides).

    Attributes:
        model: the :class:`FallModel` of the robot.
        q_stand_joints: (n_joints,) [rad] standing joint angles.
        q_bent: (nq,) the standing configuration with both elbows at ``elbow_flexion``
            (the start of the protective arm posture).
        arms: side → indices (in ``q_stand_joints``) of its arm chain, torso first.
        signs: joint name → world-y component of its axis (±1 for pitch joints).
    """

    def __init__(self, robot: Any, config: ProtectiveMotionConfig | None = None) -> None:
        self.robot = robot
        self.config = config or ProtectiveMotionConfig()
        cfg = self.config
        j = cfg.joints
        self.q_stand = np.array(robot.q_stand, dtype=float)
        self.q_stand_joints = self.q_stand[7:].copy()
        names = list(robot.joint_names)

        def index(name: str) -> int:
            return int(robot.joint_q_index(name)) - 7

        self.hip = [index(n) for n in j.hip_pitch]
        self.knee = [index(n) for n in j.knee]
        self.ankle = [index(n) for n in j.ankle_pitch]
        self.waist = index(j.waist_pitch)
        self.arms = {side: [index(n) for n in arm_chain(robot, side)] for side in ("left", "right")}
        self.signs = self._axis_signs(
            [*j.hip_pitch, *j.knee, *j.ankle_pitch, j.waist_pitch]
            + [robot.arm_joints[s][2] for s in ("left", "right")]
        )
        self._names = names

        q = self.q_stand
        frames = robot.frames
        T_sole = robot.frame_placement(q, frames.l_sole)
        toe3 = T_sole.translation + T_sole.rotation @ np.array([robot.sole.front, 0.0, 0.0])
        self.toe_world = toe3.copy()
        data = robot.fk(q)
        hip3 = data.oMi[robot.joint_id(j.hip_pitch[0])].translation.copy()
        waist3 = data.oMi[robot.joint_id(j.waist_pitch)].translation.copy()
        knee_joint3 = data.oMi[robot.joint_id(j.knee[0])].translation.copy()
        knee3 = robot.frame_position(q, frames.l_knee)
        chest3 = robot.frame_position(q, frames.chest)
        com3 = robot.com(q)
        has_head = bool(cfg.head_frame) and cfg.head_frame in robot.frame_names
        head3 = robot.frame_position(q, cfg.head_frame) if has_head else chest3
        self.has_head = has_head
        shoulder3 = shoulder_centre(robot, q, "left")
        # arm reach with the protective elbow bend: shoulder centre to hand contact point
        self.q_bent = q.copy()
        for side in ("left", "right"):
            elbow = robot.arm_joints[side][2]
            self.q_bent[robot.joint_q_index(elbow)] = -cfg.elbow_flexion * self.signs[elbow]
        hand = robot.frame_position(self.q_bent, frames.l_hand)
        self.arm_reach = float(np.linalg.norm(hand - shoulder3))

        def xz(p: np.ndarray) -> tuple[float, float]:
            return float(p[0]), float(p[2])

        geometry = SagittalGeometry(
            toe=(float(toe3[0]), 0.0) if abs(toe3[2]) < 1e-6 else xz(toe3),
            knee_joint=xz(knee_joint3),
            knee=xz(knee3),
            mass=xz(com3),
            hip=xz(hip3),
            waist=xz(waist3),
            chest=xz(chest3),
            head=xz(head3),
            shoulder=xz(shoulder3),
        )
        self.T_world_sole_stand = pin.SE3(T_sole)
        self.model = self._fall_model(geometry)
        self.stand_lower_leg_angle = self.model.stand_lower_leg_angle
        self.stand_knee_angle = self.model.knee_angle(self.model.stand_length)

    # ------------------------------------------------------------------ parameters
    def _axis_signs(self, joints: Sequence[str]) -> dict[str, float]:
        robot = self.robot
        model = robot.model
        data = model.createData()
        pin.computeJointJacobians(model, data, self.q_stand)
        signs = {}
        for name in joints:
            jid = robot.joint_id(name)
            col = robot.joint_v_index(name)
            axis = pin.getJointJacobian(model, data, jid, _LWA)[3:, col]
            if abs(axis[1]) < 0.9:
                raise RobotDescriptionError(
                    f"joint {name!r} is not a pitch joint in the standing posture (axis {axis})"
                )
            signs[name] = float(np.sign(axis[1]))
        return signs

    def _fall_model(self, geometry: SagittalGeometry) -> FallModel:
        robot, cfg = self.robot, self.config
        j = cfg.joints
        qs = self.q_stand_joints
        qmin, qmax = np.asarray(robot.q_min), np.asarray(robot.q_max)
        vmax, tmax = np.asarray(robot.v_max), np.asarray(robot.tau_max)
        w = cfg.waist_share

        probe = FallModel(
            geometry=geometry,
            mass=robot.mass,
            leg_length_range=(
                1e-3 + abs(_dist(geometry.knee_joint, geometry.toe)
                           - _dist(geometry.mass, geometry.knee_joint)),
                _dist(geometry.mass, geometry.toe),
            ),
        )  # fmt: skip
        kappa_s = probe.knee_angle(probe.stand_length)
        # knee range -> interior-angle range: Δκ = -s Δq
        k = self.knee[0]
        sk = self.signs[j.knee[0]]
        m = cfg.min_knee_margin
        kappas = (kappa_s - sk * (qmin[k] + m - qs[k]), kappa_s - sk * (qmax[k] - m - qs[k]))
        kappa_lo, kappa_joint_hi = min(kappas), max(kappas)
        kappa_hi = min(kappa_joint_hi, math.pi - 0.02)  # leg triangle of phase 1 stays proper
        kappa_lo = max(kappa_lo, 0.05)
        if not kappa_lo < kappa_s < kappa_hi:
            raise RobotDescriptionError(
                f"standing knee angle {qs[k]:.3f} is not inside the knee range with margin {m}"
            )
        length_range = (
            probe.length_from_knee_angle(kappa_lo),
            probe.length_from_knee_angle(kappa_hi),
        )

        # flywheel range from hip and waist ranges: Δq_hip = -(1-w)ψ/s_h, Δq_waist = wψ/s_w
        mf = cfg.min_flywheel_margin
        lo, hi = -math.inf, math.inf
        h = self.hip[0]
        sh = self.signs[j.hip_pitch[0]]
        if w < 1.0:
            bounds = sorted(
                [-(qmin[h] + mf - qs[h]) * sh / (1.0 - w), -(qmax[h] - mf - qs[h]) * sh / (1.0 - w)]
            )
            lo, hi = max(lo, bounds[0]), min(hi, bounds[1])
        if w > 0.0:
            sw = self.signs[j.waist_pitch]
            wi = self.waist
            bounds = sorted([(qmin[wi] + mf - qs[wi]) * sw / w, (qmax[wi] - mf - qs[wi]) * sw / w])
            lo, hi = max(lo, bounds[0]), min(hi, bounds[1])
        if not lo <= 0.0 <= hi:
            raise RobotDescriptionError("standing hip/waist pitch outside their range with margin")

        rate = math.inf
        if w < 1.0:
            rate = min(rate, float(vmax[h]) / (1.0 - w))
        if w > 0.0:
            rate = min(rate, float(vmax[self.waist]) / w)
        torque = cfg.flywheel_torque_limit or float(sum(tmax[i] for i in self.hip))

        if cfg.flywheel_inertia is not None:
            inertia = cfg.flywheel_inertia
        else:
            data = robot.model.createData()
            pin.ccrba(robot.model, data, self.q_stand, np.zeros(robot.nv))
            inertia = float(data.Ig.inertia[1, 1])

        def pad_stiffness(names: Sequence[str]) -> float:
            bodies = {b.name: b for b in robot.contact_bodies}
            total = 0.0
            for n in names:
                if n not in bodies:
                    raise RobotDescriptionError(f"robot has no contact body {n!r}")
                total += float(bodies[n].stiffness) * len(bodies[n].points)
            return total

        chest_k = cfg.chest_stiffness or pad_stiffness(["chest"])
        knee_k = cfg.knee_stiffness or pad_stiffness(["l_knee", "r_knee"])
        return FallModel(
            geometry=geometry,
            mass=float(robot.mass),
            inertia=inertia,
            leg_length_range=length_range,
            flywheel_range=(float(lo), float(hi)),
            knee_angle_max=kappa_joint_hi,
            flywheel_torque_limit=torque,
            flywheel_rate_limit=rate,
            knee_torque_limit=float(sum(tmax[i] for i in self.knee)),
            knee_rate_limit=float(min(vmax[i] for i in self.knee)),
            waist_share=w,
            torso_stand_pitch=self._torso_pitch(self.q_stand),
            head_radius=cfg.head_radius if self.has_head else 0.0,
            hip_clearance=cfg.hip_clearance,
            shoulder_clearance=self.arm_reach,
            chest_stiffness=chest_k,
            knee_stiffness=knee_k,
        )

    def _torso_pitch(self, q: np.ndarray) -> float:
        R = self.robot.frame_placement(q, self.robot.frames.torso).rotation
        return math.atan2(float(R[0, 2]), float(R[2, 2]))

    # ------------------------------------------------------------------ mapping
    def joint_angles(
        self,
        knee_angle: float,
        flywheel: float,
        arm_left: Sequence[float] | None = None,
        arm_right: Sequence[float] | None = None,
    ) -> np.ndarray:
        """Whole-body joint angles (n_joints,) [rad] for a reduced-model posture.

        Args:
            knee_angle: κ [rad], interior knee angle of the leg triangle.
            flywheel: ψ [rad], upper-body pitch relative to the thigh line (0 standing).
            arm_left: angles [rad] of the left arm chain (``arm_posture.arm_chain``, torso
                first); standing values if None.
            arm_right: same for the right arm.
        """
        j = self.config.joints
        w = self.config.waist_share
        q = self.q_stand_joints.copy()
        dk = knee_angle - self.stand_knee_angle
        for i, name in zip(self.knee, j.knee, strict=True):
            q[i] = self.q_stand_joints[i] - dk / self.signs[name]
        for i, name in zip(self.hip, j.hip_pitch, strict=True):
            q[i] = self.q_stand_joints[i] - (1.0 - w) * flywheel / self.signs[name]
        q[self.waist] = self.q_stand_joints[self.waist] + w * flywheel / self.signs[j.waist_pitch]
        for side, arm in (("left", arm_left), ("right", arm_right)):
            if arm is not None:
                q[self.arms[side]] = np.asarray(arm, dtype=float)
        return q

    def base_placement(self, q_joints: np.ndarray, lower_leg_angle: float) -> pin.SE3:
        """T_world_base placing the soles' front edge on the pivot, lower leg at the model's angle.

        Args:
            q_joints: (n_joints,) [rad] joint angles (ankles at their standing angle).
            lower_leg_angle: [rad] absolute angle of the toe→knee segment.
        """
        robot = self.robot
        q0 = robot.configuration(q_joints)
        T0_sole = robot.frame_placement(q0, robot.frames.l_sole)
        delta = lower_leg_angle - self.stand_lower_leg_angle
        R = _rot_y(delta)
        T_stand = self.T_world_sole_stand
        p = self.toe_world
        T_des = pin.SE3(R @ T_stand.rotation, p + R @ (T_stand.translation - p))
        return T_des * T0_sole.inverse()

    def configuration(self, q_joints: np.ndarray, lower_leg_angle: float) -> np.ndarray:
        """Full configuration (nq,) with the base placed by :meth:`base_placement`."""
        T = self.base_placement(q_joints, lower_leg_angle)
        return self.robot.configuration(q_joints, T.translation, T.rotation)


def _dist(p: tuple[float, float], q: tuple[float, float]) -> float:
    return math.hypot(p[0] - q[0], p[1] - q[1])
