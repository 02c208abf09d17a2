"""The ``walking`` controller of the runner: pattern -> stabilizer -> ankle compliance -> IK.

One control tick (paper Sec. III, Figs. 3-4), from sensor readings only:

1. **Estimation** (:class:`~wbcomp.walking.estimator.StateEstimator`): CoM by kinematics and
   IMU with the stance-foot assumption, DCM, measured ZMP from the two F/T sensors, measured
   VRP, per-foot [f_z, τ_r, τ_p] about the sole centres, torso tilt.
2. **CoM stabilizer** Eq. (27) (:class:`~wbcomp.walking.stabilizer.CoMStabilizer`) on the
   measured-minus-desired VRP and DCM: CoM offset Δx_c, x_c* = x_c^d + Δx_c. The desired CoM
   and DCM include the multi-body correction computed at construction
   (:mod:`~wbcomp.walking.dynamics_filter`).
3. **Posture feedback** (:class:`~wbcomp.walking.posture.PostureFeedback`): torso roll/pitch
   PD -> Δτ^d, its gains scaled to the robot's mass
   (:meth:`~wbcomp.walking.config.PostureConfig.for_mass`).
4. **Ankle compliance** Eqs. (18)-(20) with Eq. (19)
   (:class:`~wbcomp.walking.ankle.AnkleCompliance`): per foot Δp_z, Δθ_r, Δθ_p, its foot
   damping scaled to the robot's mass
   (:meth:`~wbcomp.walking.ankle.AnkleComplianceConfig.for_mass`).
5. **Landing** (:class:`~wbcomp.walking.landing.LandingAdapter`): a swing foot that touches
   before its planned touch-down is held at the height it touched and treated as landed
   (its desired f_z follows the measured one until then).
6. **Targets** Eq. (21): planned sole poses with the offsets
   (:func:`~wbcomp.ik.offset_sole_pose`; with the options on, plus the swing leveling and
   the sole conformation, and a swing sole's position turned about the stance sole by the
   leveling, :meth:`~wbcomp.walking.leveling.SoleLeveler.level_positions`), the stabilized
   CoM, an upright torso along the path heading, the arms at their initial posture; **IK**
   (:class:`~wbcomp.ik.WholeBodyIK`) -> joint command.

The stabilizer and the posture feedback are paused while the robot is not standing on its
feet (total vertical force below ``estimator.support_force``: hoisted). Every optional stage
is switched by its ``enabled`` field, ``on``/``off`` for short in the task file (ablations)::

    controller:
      name: walking
      config:
        mode: walk                 # or "stand" (a plan of 0 steps)
        walking: {n_steps: 10, step_length: 0.30, step_time: 0.8, ds_ratio: 0.2}
        stabilizer: on             # off, or a StabilizerConfig mapping
        posture: on                # off, or a PostureConfig mapping
        ankle_compliance: on       # off, or an AnkleComplianceConfig mapping
        step_adjustment: off       # on: DCM-error step adjustment (capture stepping)
        step_timing: off           # on: a single support ends early when the DCM runs ahead
        ik: {com: {weight: 1000}}

The pattern is generated at construction from the task's initial configuration: its feet,
their width, heading, CoM height above the soles and the robot mass, unless the task sets them.

``Command.info`` (logged as ``ctrl/<key>``) holds each tick: ``fz_des``, ``fz_meas`` (2,),
``tau_des``, ``tau_meas`` (2, 2) [[τ_r, τ_p] per foot], ``offset`` (2, 3) [Δz, Δθ_r, Δθ_p
per foot], ``com_des``, ``com_cmd``, ``com_meas``, ``dcm_des``, ``dcm_meas``, ``vrp_des``,
``vrp_meas``, ``zmp_meas`` (3,), ``com_offset`` (2,), ``delta_tau`` (2,), ``torso_tilt``
(2,), ``phase``, ``supported``, ``ik_ok``, and with their options on ``leveling`` and
``conformation`` (2, 2) [the IK's extra roll/pitch per foot, rad; the compliance's own
offsets stay in ``offset``], ``leveling_shift`` (2, 3) [the leveling's move of each sole
target, m], ``foot_shift`` (2, 2). :meth:`WalkingController.metrics` gives
``max_torso_tilt_deg`` (IMU estimate), ``max_dcm_error_m``, ``max_zmp_margin_violation_m``,
``final_position_error_m``, ``peak_fz_N``, ``max_compliance_offset``, ``recovery_time_s``
(see :class:`WalkingMetricsConfig`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import ConfigError
from ..ik import IKTargets, WholeBodyIK
from ..ik.targets import offset_sole_poses
from ..interfaces import Command
from ..runner.controller import ControllerContext
from .ankle import AnkleCompliance, AnkleOutput
from .com_height import CoMHeightAdapter
from .conformation import SoleConformation
from .controller_config import WalkingControllerConfig
from .dynamics_filter import CoMCorrection, multibody_correction
from .estimator import StateEstimate, StateEstimator
from .footsteps import Footstep, FootstepPlan, turning_walk
from .landing import LandingAdapter
from .leveling import SoleLeveler
from .metrics import WalkingMetrics
from .pattern import WalkingPattern, generate_pattern
from .posture import PostureFeedback
from .schedule import PhaseKind
from .stabilizer import CoMStabilizer
from .step_adjustment import StepAdjuster, plan_sensitivities
from .step_timing import StepTimer
from .swing import foot_trajectories
from .swing_ankle import SwingAnkleRelief, sole_pitch_per_ankle

__all__ = ["WalkingController", "WalkingControllerConfig", "initial_stance"]


def _wrap(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-π, π) [rad]."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def initial_stance(robot: Any, q: np.ndarray) -> dict[str, Any]:
    """Feet, width, heading and CoM height of a standing configuration.

    Returns:
        ``{"left": Footstep, "right": Footstep, "step_width": [m], "yaw": [rad],
        "com_height": [m], "start": (3,) [m]}``: the sole placements (position, yaw), the
        distance between the sole centres, the mean heading, the CoM height above the
        mean sole height and the ground point midway between the soles.
    """
    T_l = robot.frame_placement(q, robot.frames.l_sole).homogeneous
    T_r = robot.frame_placement(q, robot.frames.r_sole).homogeneous
    yaw_l = math.atan2(T_l[1, 0], T_l[0, 0])
    yaw_r = math.atan2(T_r[1, 0], T_r[0, 0])
    p_l, p_r = T_l[:3, 3].copy(), T_r[:3, 3].copy()
    mid = 0.5 * (p_l + p_r)
    com = robot.com(q)
    yaw = math.atan2(math.sin(yaw_l) + math.sin(yaw_r), math.cos(yaw_l) + math.cos(yaw_r))
    return {
        "left": Footstep("left", p_l, yaw_l),
        "right": Footstep("right", p_r, yaw_r),
        "step_width": float(np.linalg.norm((p_l - p_r)[:2])),
        "yaw": yaw,
        "com_height": float(com[2] - mid[2]),
        "start": mid,
    }


@dataclass(frozen=True)
class _References:
    """The pattern's references of one tick, with the step adjustment's offsets [m]."""

    com: np.ndarray
    dcm: np.ndarray
    vrp: np.ndarray


class WalkingController:
    """Walking (or standing) with CoM stabilization and ankle compliance; a controller factory.

    One tick runs the named stages estimate -> references -> stabilizer (Eq. (27)) ->
    posture -> ankle compliance (Eqs. (18)-(20)) -> sole targets (Eq. (21)) -> IK.

    Args:
        robot: The robot (:class:`wbcomp.Robot`).
        dt: [s] control period.
        config: ``controller.config`` mapping of the task, or a
            :class:`WalkingControllerConfig`.
        context: Runner context (initial configuration ``q_init``, config path); ``None``
            starts from ``robot.q_stand``.

    Raises:
        ConfigError: Invalid configuration (naming the dotted path), or a ``walking.dt``
            different from the control period.
    """

    def __init__(
        self,
        robot: Any,
        dt: float,
        config: Mapping[str, Any] | WalkingControllerConfig | None = None,
        context: ControllerContext | None = None,
    ) -> None:
        self.robot = robot
        self.dt = float(dt)
        q_init = None if context is None else np.asarray(context.q_init, dtype=float)
        if q_init is None or q_init.shape != (robot.nq,):
            q_init = np.asarray(robot.q_stand, dtype=float)
        self.q_init = q_init.copy()
        stance = initial_stance(robot, q_init)
        self.config = cfg = self._configure(config, stance, context)
        plan = self._footstep_plan(stance)
        self.ft_offset = self._sensor_offsets()
        #: Torque reference point of the ankle compliance in each sole frame (2, 3) [m].
        self.torque_reference = (
            self.ft_offset.copy() if cfg.torque_reference == "sensor" else np.zeros((2, 3))
        )
        self.pattern: WalkingPattern = self._make_pattern(plan)
        #: DCM step adjustment (``None``: off, or a plan without steps).
        self.step_adjuster: StepAdjuster | None = None
        if cfg.step_adjustment.enabled and plan.n_steps:
            pat = self.pattern
            self.step_adjuster = StepAdjuster(
                cfg.step_adjustment,
                plan,
                plan_sensitivities(self._make_pattern, plan, pat),
                pat.support,
                pat.step,
                pat.feet.swing_phase,
                self.dt,
            )
        #: DCM step timing (``None``: off): the lead of the pattern's clock.
        self.step_timer: StepTimer | None = None
        if cfg.step_timing.enabled:
            omega = math.sqrt(cfg.walking.g / cfg.walking.com_height)
            self.step_timer = StepTimer(cfg.step_timing, omega, self.dt)
        self._build_stages()
        self._precompute_references()
        self._t0 = 0.0

    def _configure(
        self,
        config: Mapping[str, Any] | WalkingControllerConfig | None,
        stance: dict[str, Any],
        context: ControllerContext | None,
    ) -> WalkingControllerConfig:
        """The configuration, with the robot's mass, CoM height and feet as walking defaults."""
        path = context.config_path if context is not None else "controller.config"
        if isinstance(config, WalkingControllerConfig):
            cfg = config
        else:
            defaults = {
                "dt": self.dt,
                "mass": float(self.robot.mass),
                "com_height": round(stance["com_height"], 6),
                "step_width": round(stance["step_width"], 6),
            }
            cfg = WalkingControllerConfig.from_dict(config, path, walking_defaults=defaults)
        if abs(cfg.walking.dt - self.dt) > 1e-12:
            raise ConfigError(
                f"{path}.walking.dt",
                f"must equal the control period {self.dt}, got {cfg.walking.dt}",
            )
        return cfg

    def _footstep_plan(self, stance: dict[str, Any]) -> FootstepPlan:
        """The plan from the initial stance: ``walking``'s steps, or none to stand."""
        wc = self.config.walking
        steps: tuple[Footstep, ...] = ()
        if self.config.mode == "walk":
            steps = turning_walk(
                wc.n_steps,
                wc.step_length,
                wc.step_width,
                wc.yaw_per_step,
                wc.first_side,
                start=stance["start"],
                yaw=stance["yaw"],
            ).steps
        return FootstepPlan(stance["left"], stance["right"], steps)

    def _make_pattern(self, plan: FootstepPlan) -> WalkingPattern:
        """The DCM/VRP pattern of ``plan`` (Eqs. (22)-(26)) with the landing's swing profile.

        The profile (rise first, come down over the placement) meets unknown terrain from
        above; the plain swing when the landing's profile fields give it.
        """
        wc, lc = self.config.walking, self.config.landing
        pattern = generate_pattern(plan, wc, reference_offset=self.torque_reference)
        profiled = lc.horizontal_end < 1.0 or lc.horizontal_start > 0.0 or lc.rise_end is not None
        if plan.n_steps == 0 or not profiled:
            return pattern
        feet = foot_trajectories(
            pattern.schedule,
            pattern.t,
            wc.swing_height,
            lc.horizontal_end,
            lc.horizontal_start,
            lc.rise_end,
            lc.fall_start,
        )
        return dataclasses.replace(pattern, feet=feet)

    def _build_stages(self) -> None:
        """The estimator, stabilizer, posture, ankle, landing, leveling, conformation, IK."""
        cfg, wc, robot = self.config, self.config.walking, self.robot
        self.estimator = StateEstimator(
            robot, wc.com_height, self.dt, cfg.estimator, wc.g, self.torque_reference
        )
        self.stabilizer = CoMStabilizer(
            cfg.stabilizer, com_height=wc.com_height, g=wc.g, dt=self.dt, n_axes=2
        )
        self.posture = PostureFeedback(cfg.posture.for_mass(wc.mass))  # gains per robot mass
        ref = self.torque_reference[:, :2]
        soles = np.array([robot.sole.bounds(side) for side in ("left", "right")])
        soles -= np.column_stack((ref[:, 0], ref[:, 0], ref[:, 1], ref[:, 1]))
        ankle = cfg.ankle_compliance.for_mass(wc.mass)  # foot damping per robot mass
        self.ankle = AnkleCompliance(ankle, self.dt, soles)
        self.landing = LandingAdapter(cfg.landing)
        self.com_height = CoMHeightAdapter(cfg.com_height, self.dt)
        self.leveler = SoleLeveler(cfg.leveling, self.dt)
        self.conformation = SoleConformation(cfg.conformation, self.dt)
        self.swing_ankle = self._swing_ankle()
        self._tilt_limits = np.asarray(self.ankle.limits[1:], dtype=float).copy()
        self.ik = WholeBodyIK(robot, cfg.ik)
        self.q_arms = {
            side: np.array([self.q_init[robot.joint_q_index(n)] for n in names])
            for side, names in robot.arm_joints.items()
        }
        self.metrics_tracker = WalkingMetrics(cfg.metrics, robot, self.pattern, self.dt)

    def _swing_ankle(self) -> SwingAnkleRelief:
        """The swing ankle relief on the robot's two ankle pitch joints."""
        robot = self.robot
        q_index = [robot.joint_q_index(f"{s}_ankle_pitch") for s in ("l", "r")]
        gain = [sole_pitch_per_ankle(robot, self.q_init, side) for side in ("left", "right")]
        joint = (q_index[0] - 7, q_index[1] - 7)  # in the IK's joint command
        return SwingAnkleRelief(
            self.config.swing_ankle,
            joint,
            np.asarray(robot.q_min)[list(joint)],
            np.asarray(robot.q_max)[list(joint)],
            np.array(gain),
            self.dt,
        )

    def _precompute_references(self) -> None:
        """Per-sample references: sole poses, multi-body-corrected CoM/DCM, torso heading."""
        pat = self.pattern
        self._sole_T = np.array([pat.sole_transforms(k) for k in range(pat.n_samples)])
        #: Multi-body correction of the CoM reference (zero when disabled).
        self.correction: CoMCorrection = multibody_correction(
            self.robot,
            pat,
            self.q_init,
            self.config.ik,
            self.q_arms,
            self.config.dynamics_filter,
            sole_transforms=self._sole_T,
        )
        self.com_ref = np.asarray(pat.com + self.correction.com)
        self.dcm_ref = np.asarray(pat.dcm + self.correction.dcm)
        # an upright torso along the path heading (the mean of the feet's yaws)
        yaw = 0.5 * (pat.feet.yaw[:, 0] + pat.feet.yaw[:, 1])
        c, sn = np.cos(yaw), np.sin(yaw)
        self._R_torso = np.zeros((pat.n_samples, 3, 3))
        self._R_torso[:, 0, 0], self._R_torso[:, 0, 1] = c, -sn
        self._R_torso[:, 1, 0], self._R_torso[:, 1, 1] = sn, c
        self._R_torso[:, 2, 2] = 1.0
        #: The soles' planned headings relative to the path's (n, 2) [rad].
        self._sole_heading = np.asarray(_wrap(pat.feet.yaw - yaw[:, None]))
        self._z_plan = np.ascontiguousarray(self._sole_T[:, :, 2, 3])
        self._fz_des = np.ascontiguousarray(pat.wrenches.force_local[:, :, 2])
        self._tau_des = np.ascontiguousarray(pat.wrenches.torque_local[:, :, :2])
        #: Pattern time left in each sample's single support, 0 outside one (n,) [s].
        end = pat.schedule.ends[pat.schedule.phase_index(pat.t)]
        self._ss_remaining = np.where(pat.phase == PhaseKind.SS, end - pat.t, 0.0)

    def _sensor_offsets(self) -> np.ndarray:
        """F/T sensor positions in their sole frames (2, 3) [m] (the torque reference points)."""
        r, q = self.robot, self.robot.q_stand
        out = np.zeros((2, 3))
        for i, (sole, ft) in enumerate(
            ((r.frames.l_sole, r.frames.l_ft), (r.frames.r_sole, r.frames.r_ft))
        ):
            T = r.frame_placement(q, sole).inverse() * r.frame_placement(q, ft)
            out[i] = T.translation
        return out

    # ------------------------------------------------------------------ Controller API
    def reset(self, obs: Any) -> None:
        """Start from the first observation: zero every offset, seed the IK at ``q_init``."""
        q = self.q_init.copy()
        q[7:] = obs.q_joints
        self.ik.reset(q)
        stages = (self.stabilizer, self.posture, self.ankle, self.landing, self.leveler)
        for stage in (*stages, self.com_height):
            stage.reset()
        self.conformation.reset()
        self.swing_ankle.reset()
        if self.step_adjuster is not None:
            self.step_adjuster.reset()
        if self.step_timer is not None:
            self.step_timer.reset()
        self.metrics_tracker.reset()
        self._t0 = float(obs.t)

    def pattern_index(self, t: float) -> int:
        """Pattern sample used at time ``t`` [s] of the run (ahead by the step timing's lead)."""
        tau = t - self._t0 - self.config.start_time
        lead = 0.0 if self.step_timer is None else self.step_timer.lead
        return self.pattern.index(max(tau, 0.0) + lead)

    def step(self, obs: Any) -> Command:
        """One control tick: estimate -> references -> compliance -> IK."""
        k = self.pattern_index(float(obs.t))
        est = self._estimate(obs, k)
        feet = self.pattern.feet
        h = self.landing.update(
            est.fz,
            feet.contact[k],
            feet.swing_phase[k],
            self._z_plan[k],
            self._sole_heights(est, k),
        )
        refs = self._references(est, k)
        self._time_steps(est, k, refs)
        com_cmd = self._stabilize(est, refs)
        standing = self.landing.touched | feet.contact[k]
        com_cmd[2] += self.com_height.update(est.fz, h, standing)
        if self.config.posture.enabled and est.supported:
            delta_tau = self.posture.update(est.tilt, est.tilt_rate).delta_tau
        else:
            delta_tau = np.zeros(2)
        ank = self._ankle_compliance(est, k, refs, delta_tau)
        T_l, T_r = self._sole_targets(est, k, h, ank.offset)
        q_cmd = self.ik.solve(IKTargets.trusted(T_l, T_r, com_cmd, self._R_torso[k], self.q_arms))
        self.metrics_tracker.update(float(obs.t), k, refs.dcm, est, ank.offset, self.ik.ok)
        if not self.config.log:
            return Command(q=q_cmd.copy())
        return Command(q=q_cmd.copy(), info=self._info(k, est, refs, com_cmd, delta_tau, h))

    # ------------------------------------------------------------------ stages
    def _estimate(self, obs: Any, k: int) -> StateEstimate:
        """The state estimate, the feet assumed where planned (landing, step adjustment)."""
        feet = self.pattern.feet.position[k].copy()
        feet[:, 2] += self.landing.offset  # the last tick's landing offsets
        if self.step_adjuster is not None:
            feet[:, :2] += self.step_adjuster.feet
        fl, fr = obs.ft["l_ft"], obs.ft["r_ft"]
        return self.estimator.update(
            obs.q_joints,
            obs.v_joints,
            obs.imu.orientation,
            obs.imu.angular_velocity,
            (fl.force, fr.force),
            (fl.torque, fr.torque),
            feet,
            self.pattern.feet.contact[k],
        )

    def _sole_heights(self, est: StateEstimate, k: int) -> np.ndarray:
        """Each sole's height [m] by kinematics, from the other one's assumed height (2,).

        The difference of the two soles' heights is kinematics and IMU only, whatever the
        base estimate's anchor (a swing foot hitting a box carries the load, and would
        anchor itself at its planned height).
        """
        z_assumed = self._z_plan[k] + self.landing.offset
        dz = float(est.sole_position[0, 2] - est.sole_position[1, 2])
        return np.array([z_assumed[1] + dz, z_assumed[0] - dz])

    def _references(self, est: StateEstimate, k: int) -> _References:
        """The CoM, DCM and VRP references of sample ``k``, moved by the step adjustment."""
        refs = _References(self.com_ref[k], self.dcm_ref[k], self.pattern.vrp[k])
        adj = self.step_adjuster
        if adj is None:
            return refs
        sup = int(self.pattern.support[k])
        touched = sup >= 0 and bool(self.landing.touched[1 - sup])
        adj.update(k, est.dcm, refs.dcm, est.supported, touched)
        self.metrics_tracker.record_shift(k, adj.feet, adj.final_com_offset)
        com, dcm, vrp = (r.copy() for r in (refs.com, refs.dcm, refs.vrp))
        for ref, offset in zip((com, dcm, vrp), adj.offsets, strict=True):
            ref[:2] += offset
        return _References(com, dcm, vrp)

    def _time_steps(self, est: StateEstimate, k: int, refs: _References) -> None:
        """Advance the pattern's clock by the DCM's lead in single support (step timing)."""
        if self.step_timer is None:
            return
        pat, timer = self.pattern, self.step_timer
        in_ss = pat.phase[k] == PhaseKind.SS
        waiting = False
        # the clock moves by up to max_rate samples a tick, its index rounded: stop it first
        if in_ss and self._ss_remaining[k] < (timer.config.max_rate + 1.0) * self.dt:
            swing = 1 - int(pat.support[k])
            touched = est.fz[swing] > self.config.landing.force_threshold
            waiting = not (touched or bool(self.landing.touched[swing]))
        heading = self._R_torso[k, :2, 0]
        single = bool(est.supported and in_ss)
        timer.update((est.dcm, refs.dcm), refs.vrp, heading, single, waiting)

    def _stabilize(self, est: StateEstimate, refs: _References) -> np.ndarray:
        """The commanded CoM: the reference plus the stabilizer's offset, Eq. (27).

        The stabilizer sees zero errors while the robot is not standing on its feet.
        """
        com_cmd = refs.com.copy()
        if not self.config.stabilizer.enabled:
            return com_cmd
        vrp_err, dcm_err = np.zeros(2), np.zeros(2)
        if est.supported:
            vrp_err = est.vrp[:2] - refs.vrp[:2]
            dcm_err = est.dcm[:2] - refs.dcm[:2]
        com_cmd[:2] += self.stabilizer.update(vrp_err, dcm_err).offset
        return com_cmd

    def _ankle_compliance(
        self, est: StateEstimate, k: int, refs: _References, delta_tau: np.ndarray
    ) -> AnkleOutput:
        """Eqs. (18)-(20) with Eq. (19); the DCM error in the path's heading frame.

        The torso tilt goes to the ankle's ``tilt_guard`` while the pattern stands (its
        force split constant); in a walking double support the split is the plan's weight
        transfer and the next step ends the leg-length loop.
        """
        contact = self.pattern.feet.contact[k]
        dcm_err = None
        if est.supported and self.config.ankle_compliance.dcm_cop_gain != (0.0, 0.0):
            R_heading = self._R_torso[k, :2, :2]
            dcm_err = R_heading.T @ (est.dcm[:2] - refs.dcm[:2])
        return self.ankle.update(
            est.wrench,
            self._fz_des[k],
            self._tau_des[k],
            delta_tau,
            landed=self.landing.touched & ~contact,
            dcm_error=dcm_err,
            tilt=est.tilt if self.pattern.phase[k] == PhaseKind.STAND else None,
        )

    def _sole_targets(
        self, est: StateEstimate, k: int, h: np.ndarray, offset: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The IK's sole poses, Eq. (21): planned soles with the landing and ankle offsets.

        With their options on, the swing leveling is added to the offsets (their sum kept
        inside the roll/pitch limits), the sole conformation after the clamp, and a
        levelled swing sole's position is turned about the stance sole.
        """
        cfg, contact = self.config, self.pattern.feet.contact[k]
        T = self._sole_T[k].copy()
        T[:, 2, 3] += h
        if self.step_adjuster is not None:
            T[:, :2, 3] += self.step_adjuster.feet
        off_ik = offset.copy()
        standing = self.landing.touched | contact
        if cfg.leveling.enabled:
            off_ik[:, 1:] += self.leveler.update(est.tilt, standing, self._sole_heading[k])
            lim = self._tilt_limits
            off_ik[:, 1:] = np.minimum(np.maximum(off_ik[:, 1:], -lim), lim)
        if cfg.conformation.enabled:  # after the clamp: the IK's soles follow real ones
            self.conformation.step(
                est.R_world_base,
                self.estimator.R_base_soles,
                offset,
                off_ik,
                self._tilt_limits,
                est.fz,
                contact,
                self.landing.touched,
            )
        if cfg.swing_ankle.enabled:  # after the clamp: a kinematic limit, not a compliance
            off_ik[:, 2] += self.swing_ankle.update(self.ik.q_cmd, standing)
        Tt = offset_sole_poses(T, off_ik)  # Eq. (21), both soles
        if cfg.leveling.enabled:  # a levelled swing foot's path kept in the real world too
            self.leveler.level_positions(T, Tt, standing)
        return Tt[0], Tt[1]

    def _info(
        self,
        k: int,
        est: StateEstimate,
        refs: _References,
        com_cmd: np.ndarray,
        delta_tau: np.ndarray,
        h: np.ndarray,
    ) -> dict[str, np.ndarray | float]:
        """The per-tick log values (fresh arrays: the log keeps them)."""
        ank, cfg = self.ankle.output, self.config
        info: dict[str, np.ndarray | float] = {
            "fz_des": ank.desired[:, 0].copy(),
            "fz_meas": est.fz.copy(),
            "tau_des": ank.desired[:, 1:].copy(),
            "tau_meas": est.wrench[:, 1:].copy(),
            "offset": ank.offset.copy(),
            "com_des": refs.com.copy(),
            "com_cmd": com_cmd,
            "com_meas": est.com.copy(),
            "dcm_des": refs.dcm.copy(),
            "dcm_meas": est.dcm.copy(),
            "vrp_des": refs.vrp.copy(),
            "vrp_meas": est.vrp.copy(),
            "zmp_meas": est.zmp.copy(),
            "delta_tau": np.array(delta_tau),
            "torso_tilt": est.tilt.copy(),
            "com_offset": com_cmd[:2] - refs.com[:2],
            "landing_offset": h.copy(),
        }
        if self.step_adjuster is not None:
            info["foot_shift"] = self.step_adjuster.feet.copy()
        if self.step_timer is not None:
            info["timing_lead"] = self.step_timer.lead
        if cfg.leveling.enabled:
            info["leveling"] = self.leveler.offset.copy()
            info["leveling_shift"] = self.leveler.shift.copy()
        if cfg.conformation.enabled:
            info["conformation"] = self.conformation.correction.copy()
        if cfg.swing_ankle.enabled:
            info["swing_ankle"] = self.swing_ankle.relief.copy()
        info["phase"] = float(self.pattern.phase[k])
        info["supported"] = float(est.supported)
        info["ik_ok"] = float(self.ik.ok)
        return info

    def metrics(self) -> dict[str, Any]:
        """Controller metrics merged into ``metrics.json`` (see :class:`WalkingMetrics`)."""
        return self.metrics_tracker.result()
