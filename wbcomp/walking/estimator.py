"""State estimation for walking from the robot's sensors only (encoders, IMU, ankle F/T).

Everything the CoM stabilizer (Eqs. (27)-(29)), the posture feedback and the ankle
compliance (Eqs. (18)-(21)) need is estimated here, once per control tick, from an
:class:`~wbcomp.interfaces.Observation`:

**Base pose** (orientation from the IMU, position from the stance-foot assumption). The
forward kinematics is evaluated with the floating base at the identity, so every frame is
known in the *base* frame. The IMU gives ``R_world_imu``, hence
``R_world_base = R_world_imu R_base_imuᵀ``. The base position follows from the assumption
that the loaded feet stand where the footstep plan put them: each foot ``i`` implies a base
position ``p_i^plan - R_world_base p_i^base`` and these are blended with weights ``w_i``
proportional to the measured vertical forces (the planned contacts when the robot is not
supported).

**CoM and DCM.** ``x_c = Σ w_i (p_i^plan + R (c^base - p_i^base))``, and with the stance feet
at rest ``ẋ_c = ω × R (c^base - p̄^base) + R (ċ^base - Σ w_i ṗ_i^base)``: the velocities of
the CoM and the soles relative to the base come from the encoder velocities (the
kinematics with the base at rest, i.e. ``J q̇``), the base angular velocity ``ω`` from the
gyroscope minus the waist motion. The DCM is ``ξ = x_c + b ẋ_c`` (Eq. (24)).

**ZMP and VRP.** Each F/T sensor measures the wrench ``(f, τ)`` the foot exerts on the robot
(that of the ground on the massless foot) about the sensor point, in the sensor frame. The
centre of pressure on the sole plane ``z = -d`` of the sensor frame (``d`` = sensor height
above the sole, 0.03 m on BHR-6P) is ``p = ((-τ_y - d f_x)/f_z, (τ_x - d f_y)/f_z, -d)``.
The per-foot CoPs, mapped to the world with the estimated sensor poses, are averaged with
the vertical forces of the loaded feet into the measured ZMP; the measured VRP is
``ZMP + z_c e_z`` (Eq. (22) with the VRP placed z_c above the ground, as the pattern does).

**Torso tilt.** Roll and pitch of ``R_world_torso`` in the heading frame (yaw removed), and
the roll/pitch rates from the gyroscope.

The per-tick work is a handful of Pinocchio calls (one ``centerOfMass`` pass with
velocities, 6 frame placements, 3 frame velocities) and the algebra above as one law on
scalars (:func:`wbcomp.walking._estimation.estimate_state`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
import pinocchio as pin

from ..config import ConfigBase, NonNegative, Positive
from ..exceptions import ParameterError
from ._estimation import OUT_ROWS, estimate_state

__all__ = ["EstimatorConfig", "StateEstimate", "StateEstimator"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class EstimatorConfig(ConfigBase):
    """Settings of :class:`StateEstimator`.

    The paper gives no estimator thresholds: every number here is wbcomp's estimate.

    Attributes:
        contact_force: [N] vertical force above which a foot counts as loaded (it then
            enters the measured ZMP and anchors the base position).
        support_force: [N] total vertical force below which the robot is not standing on
            its feet (hoisted, or falling): the stabilizer and posture feedback are then
            paused by the walking controller.
    """

    contact_force: Annotated[float, Positive] = 30.0
    support_force: Annotated[float, NonNegative] = 150.0


@dataclass(eq=False)
class StateEstimate:
    """The estimate of one tick.

    Arrays are buffers owned by the estimator, overwritten by the next
    :meth:`StateEstimator.update` (copy what you keep).

    Attributes:
        com: CoM x_c in the plan's world frame (3,) [m].
        com_velocity: ẋ_c (3,) [m/s].
        dcm: DCM ξ = x_c + b ẋ_c (3,) [m].
        zmp: Measured ZMP (3,) [m] (last valid value when no foot is loaded).
        vrp: Measured VRP = ZMP + z_c e_z (3,) [m].
        cop: Per-foot CoP in the world (2, 3) [m] (last valid value of an unloaded foot).
        wrench: Per-foot ``[f_z, τ_x, τ_y]`` in the sole frame about the torque
            reference point, (2, 3) [N, N·m, N·m]: the inputs of Eq. (18).
        fz: Measured vertical forces (2,) [N] (a view of ``wrench[:, 0]``).
        loaded: Feet whose vertical force exceeds ``contact_force`` (2,) bool.
        weights: Anchor weights of the feet (2,) [-], summing to 1.
        total_force: Sum of the vertical forces [N].
        supported: ``total_force >= support_force``.
        tilt: Torso [roll, pitch] in the heading frame (2,) [rad].
        tilt_rate: Torso [roll rate, pitch rate] in the heading frame (2,) [rad/s].
        R_world_base: Estimated base orientation (3, 3).
        base_position: Estimated base position (3,) [m].
        sole_position: Sole centres in the world by kinematics from the estimated base
            pose (2, 3) [m] (leg odometry of a swinging foot).
        sole_yaw: Sole headings about the world z axis by kinematics from the IMU
            orientation (2,) [rad].
    """

    com: np.ndarray
    com_velocity: np.ndarray
    dcm: np.ndarray
    zmp: np.ndarray
    vrp: np.ndarray
    cop: np.ndarray
    wrench: np.ndarray
    fz: np.ndarray
    loaded: np.ndarray
    weights: np.ndarray
    total_force: float
    supported: bool
    tilt: np.ndarray
    tilt_rate: np.ndarray
    R_world_base: np.ndarray
    base_position: np.ndarray
    sole_position: np.ndarray
    sole_yaw: np.ndarray


class StateEstimator:
    """CoM, DCM, ZMP/VRP, foot wrenches and torso tilt from sensor readings.

    Args:
        robot: A :class:`wbcomp.Robot` (model, frames ``l_sole``, ``r_sole``, ``l_ft``,
            ``r_ft``, ``imu``, ``torso``).
        com_height: z_c, height of the VRP above the ZMP [m] (> 0).
        dt: Control period [s] (for the velocity filter).
        config: Estimator settings.
        g: Gravity [m/s²] (> 0), for b = sqrt(z_c / g).
        torque_reference: Point the per-foot torques of :attr:`StateEstimate.wrench` are
            expressed about, in each sole frame, (3,) or (2, 3) [m]; ``None``: the F/T
            sensor itself (its raw torque).

    Raises:
        ParameterError: Non-positive ``com_height``, ``dt`` or ``g``.
    """

    def __init__(
        self,
        robot: Any,
        com_height: float,
        dt: float,
        config: EstimatorConfig | None = None,
        g: float = 9.81,
        torque_reference: np.ndarray | None = None,
    ) -> None:
        for name, value in (("com_height", com_height), ("dt", dt), ("g", g)):
            if not math.isfinite(value) or value <= 0:
                raise ParameterError(name, value, "must be finite and > 0")
        self.robot = robot
        self.config = config if config is not None else EstimatorConfig()
        self.com_height = float(com_height)
        self.b = math.sqrt(com_height / g)
        self.dt = float(dt)
        model = robot.model
        self._model = model
        self._data = model.createData()
        frames = robot.frames
        fid = model.getFrameId
        self._sole_ids = (fid(frames.l_sole), fid(frames.r_sole))
        self._ft_ids = (fid(frames.l_ft), fid(frames.r_ft))
        self._imu_id = fid(frames.imu)
        self._torso_id = fid(frames.torso)
        self._q = pin.neutral(model)
        self._q[:7] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        self._v = np.zeros(model.nv)
        # Fixed foot geometry: sensor pose in the sole frame, sole-plane depth below it.
        pin.framesForwardKinematics(model, self._data, robot.q_stand)
        R_sole_ft = []
        depth = []
        p_sole_ft = []
        for s, f in zip(self._sole_ids, self._ft_ids, strict=True):
            T_sole_ft = self._data.oMf[s].inverse() * self._data.oMf[f]
            R_sole_ft.append(T_sole_ft.rotation.copy())
            depth.append(float(T_sole_ft.translation[2]))
            p_sole_ft.append(T_sole_ft.translation.copy())
        #: F/T sensor positions in the sole frames (2, 3) [m].
        self.sensor_offset = np.array(p_sole_ft)
        if torque_reference is None:
            ref = self.sensor_offset.copy()
        else:
            ref = np.array(np.broadcast_to(np.asarray(torque_reference, dtype=float), (2, 3)))
            if not np.all(np.isfinite(ref)):
                raise ParameterError("torque_reference", torque_reference, "must be finite [m]")
        #: Torque reference points in the sole frames (2, 3) [m].
        self.torque_reference = ref
        self._lever = self.sensor_offset - ref  # sensor relative to the reference point
        #: Rotation sensor frame -> sole frame of each foot (2, 3, 3).
        self.R_sole_ft = np.array(R_sole_ft)
        self._rotate_wrench = not np.allclose(self.R_sole_ft, np.eye(3), atol=1e-12)
        #: Height d of each F/T sensor above its sole plane (2,) [m] (the sensor's z in
        #: the sole frame; the sensor's z axis is assumed normal to the sole).
        self.sensor_height = np.array(depth)

        out = np.zeros((OUT_ROWS, 3))  # every estimate, as the law writes it
        out[0:3] = np.eye(3)
        out[15, :2] = 0.5
        self._out = out
        self.estimate = StateEstimate(
            com=out[9],
            com_velocity=out[10],
            dcm=out[11],
            zmp=out[12],
            vrp=out[13],
            cop=out[5:7],
            wrench=out[3:5],
            fz=out[3:5, 0],
            loaded=np.zeros(2, dtype=bool),
            weights=out[15, :2],
            total_force=0.0,
            supported=False,
            tilt=out[16, :2],
            tilt_rate=out[17, :2],
            R_world_base=out[0:3],
            base_position=out[14],
            sole_position=out[7:9],
            sole_yaw=out[18, :2],
        )
        self._sensors = np.zeros((8, 3))
        self._params = np.array(
            [
                self.config.contact_force,
                self.config.support_force,
                self.b,
                self.com_height,
                *self.sensor_height.tolist(),
            ]
        )
        #: The (left, right) sole orientations in the base frame by the encoders' kinematics
        #: at the last update, (3, 3) each (the standing configuration's before the first).
        self.R_base_soles = (
            self._data.oMf[self._sole_ids[0]].rotation.copy(),
            self._data.oMf[self._sole_ids[1]].rotation.copy(),
        )

    def sole_rotations(self, out: np.ndarray | None = None) -> np.ndarray:
        """Real orientations of the soles, ``R_world_sole`` (2, 3, 3), of the last update.

        Kinematics from the encoders (:attr:`R_base_soles`) with the base orientation
        estimated from the IMU (:attr:`StateEstimate.R_world_base`).

        Args:
            out: Optional (2, 3, 3) array for the result.

        Returns:
            ``out``, or a new (2, 3, 3) array: the (left, right) ``R_world_sole``.
        """
        res = np.empty((2, 3, 3)) if out is None else out
        R = self.estimate.R_world_base
        np.matmul(R, self.R_base_soles[0], out=res[0])
        np.matmul(R, self.R_base_soles[1], out=res[1])
        return res

    def update(
        self,
        q_joints: np.ndarray,
        v_joints: np.ndarray,
        R_world_imu: np.ndarray,
        gyro: np.ndarray,
        ft_force: tuple[np.ndarray, np.ndarray],
        ft_torque: tuple[np.ndarray, np.ndarray],
        foot_position: np.ndarray,
        planned_contact: np.ndarray,
    ) -> StateEstimate:
        """Estimate the state of one tick.

        Args:
            q_joints: Encoder positions (n_joints,) [rad].
            v_joints: Encoder velocities (n_joints,) [rad/s].
            R_world_imu: IMU orientation (3, 3).
            gyro: IMU angular velocity in the IMU frame (3,) [rad/s].
            ft_force: Forces of the (left, right) F/T sensors, sensor frames, (3,) each [N].
            ft_torque: Torques of the (left, right) F/T sensors, (3,) each [N·m].
            foot_position: Planned sole centres (2, 3) [m] (where the feet are assumed).
            planned_contact: Planned contacts (2,) bool, used when no foot is loaded.

        Returns:
            The estimate (buffers overwritten by the next call).
        """
        est = self.estimate
        frames = self._kinematics(q_joints, v_joints)
        sensors = self._sensors
        sensors[0:3] = R_world_imu
        sensors[3] = gyro
        sensors[4], sensors[5] = ft_force
        sensors[6], sensors[7] = ft_torque
        if self._rotate_wrench:  # F/T axes into the sole axes
            sensors[4:6] = np.einsum("kij,kj->ki", self.R_sole_ft, sensors[4:6])
            sensors[6:8] = np.einsum("kij,kj->ki", self.R_sole_ft, sensors[6:8])
        planned = np.asarray(planned_contact, dtype=float)
        feet = np.asarray(foot_position, dtype=float)
        est.total_force = float(
            estimate_state(
                frames, sensors, feet, planned, self._lever, self._params, self._out, est.loaded
            )
        )
        est.supported = est.total_force >= self.config.support_force
        return est

    def _kinematics(self, q_joints: np.ndarray, v_joints: np.ndarray) -> np.ndarray:
        """The frames of the tick, base frame, the base at rest at the identity (21, 3).

        Rows as :mod:`wbcomp.walking._estimation` lays them out.
        """
        model, data, q, v = self._model, self._data, self._q, self._v
        q[7:] = q_joints
        v[6:] = v_joints
        pin.centerOfMass(model, data, q, v, False)  # placements, velocities, CoM, its rate
        placement, velocity = pin.updateFramePlacement, pin.getFrameVelocity
        soles = [placement(model, data, i) for i in self._sole_ids]
        # every vector and rotation row as one (21, 3) array (one conversion from Pinocchio)
        rows = [s.translation.tolist() for s in soles]
        rows += [placement(model, data, i).translation.tolist() for i in self._ft_ids]
        rows += [velocity(model, data, i, _LWA).linear.tolist() for i in self._sole_ids]
        rows += [data.com[0].tolist(), data.vcom[0].tolist()]
        rows.append(velocity(model, data, self._imu_id, _LWA).angular.tolist())
        for R in (soles[0].rotation, soles[1].rotation):
            rows += R.tolist()
        rows += placement(model, data, self._imu_id).rotation.tolist()
        rows += placement(model, data, self._torso_id).rotation.tolist()
        x = np.array(rows)
        self.R_base_soles = (x[9:12], x[12:15])
        return x
