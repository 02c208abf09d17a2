"""Impact estimation for the compliant arms: Eq. (32) and the kinematic hand height.

The hands carry no force sensor. The paper estimates the hand impact from a virtual
spring-damper mounted between each hand and the ground (Fig. 5b):

    F = -K·min(h - h0, 0) - B·min(ḣ, 0)                                  (32)

where h is the hand height above the ground, taken equal to the knees' contact height
(the knees are on the ground while the arms cushion), ḣ its rate, K, B the stiffness and
damping and h0 > 0 the rest length, so that the force (and the arm compliance it drives)
starts slightly before the real contact. Only the vertical direction is used: the gloves
slide on the ground.

Reading of Eq. (32). Taken literally its damping term is non-zero whenever the hand moves
down, even a metre above the ground, which would make the arms yield during the whole
fall. The paper's text defines K, B, h0 as "the stiffness, damping, and the original
length of the virtual spring-damping model": the virtual element only exists once it is
compressed, i.e. once h < h0. wbcomp therefore gates the damping term by h < h0:

    F = K·max(h0 - h, 0) + B·max(-ḣ, 0)·[h < h0]

which is zero above h0, never negative (no tension, as the paper requires), and whose
damping acts only on downward velocity. ``ImpactConfig.damping_gate = False`` gives Eq. (32)
as printed (the ``printed`` arm presets).

Sources of the values: the paper gives none; K = 2e5 N/m, B = 1e5 N·s/m and h0 = 0.06 m
are those of the public code base of the BHR robot line.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from ..exceptions import ParameterError
from .config import ImpactConfig

SIDES: tuple[str, str] = ("left", "right")


class VirtualImpactModel:
    """Virtual hand-ground spring-damper of Eq. (32), vectorised over the hands.

    Args:
        stiffness: K [N/m] (> 0).
        damping: B [N·s/m] (> 0).
        rest_height: h0 [m] (> 0).
        damping_gate: damping only while ``h < h0`` (wbcomp's reading); False: as printed.

    Example:
        >>> model = VirtualImpactModel()
        >>> model.force(np.array([0.08, 0.05]), np.array([-1.0, -0.1]))
        array([    0., 12000.])
    """

    def __init__(
        self,
        stiffness: float = 2.0e5,
        damping: float = 1.0e5,
        rest_height: float = 0.06,
        damping_gate: bool = True,
    ) -> None:
        self.config = ImpactConfig(
            stiffness=stiffness,
            damping=damping,
            rest_height=rest_height,
            damping_gate=damping_gate,
        )

    @classmethod
    def from_config(cls, config: ImpactConfig) -> VirtualImpactModel:
        """Build from an :class:`ImpactConfig`."""
        return cls(config.stiffness, config.damping, config.rest_height, config.damping_gate)

    @property
    def stiffness(self) -> float:
        """K [N/m]."""
        return self.config.stiffness

    @property
    def damping(self) -> float:
        """B [N·s/m]."""
        return self.config.damping

    @property
    def rest_height(self) -> float:
        """h0 [m]."""
        return self.config.rest_height

    def force(self, height: Any, velocity: Any) -> np.ndarray:
        """Estimated vertical ground reaction on the hands, Eq. (32).

        Args:
            height: hand heights h above the ground (knees) [m], scalar or array.
            velocity: hand vertical velocities ḣ [m/s], same shape (broadcast).

        Returns:
            F >= 0 [N], upward force on each hand, same (broadcast) shape as the inputs.
        """
        h = np.asarray(height, dtype=float)
        hd = np.asarray(velocity, dtype=float)
        if not (np.all(np.isfinite(h)) and np.all(np.isfinite(hd))):
            raise ParameterError("height/velocity", (height, velocity), "must be finite")
        compression = np.maximum(self.config.rest_height - h, 0.0)
        approach = np.maximum(-hd, 0.0)
        if self.config.damping_gate:
            approach = np.where(compression > 0.0, approach, 0.0)
        return self.config.stiffness * compression + self.config.damping * approach

    def force_vector(self, height: Any, velocity: Any) -> np.ndarray:
        """Eq. (32) as world-frame force vectors [N], shape (..., 3) (x, y zero: gloves slide)."""
        f = self.force(height, velocity)
        out = np.zeros((*f.shape, 3))
        out[..., 2] = f
        return out


class HandState(NamedTuple):
    """Hand heights and vertical velocities relative to the knees.

    Attributes:
        height: (2,) [m] height of the left and right hand above the knees' contact height.
        velocity: (2,) [m/s] rate of ``height``.
    """

    height: np.ndarray
    velocity: np.ndarray


class HandHeightEstimator:
    """Kinematic estimate of the hand heights above the knees from the IMU and the encoders.

    Implements the input side of Eq. (32): "according to the torso posture angle, torso
    angular velocity, actual joint angles and angular velocities of the whole body, we can
    obtain the actual hand position and velocity relative to the ground (knee) in the
    vertical direction". The floating-base configuration is rebuilt from the IMU orientation
    ``R_world_imu`` and the joint encoders; the rotation of the IMU frame relative to the
    base (which depends on the waist joints when the IMU sits on the torso) is taken from the
    model. The base position is irrelevant for a height difference and is set to zero. The
    base angular velocity is solved from the gyro and the joint rates; the base linear
    velocity moves hands and knees alike, cancels in the difference and is set to zero.

    Two references for "hand" and "knee" (``reference``):

    * ``"frames"`` (default): :meth:`wbcomp.Robot.hand_height_and_rate`, the hand contact
      frame minus the mean of the two knee contact frames;
    * ``"contact_points"``: the lowest point of each hand's contact pad minus the lowest
      point of both knee pads, or of the pads listed in ``ground_bodies`` (the points of
      ``robot.contact_bodies``, i.e. the robot's own pad geometry, no ground truth).
      When the knees are on the ground this is the height of the hand pad above the
      ground, what a contact actually sees: the frames
      are the pads' reference points, which are not their lowest points once the arm or
      the shank is tilted (about 1 cm on BHR-6P's kneeling posture). The rate is that of
      the current lowest points.

    Args:
        robot: a :class:`wbcomp.Robot`.
        reference: ``"frames"`` or ``"contact_points"``.
        ground_bodies: with ``"contact_points"``, the contact bodies whose lowest point is
            taken as the ground (default: the two knees, as in the paper). Listing the
            soles too keeps the estimate right while the knees are off the ground (before
            they touch, or when they bounce), as long as some listed pad is on the ground.
    """

    REFERENCES = ("frames", "contact_points")

    def __init__(
        self,
        robot: Any,
        reference: str = "frames",
        ground_bodies: tuple[str, ...] | None = None,
    ) -> None:
        if reference not in self.REFERENCES:
            raise ParameterError("reference", reference, f"must be one of {self.REFERENCES}")
        self.robot = robot
        self.reference = reference
        self._imu = robot.frames.imu
        self._v = np.zeros(robot.nv)
        if reference == "contact_points":
            bodies = {b.name: b for b in robot.contact_bodies}
            frames = robot.frames
            hand_frames = (frames.l_hand, frames.r_hand)
            self._hand_points = [self._pad(bodies, f) for f in hand_frames]
            self._hand_frame = list(hand_frames)
            if ground_bodies is None:
                ground = [(frames.l_knee, self._pad(bodies, frames.l_knee)),
                          (frames.r_knee, self._pad(bodies, frames.r_knee))]  # fmt: skip
            else:
                unknown = [n for n in ground_bodies if n not in bodies]
                if unknown or not ground_bodies:
                    raise ParameterError(
                        "ground_bodies", ground_bodies,
                        f"must be contact bodies of the robot: {', '.join(bodies)}",
                    )  # fmt: skip
                ground = [(bodies[n].frame, np.asarray(bodies[n].points, dtype=float))
                          for n in ground_bodies]  # fmt: skip
            self._knee_frame = [g[0] for g in ground]
            self._knee_points = [g[1] for g in ground]

    @staticmethod
    def _pad(bodies: dict[str, Any], frame: str) -> np.ndarray:
        """(n, 3) [m] contact points of the pad attached to ``frame`` (the frame origin if none)."""
        for body in bodies.values():
            if body.frame == frame:
                return np.asarray(body.points, dtype=float)
        return np.zeros((1, 3))

    def configuration(self, R_world_imu: np.ndarray, q_joints: np.ndarray) -> np.ndarray:
        """Floating-base configuration (nq,) with the base orientation from the IMU, base at 0.

        Args:
            R_world_imu: (3, 3) IMU orientation.
            q_joints: (n_joints,) [rad] encoder positions in ``robot.joint_names`` order.
        """
        robot = self.robot
        R = np.asarray(R_world_imu, dtype=float)
        if R.shape != (3, 3) or not np.all(np.isfinite(R)):
            raise ParameterError("R_world_imu", R, "must be a finite (3, 3) rotation matrix")
        q0 = robot.configuration(q_joints)
        R_base_imu = robot.frame_placement(q0, self._imu).rotation
        return robot.configuration(q_joints, rotation=R @ R_base_imu.T)

    def velocity(
        self, q: np.ndarray, angular_velocity_imu: np.ndarray, v_joints: np.ndarray
    ) -> np.ndarray:
        """Generalised velocity (nv,): base angular rate from the gyro, base linear rate zero.

        Args:
            q: (nq,) configuration from :meth:`configuration`.
            angular_velocity_imu: (3,) [rad/s] gyro, imu frame.
            v_joints: (n_joints,) [rad/s] encoder velocities.
        """
        robot = self.robot
        w = np.asarray(angular_velocity_imu, dtype=float)
        qd = np.asarray(v_joints, dtype=float)
        if w.shape != (3,) or qd.shape != (robot.n_joints,):
            raise ParameterError(
                "angular_velocity_imu/v_joints", (w.shape, qd.shape),
                f"must have shapes (3,) and ({robot.n_joints},)",
            )  # fmt: skip
        J = robot.frame_jacobian(q, self._imu, pin.ReferenceFrame.LOCAL)[3:]
        # imu angular velocity (imu frame) = J[:, 3:6] w_base + J[:, 6:] qd, J[:, 3:6] = R_imu_base
        v = self._v
        v[:3] = 0.0
        v[3:6] = J[:, 3:6].T @ (w - J[:, 6:] @ qd)
        v[6:] = qd
        return v.copy()

    def _lowest(
        self, q: np.ndarray, v: np.ndarray, frame: str, points: np.ndarray
    ) -> tuple[float, float]:
        """Height [m] and vertical rate [m/s] of the lowest of ``points`` (in ``frame``)."""
        robot = self.robot
        T = robot.fk(q).oMf[robot.frame_id(frame)]
        R = T.rotation
        # z of every point: p_z + R[2] . r_local
        z = points @ R[2] + T.translation[2]
        i = int(np.argmin(z))
        r = R @ points[i]  # lever arm, world axes
        J = robot.frame_jacobian(q, frame)  # LOCAL_WORLD_ALIGNED
        lin_z = float(J[2] @ v)
        wx = float(J[3] @ v)
        wy = float(J[4] @ v)
        # z component of w x r
        return float(z[i]), lin_z + wx * r[1] - wy * r[0]

    def heights(self, q: np.ndarray, v: np.ndarray) -> HandState:
        """Hand heights and rates relative to the knees of a configuration and velocity.

        Args:
            q: (nq,) configuration.
            v: (nv,) velocity.
        """
        h = np.empty(2)
        hd = np.empty(2)
        if self.reference == "frames":
            for i, side in enumerate(SIDES):
                h[i], hd[i] = self.robot.hand_height_and_rate(q, v, side)
            return HandState(height=h, velocity=hd)
        knees = [
            self._lowest(q, v, frame, pts)
            for frame, pts in zip(self._knee_frame, self._knee_points, strict=True)
        ]
        knee_z, knee_rate = min(knees)
        for i in range(2):
            z, rate = self._lowest(q, v, self._hand_frame[i], self._hand_points[i])
            h[i] = z - knee_z
            hd[i] = rate - knee_rate
        return HandState(height=h, velocity=hd)

    def estimate(
        self,
        R_world_imu: np.ndarray,
        angular_velocity_imu: np.ndarray,
        q_joints: np.ndarray,
        v_joints: np.ndarray,
    ) -> HandState:
        """Hand heights and vertical rates relative to the knees, left then right.

        Args:
            R_world_imu: (3, 3) IMU orientation (``Observation.imu.orientation``).
            angular_velocity_imu: (3,) [rad/s] gyro, in the imu frame.
            q_joints: (n_joints,) [rad] joint encoder positions.
            v_joints: (n_joints,) [rad/s] joint encoder velocities.
        """
        q = self.configuration(R_world_imu, q_joints)
        v = self.velocity(q, angular_velocity_imu, v_joints)
        return self.heights(q, v)
