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
velocities, 6 frame placements, 3 frame velocities) and small in-place numpy algebra on
preallocated buffers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
import pinocchio as pin

from ..config import ConfigBase, NonNegative, Positive
from ..control._kernels import blas_products_match
from ..exceptions import ParameterError
from ._kernels import estimate as _estimate_kernel

__all__ = ["EstimatorConfig", "StateEstimate", "StateEstimator"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class EstimatorConfig(ConfigBase):
    """Settings of :class:`StateEstimator`.

    Attributes:
        contact_force: [N] vertical force above which a foot counts as loaded (it then
            enters the measured ZMP and anchors the base position).
        support_force: [N] total vertical force below which the robot is not standing on
            its feet (hoisted, or falling): the stabilizer and posture feedback are then
            paused by the walking controller.
        com_velocity_cutoff: [Hz] first-order low-pass on the CoM velocity estimate
            (``None``: unfiltered).
    """

    contact_force: Annotated[float, Positive] = 30.0
    support_force: Annotated[float, NonNegative] = 150.0
    com_velocity_cutoff: Annotated[float, Positive] | None = None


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


def _plain_inputs(
    R: Any, gyro: Any, force: tuple[Any, Any], torque: tuple[Any, Any], feet: Any
) -> bool:
    """Whether the sensor inputs are float64 arrays of the documented shapes.

    The compiled update takes nothing else (numba would compile for any type and does
    not check shapes).
    """
    f0, f1 = force
    t0, t1 = torque
    nd = np.ndarray
    if not (
        type(R) is nd
        and type(gyro) is nd
        and type(f0) is nd
        and type(f1) is nd
        and type(t0) is nd
        and type(t1) is nd
        and type(feet) is nd
    ):
        return False
    f64 = _F64
    return (
        R.dtype == f64
        and gyro.dtype == f64
        and f0.dtype == f64
        and f1.dtype == f64
        and t0.dtype == f64
        and t1.dtype == f64
        and feet.dtype == f64
        and R.shape == (3, 3)
        and gyro.shape == f0.shape == f1.shape == t0.shape == t1.shape == (3,)
        and feet.shape == (2, 3)
    )


_F64 = np.dtype(np.float64)


def _floats3(x: np.ndarray) -> list[float]:
    """A 3-vector as Python floats (``tolist`` of a float64 array, without a copy)."""
    if type(x) is np.ndarray and x.dtype == np.float64:
        return x.tolist()
    return np.asarray(x, dtype=float).reshape(3).tolist()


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
        self._local = np.zeros(3)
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
        self._shift_torque = bool(np.any(self._lever != 0.0))
        #: Rotation sensor frame -> sole frame of each foot (2, 3, 3).
        self.R_sole_ft = np.array(R_sole_ft)
        self._rotate_wrench = not np.allclose(self.R_sole_ft, np.eye(3), atol=1e-12)
        #: Height d of each F/T sensor above its sole plane (2,) [m] (the sensor's z in
        #: the sole frame; the sensor's z axis is assumed normal to the sole).
        self.sensor_height = np.array(depth)
        alpha = (
            1.0
            if self.config.com_velocity_cutoff is None
            else -math.expm1(-2.0 * math.pi * self.config.com_velocity_cutoff * self.dt)
        )
        self._alpha = alpha

        z3 = np.zeros(3)
        self.estimate = StateEstimate(
            com=z3.copy(),
            com_velocity=z3.copy(),
            dcm=z3.copy(),
            zmp=z3.copy(),
            vrp=z3.copy(),
            cop=np.zeros((2, 3)),
            wrench=np.zeros((2, 3)),
            fz=np.zeros(2),
            loaded=np.zeros(2, dtype=bool),
            weights=np.full(2, 0.5),
            total_force=0.0,
            supported=False,
            tilt=np.zeros(2),
            tilt_rate=np.zeros(2),
            R_world_base=np.eye(3),
            base_position=z3.copy(),
            sole_position=np.zeros((2, 3)),
            sole_yaw=np.zeros(2),
        )
        self.estimate.fz = self.estimate.wrench[:, 0]
        self._force = np.zeros((2, 3))
        self._torque = np.zeros((2, 3))
        self._started = False
        #: The (left, right) sole orientations in the base frame by the encoders' kinematics
        #: at the last update, (3, 3) each (the standing configuration's before the first).
        self.R_base_soles = (
            self._data.oMf[self._sole_ids[0]].rotation.copy(),
            self._data.oMf[self._sole_ids[1]].rotation.copy(),
        )
        # compiled update (wbcomp.walking._kernels.estimate): F/T axes along the soles'
        # and numpy's 3x3 BLAS products reproduced on this machine
        self._compiled = (
            _estimate_kernel is not None and not self._rotate_wrench and blas_products_match()
        )
        self._kernel_params = np.array(
            [
                self.config.contact_force,
                self.config.support_force,
                self._alpha,
                self.b,
                self.com_height,
                1.0 if self._shift_torque else 0.0,
                0.0,  # velocity filter started
            ]
        )

    def reset(self) -> None:
        """Forget the filter state (the next update starts the velocity filter afresh)."""
        self._started = False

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
        model, data, est, cfg = self._model, self._data, self.estimate, self.config
        q, v = self._q, self._v
        q[7:] = q_joints
        v[6:] = v_joints
        # One pass: placements, joint velocities (base at rest at the identity), CoM and
        # its velocity, all in the base frame.
        pin.centerOfMass(model, data, q, v, False)
        c_b = data.com[0]
        vc_b = data.vcom[0]
        oMf = pin.updateFramePlacement
        sole_l = oMf(model, data, self._sole_ids[0])
        sole_r = oMf(model, data, self._sole_ids[1])
        ft_l = oMf(model, data, self._ft_ids[0])
        ft_r = oMf(model, data, self._ft_ids[1])
        R_b_imu = oMf(model, data, self._imu_id).rotation
        R_b_torso = oMf(model, data, self._torso_id).rotation
        R_bl, R_br = sole_l.rotation, sole_r.rotation
        self.R_base_soles = (R_bl, R_br)
        if self._compiled and _plain_inputs(R_world_imu, gyro, ft_force, ft_torque, foot_position):
            # compiled: everything below in one call, the same operations (BLAS products
            # as numpy's BLAS rounds them, checked at construction)
            gv = pin.getFrameVelocity
            params = self._kernel_params  # (read live, as the numpy path reads them)
            params[0] = self.config.contact_force
            params[1] = self.config.support_force
            params[3] = self.b
            params[4] = self.com_height
            params[6] = 1.0 if self._started else 0.0
            code, total = _estimate_kernel(
                R_world_imu,
                gyro,
                R_b_imu,
                R_b_torso,
                R_bl,
                sole_l.translation,
                R_br,
                sole_r.translation,
                ft_l.translation,
                ft_r.translation,
                c_b,
                vc_b,
                gv(model, data, self._sole_ids[0], _LWA).linear,
                gv(model, data, self._sole_ids[1], _LWA).linear,
                gv(model, data, self._imu_id, _LWA).angular,
                ft_force[0],
                ft_force[1],
                ft_torque[0],
                ft_torque[1],
                self._lever,
                foot_position,
                np.asarray(planned_contact),
                self.sensor_height,
                self._kernel_params,
                est.R_world_base,
                est.wrench,
                est.loaded,
                est.weights,
                est.base_position,
                est.sole_position,
                est.sole_yaw,
                est.com,
                est.com_velocity,
                est.dcm,
                est.cop,
                est.zmp,
                est.vrp,
                est.tilt,
                est.tilt_rate,
            )
            if code >= 0:
                est.total_force = total
                est.supported = bool(code & 1)
                self._started = bool(code & 2)
                return est
        R = R_world_imu @ R_b_imu.T  # R_world_base
        est.R_world_base[:] = R

        # --- foot wrenches in the sole frames, vertical forces, anchor weights
        if self._rotate_wrench:
            force, torque = self._force, self._torque
            force[0] = ft_force[0]
            force[1] = ft_force[1]
            torque[0] = ft_torque[0]
            torque[1] = ft_torque[1]
            force[:] = np.einsum("kij,kj->ki", self.R_sole_ft, force)
            torque[:] = np.einsum("kij,kj->ki", self.R_sole_ft, torque)
            (fa, fb), (ta, tb) = force.tolist(), torque.tolist()
        else:
            fa, fb = _floats3(ft_force[0]), _floats3(ft_force[1])
            ta, tb = _floats3(ft_torque[0]), _floats3(ft_torque[1])
        w = est.wrench
        # [f_z, τ_x, τ_y] per foot on Python floats (same IEEE operations as the arrays)
        if self._shift_torque:  # τ_ref = τ_sensor + (p_sensor - p_ref) × f, written out
            (ra, rb) = self._lever.tolist()
            w[0] = (
                fa[2],
                ta[0] + (ra[1] * fa[2] - ra[2] * fa[1]),
                ta[1] + (ra[2] * fa[0] - ra[0] * fa[2]),
            )
            w[1] = (
                fb[2],
                tb[0] + (rb[1] * fb[2] - rb[2] * fb[1]),
                tb[1] + (rb[2] * fb[0] - rb[0] * fb[2]),
            )
        else:
            w[0] = (fa[2], ta[0], ta[1])
            w[1] = (fb[2], tb[0], tb[1])
        f0, f1 = fa[2], fb[2]
        loaded = est.loaded
        loaded[0] = f0 > cfg.contact_force
        loaded[1] = f1 > cfg.contact_force
        total = f0 + f1
        est.total_force = total
        est.supported = total >= cfg.support_force
        w0 = f0 if f0 > 0.0 else 0.0
        w1 = f1 if f1 > 0.0 else 0.0
        wsum = w0 + w1
        if wsum >= cfg.contact_force:
            w0, w1 = w0 / wsum, w1 / wsum
        else:
            pc = planned_contact
            n = int(pc[0]) + int(pc[1])
            w0, w1 = (0.5, 0.5) if n == 0 else (float(pc[0]) / n, float(pc[1]) / n)
        est.weights[0] = w0
        est.weights[1] = w1

        # --- base position (stance-foot assumption), CoM: 3-vector sums on Python floats
        # (the same IEEE operations as on the arrays), the products by R on arrays
        t_l, t_r = sole_l.translation, sole_r.translation
        (la, lb, lc), (ra_, rb_, rc_) = t_l.tolist(), t_r.tolist()
        # weighted sole, base frame
        pbar = np.array((w0 * la + w1 * ra_, w0 * lb + w1 * rb_, w0 * lc + w1 * rc_))
        (pa, pb, pc_), (qa, qb, qc) = np.asarray(foot_position, dtype=float).tolist()
        plan0, plan1, plan2 = w0 * pa + w1 * qa, w0 * pb + w1 * qb, w0 * pc_ + w1 * qc
        s0, s1, s2 = (R @ pbar).tolist()
        base = (plan0 - s0, plan1 - s1, plan2 - s2)
        base0, base1, base2 = base
        est.base_position[:] = base
        sp = est.sole_position
        np.matmul(R, t_l, out=sp[0])
        np.matmul(R, t_r, out=sp[1])
        sp += base
        xl0, xl1, _ = (R @ R_bl[:, 0]).tolist()
        xr0, xr1, _ = (R @ R_br[:, 0]).tolist()
        est.sole_yaw[0] = math.atan2(xl1, xl0)
        est.sole_yaw[1] = math.atan2(xr1, xr0)
        r0, r1, r2 = (R @ (c_b - pbar)).tolist()  # CoM relative to the weighted sole, world
        c0, c1, c2 = plan0 + r0, plan1 + r1, plan2 + r2
        com = est.com
        com[0], com[1], com[2] = c0, c1, c2

        # --- CoM velocity: stance feet at rest; base rate from the gyro minus the waist motion
        vel_l = pin.getFrameVelocity(model, data, self._sole_ids[0], _LWA).linear
        vel_r = pin.getFrameVelocity(model, data, self._sole_ids[1], _LWA).linear
        w_imu = pin.getFrameVelocity(model, data, self._imu_id, _LWA).angular
        (wx, wy, wz), (i0, i1, i2) = (R_world_imu @ gyro).tolist(), (R @ w_imu).tolist()
        v_rel = R @ (vc_b - w0 * vel_l - w1 * vel_r)
        vel = est.com_velocity
        # scalar algebra on Python floats (same IEEE operations as on numpy scalars)
        o0, o1, o2 = wx - i0, wy - i1, wz - i2  # ω: gyro minus the waist motion, world
        u0, u1, u2 = v_rel.tolist()
        vx = o1 * r2 - o2 * r1 + u0
        vy = o2 * r0 - o0 * r2 + u1
        vz = o0 * r1 - o1 * r0 + u2
        a = self._alpha
        if not self._started or a >= 1.0:
            self._started = True
        else:
            p0, p1, p2 = vel.tolist()
            vx = p0 + a * (vx - p0)
            vy = p1 + a * (vy - p1)
            vz = p2 + a * (vz - p2)
        vel[0], vel[1], vel[2] = vx, vy, vz
        b = self.b
        dcm = est.dcm
        dcm[0], dcm[1], dcm[2] = c0 + b * vx, c1 + b * vy, c2 + b * vz

        # --- per-foot CoP (on the sole plane, d below the sensor, in sole axes) and the ZMP
        cop = est.cop
        zsum = zx = zy = zz = 0.0
        local = self._local
        fl, tl, hl = (fa, fb), (ta, tb), self.sensor_height.tolist()
        for i, ft, sole in ((0, ft_l, sole_l), (1, ft_r, sole_r)):
            if not loaded[i]:
                continue
            (fx, fy, fzi), tau, d = fl[i], tl[i], hl[i]
            inv = 1.0 / fzi
            local[0] = (-tau[1] - d * fx) * inv
            local[1] = (tau[0] - d * fy) * inv
            local[2] = -d
            d0, d1, d2 = (R @ (ft.translation + sole.rotation @ local)).tolist()
            p0, p1, p2 = base0 + d0, base1 + d1, base2 + d2
            cop[i] = p0, p1, p2
            zsum += fzi
            zx += fzi * p0
            zy += fzi * p1
            zz += fzi * p2
        zmp = est.zmp
        if zsum > 0.0:
            inv = 1.0 / zsum
            zmp[0], zmp[1], zmp[2] = zx * inv, zy * inv, zz * inv
        vrp = est.vrp
        m0, m1, m2 = zmp.tolist()
        vrp[0], vrp[1], vrp[2] = m0, m1, m2 + self.com_height

        # --- torso tilt in the heading frame
        (r00, _, _), (r10, _, _), (r20, r21, r22) = (R @ R_b_torso).tolist()
        yaw = math.atan2(r10, r00)
        cy, sy = math.cos(yaw), math.sin(yaw)
        est.tilt[0] = math.atan2(r21, r22)
        est.tilt[1] = math.atan2(-r20, math.sqrt(r21 * r21 + r22 * r22))
        est.tilt_rate[0] = cy * wx + sy * wy
        est.tilt_rate[1] = -sy * wx + cy * wy
        return est
