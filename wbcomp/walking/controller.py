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
   PD -> Δτ^d.
4. **Ankle compliance** Eqs. (18)-(20) with Eq. (19)
   (:class:`~wbcomp.walking.ankle.AnkleCompliance`): per foot Δp_z, Δθ_r, Δθ_p.
5. **Landing** (:class:`~wbcomp.walking.swing.LandingAdapter`): a swing foot that touches
   before its planned touch-down is held at the height it touched and treated as landed
   (its desired f_z follows the measured one until then); a foot that found an obstacle
   shifts the CoM/DCM/VRP references towards the CoP it measured
   (``landing.support_shift_gain``).
6. **Targets** Eq. (21): planned sole poses with the offsets
   (:func:`~wbcomp.ik.offset_sole_pose`; with the options on, plus the swing leveling and
   the sole conformation, and a swing sole's position turned about the stance sole by the
   leveling, :meth:`~wbcomp.walking.swing.SoleLeveler.level_positions`), the stabilized
   CoM, an upright torso along the path heading, the arms at their initial posture; **IK**
   (:class:`~wbcomp.ik.WholeBodyIK`) -> joint command.

The stabilizer and the posture feedback are paused while the robot is not standing on its
feet (total vertical force below ``estimator.support_force``: hoisted). Every stage can be
switched off from the task file for ablations::

    controller:
      name: walking
      config:
        mode: walk                 # or "stand" (a plan of 0 steps)
        walking: {n_steps: 10, step_length: 0.30, step_time: 0.8, ds_ratio: 0.2}
        stabilizer: on             # off, or a StabilizerConfig mapping
        posture: on                # off, or a PostureConfig mapping
        ankle_compliance: on       # off, or an AnkleComplianceConfig mapping
        ik: {com: {weight: 1000}}

The pattern is generated at construction from the task's initial configuration (the
robot's ``q_init``): its initial feet, their width, the heading, the CoM height above the
soles (0.786 m for BHR-6P's ``q_stand``) and the robot mass, unless the task sets them.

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
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ..exceptions import ConfigError
from ..ik import IKConfig, IKTargets, WholeBodyIK
from ..ik.targets import offset_sole_poses
from ..interfaces import Command
from ..runner.controller import ControllerContext
from .ankle import AnkleCompliance, AnkleComplianceConfig
from .config import PostureConfig, StabilizerConfig, WalkingConfig
from .conformation import SoleConformation, SoleConformationConfig
from .dynamics_filter import CoMCorrection, DynamicsFilterConfig, multibody_correction
from .estimator import EstimatorConfig, StateEstimator
from .footsteps import Footstep, FootstepPlan, turning_walk
from .metrics import WalkingMetrics, WalkingMetricsConfig
from .pattern import WalkingPattern, generate_pattern
from .posture import PostureFeedback
from .stabilizer import CoMStabilizer
from .step_adjustment import StepAdjuster, StepAdjustmentConfig, plan_sensitivities
from .swing import LandingAdapter, LandingConfig, LevelingConfig, SoleLeveler, foot_trajectories

__all__ = ["WalkingController", "WalkingControllerConfig", "initial_stance"]

Mode = Literal["walk", "stand"]


def _info_layout(
    fields: tuple[tuple[str, tuple[int, ...]], ...],
) -> tuple[tuple[str, slice, tuple[int, ...] | None], ...]:
    """``(key, slice, shape or None for 1-D)`` of each per-tick log value in one buffer."""
    out, pos = [], 0
    for key, shape in fields:
        n = math.prod(shape)
        out.append((key, slice(pos, pos + n), shape if len(shape) > 1 else None))
        pos += n
    return tuple(out)


#: Per-tick log values of :meth:`WalkingController.step`, in buffer order.
_INFO_LAYOUT = _info_layout(
    (
        ("fz_des", (2,)),
        ("fz_meas", (2,)),
        ("tau_des", (2, 2)),
        ("tau_meas", (2, 2)),
        ("offset", (2, 3)),
        ("com_des", (3,)),
        ("com_cmd", (3,)),
        ("com_meas", (3,)),
        ("dcm_des", (3,)),
        ("dcm_meas", (3,)),
        ("vrp_des", (3,)),
        ("vrp_meas", (3,)),
        ("zmp_meas", (3,)),
        ("delta_tau", (2,)),
        ("torso_tilt", (2,)),
    )
)
_LANDING_OFFSET = slice(_INFO_LAYOUT[-1][1].stop, _INFO_LAYOUT[-1][1].stop + 2)


@dataclass(frozen=True)
class WalkingControllerConfig:
    """Configuration of :class:`WalkingController` (the ``controller.config`` of a task).

    Attributes:
        mode: ``"walk"`` (the plan of ``walking``) or ``"stand"`` (a plan of 0 steps: stand
            on the initial feet, e.g. for ``stand_on_obstacle``).
        start_time: [s] delay between the reset and the pattern's time 0.
        torque_reference: Point the ankle torques (measured and desired) are taken about:
            ``"sole"``, the sole centre on the ground, which is the centre of the Eq. (21)
            roll/pitch offsets (a change of f_z alone then leaves the torques unchanged), or
            ``"sensor"``, the F/T sensor (0.02 m behind and inside, 0.03 m above it).
        foot_anchor: Where the estimator assumes a loaded foot stands: ``"odometry"``, where
            kinematics put it at the tick it became loaded (leg odometry: a foot that landed
            early or short is not taken for its plan), or ``"plan"``, its planned position.
        reanchor: Express the IK targets relative to the real stance (``foot_anchor:
            odometry`` only): the soles, CoM and torso targets are moved by the planar
            transform taking the loaded feet's estimated poses (odometry position, heading
            from the IMU and the joints) to their planned poses, blended by the feet's load
            shares. A stance foot that slipped or yawed then no longer carries the whole
            walk off its plan: the next footstep lands where the plan put it in the world.
            The swing foot starts from where it really lifted off (its error decays with
            the swing's quintic).
        walking: Pattern generator (Eqs. (22)-(26)).
        stabilizer_enabled: Run the CoM stabilizer (YAML ``stabilizer: off`` disables it).
        stabilizer: CoM stabilizer gains design and limits (Eqs. (27)-(29)).
        posture_enabled: Run the torso posture feedback (YAML ``posture: off``).
        posture: Posture feedback gains (Δτ^d) and the Eq. (19) threshold.
        ankle_compliance: Ankle compliance axes (Eqs. (18)-(21)); ``enabled`` is the switch.
        estimator: State estimation thresholds.
        landing: Early-contact handling of the swing foot (:class:`~wbcomp.walking.swing.
            LandingAdapter`): a swing foot that touches unknown terrain early is held at
            the height it touched.
        leveling: Swing-foot leveling by the measured torso tilt
            (:class:`~wbcomp.walking.swing.SoleLeveler`; not in the paper, on by default):
            the swing sole's orientation and, by ``position_gain``, its position about
            the standing sole.
        conformation: Sole conformation (:mod:`~wbcomp.walking.conformation`; not in the
            paper, ``off`` disables it): a loaded sole the compliance turns beyond a
            fraction of its clamp is followed by the IK's sole target up to its real
            orientation, so that the body does not turn with a sole resting on an edge.
        step_adjustment: DCM step adjustment of the swing foot's landing
            (:mod:`~wbcomp.walking.step_adjustment`; not in the paper, ``off`` disables it).
        dynamics_filter: Multi-body correction of the CoM reference
            (:mod:`~wbcomp.walking.dynamics_filter`).
        ik: Whole-body IK weights and limits (default ``on_failure: hold``).
        metrics: Thresholds of the controller metrics.
        log: Fill ``Command.info`` every tick.
    """

    mode: Mode = "walk"
    start_time: float = 0.0
    torque_reference: Literal["sole", "sensor"] = "sole"
    foot_anchor: Literal["odometry", "plan"] = "plan"
    reanchor: bool = False
    walking: WalkingConfig = field(default_factory=WalkingConfig)
    stabilizer_enabled: bool = True
    stabilizer: StabilizerConfig = field(default_factory=StabilizerConfig)
    posture_enabled: bool = True
    posture: PostureConfig = field(default_factory=PostureConfig)
    ankle_compliance: AnkleComplianceConfig = field(default_factory=AnkleComplianceConfig)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    landing: LandingConfig = field(default_factory=LandingConfig)
    leveling: LevelingConfig = field(default_factory=LevelingConfig)
    conformation: SoleConformationConfig = field(default_factory=SoleConformationConfig)
    step_adjustment: StepAdjustmentConfig = field(default_factory=StepAdjustmentConfig)
    dynamics_filter: DynamicsFilterConfig = field(default_factory=DynamicsFilterConfig)
    ik: IKConfig = field(default_factory=lambda: IKConfig(on_failure="best_effort"))
    metrics: WalkingMetricsConfig = field(default_factory=WalkingMetricsConfig)
    log: bool = True

    KEYS = (
        "mode",
        "start_time",
        "torque_reference",
        "foot_anchor",
        "reanchor",
        "walking",
        "stabilizer",
        "posture",
        "ankle_compliance",
        "estimator",
        "landing",
        "leveling",
        "conformation",
        "step_adjustment",
        "dynamics_filter",
        "ik",
        "metrics",
        "log",
    )

    @classmethod
    def from_dict(
        cls,
        d: Mapping[str, Any] | None,
        path: str = "controller.config",
        walking_defaults: Mapping[str, Any] | None = None,
    ) -> WalkingControllerConfig:
        """Build from the task file's mapping (see the module docstring).

        ``stabilizer``, ``posture`` and ``ankle_compliance`` accept ``on``/``off`` (YAML
        booleans) or a mapping of their configuration, optionally with ``enabled``.

        Args:
            d: The mapping (``None``: all defaults).
            path: Dotted path of ``d`` in the task file, for messages.
            walking_defaults: Values of :class:`WalkingConfig` fields used unless ``d``
                sets them (the controller passes the robot's mass, CoM height, foot width
                and control period).

        Raises:
            ConfigError: Unknown key, wrong type or invalid value, naming the dotted path.
        """
        d = {} if d is None else d
        if not isinstance(d, Mapping):
            raise ConfigError(path, f"must be a mapping, got {type(d).__name__}")
        for key in d:
            if key not in cls.KEYS:
                raise ConfigError(
                    f"{path}.{key}", f"unknown key; valid keys: {', '.join(cls.KEYS)}"
                )
        kw: dict[str, Any] = {}
        for key, options in (
            ("mode", ("walk", "stand")),
            ("torque_reference", ("sole", "sensor")),
            ("foot_anchor", ("odometry", "plan")),
        ):
            if key in d:
                kw[key] = _choice(d[key], options, f"{path}.{key}")
        if "reanchor" in d:
            if not isinstance(d["reanchor"], bool):
                raise ConfigError(
                    f"{path}.reanchor", f"must be true or false, got {d['reanchor']!r}"
                )
            kw["reanchor"] = d["reanchor"]
            if d["reanchor"] and kw.get("foot_anchor", "plan") != "odometry":
                raise ConfigError(
                    f"{path}.reanchor", "needs foot_anchor: odometry (the real stance poses)"
                )
        if "start_time" in d:
            v = d["start_time"]
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0 <= v < math.inf:
                raise ConfigError(f"{path}.start_time", f"must be a finite number >= 0, got {v!r}")
            kw["start_time"] = float(v)
        walking = dict(walking_defaults or {})
        if "walking" in d:
            if not isinstance(d["walking"], Mapping):
                raise ConfigError(f"{path}.walking", "must be a mapping")
            walking.update(d["walking"])
        kw["walking"] = WalkingConfig.from_dict(walking, f"{path}.walking")
        for key, kind in (("stabilizer", StabilizerConfig), ("posture", PostureConfig)):
            enabled, sub = _switch(d.get(key), f"{path}.{key}")
            kw[f"{key}_enabled"] = enabled
            kw[key] = kind.from_dict(sub, f"{path}.{key}")
        kw["ankle_compliance"] = AnkleComplianceConfig.from_dict(
            d.get("ankle_compliance"), f"{path}.ankle_compliance"
        )
        kw["estimator"] = EstimatorConfig.from_dict(d.get("estimator"), f"{path}.estimator")
        kw["landing"] = LandingConfig.from_dict(_enabled(d.get("landing")), f"{path}.landing")
        kw["leveling"] = LevelingConfig.from_dict(_enabled(d.get("leveling")), f"{path}.leveling")
        kw["conformation"] = SoleConformationConfig.from_dict(
            _enabled(d.get("conformation")), f"{path}.conformation"
        )
        kw["step_adjustment"] = StepAdjustmentConfig.from_dict(
            _enabled(d.get("step_adjustment")), f"{path}.step_adjustment"
        )
        kw["dynamics_filter"] = DynamicsFilterConfig.from_dict(
            d.get("dynamics_filter"), f"{path}.dynamics_filter"
        )
        ik = dict(d.get("ik") or {})
        ik.setdefault("on_failure", "best_effort")
        kw["ik"] = IKConfig.from_dict(ik, f"{path}.ik")
        kw["metrics"] = WalkingMetricsConfig.from_dict(d.get("metrics"), f"{path}.metrics")
        if "log" in d:
            if not isinstance(d["log"], bool):
                raise ConfigError(f"{path}.log", f"must be true or false, got {d['log']!r}")
            kw["log"] = d["log"]
        return cls(**kw)

    def replace(self, **changes: Any) -> WalkingControllerConfig:
        """A copy with some fields changed."""
        return dataclasses.replace(self, **changes)


def _wrap(a: float) -> float:
    """Angle wrapped to [-π, π) [rad]."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def _choice(value: Any, options: tuple[str, str], path: str) -> Any:
    """``value`` if it is one of the two ``options``, else a ConfigError naming ``path``."""
    if value not in options:
        raise ConfigError(path, f"must be {options[0]!r} or {options[1]!r}, got {value!r}")
    return value


def _enabled(value: Any) -> Any:
    """A YAML ``on``/``off`` as ``{"enabled": ...}``; anything else unchanged."""
    return {"enabled": value} if isinstance(value, bool) else value


def _switch(value: Any, path: str) -> tuple[bool, dict[str, Any]]:
    """``on``/``off`` or a mapping with an optional ``enabled`` -> (enabled, mapping)."""
    if value is None:
        return True, {}
    if isinstance(value, bool):
        return value, {}
    if not isinstance(value, Mapping):
        raise ConfigError(path, f"must be on, off or a mapping, got {value!r}")
    sub = dict(value)
    enabled = sub.pop("enabled", True)
    if not isinstance(enabled, bool):
        raise ConfigError(f"{path}.enabled", f"must be true or false, got {enabled!r}")
    return enabled, sub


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


class WalkingController:
    """Walking (or standing) with CoM stabilization and ankle compliance; a controller factory.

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
        path = context.config_path if context is not None else "controller.config"
        q_init = None if context is None else np.asarray(context.q_init, dtype=float)
        if q_init is None or q_init.shape != (robot.nq,):
            q_init = np.asarray(robot.q_stand, dtype=float)
        self.q_init = q_init.copy()
        stance = initial_stance(robot, q_init)
        defaults = {
            "dt": self.dt,
            "mass": float(robot.mass),
            "com_height": round(stance["com_height"], 6),
            "step_width": round(stance["step_width"], 6),
        }
        if isinstance(config, WalkingControllerConfig):
            cfg = config
        else:
            cfg = WalkingControllerConfig.from_dict(config, path, walking_defaults=defaults)
        if abs(cfg.walking.dt - self.dt) > 1e-12:
            raise ConfigError(
                f"{path}.walking.dt",
                f"must equal the control period {self.dt}, got {cfg.walking.dt}",
            )
        self.config = cfg
        wc = cfg.walking

        # --- pattern from the initial stance
        if cfg.mode == "stand":
            steps: tuple[Footstep, ...] = ()
        else:
            steps = turning_walk(
                wc.n_steps,
                wc.step_length,
                wc.step_width,
                wc.yaw_per_step,
                wc.first_side,
                start=stance["start"],
                yaw=stance["yaw"],
            ).steps
        plan = FootstepPlan(stance["left"], stance["right"], steps)
        self.ft_offset = self._sensor_offsets()
        #: Torque reference point of the ankle compliance in each sole frame (2, 3) [m].
        self.torque_reference = (
            self.ft_offset.copy() if cfg.torque_reference == "sensor" else np.zeros((2, 3))
        )
        lc = cfg.landing
        profiled = plan.n_steps > 0 and (
            lc.horizontal_end < 1.0 or lc.horizontal_start > 0.0 or lc.rise_end is not None
        )

        def make_pattern(p: FootstepPlan) -> WalkingPattern:
            pattern = generate_pattern(p, wc, reference_offset=self.torque_reference)
            if profiled:
                # swing profile for unknown terrain: rise first, come down over the placement
                feet = foot_trajectories(
                    pattern.schedule,
                    pattern.t,
                    wc.swing_height,
                    lc.horizontal_end,
                    lc.horizontal_start,
                    lc.rise_end,
                    lc.fall_start,
                )
                pattern = dataclasses.replace(pattern, feet=feet)
            return pattern

        self.pattern: WalkingPattern = make_pattern(plan)
        #: DCM step adjustment (``None``: off, or a plan without steps).
        self.step_adjuster: StepAdjuster | None = None
        if cfg.step_adjustment.enabled and plan.n_steps:
            pat = self.pattern
            self.step_adjuster = StepAdjuster(
                cfg.step_adjustment,
                plan,
                plan_sensitivities(make_pattern, plan, pat),
                pat.support,
                pat.step,
                pat.feet.swing_phase,
                self.dt,
            )

        # --- stages
        self.estimator = StateEstimator(
            robot, wc.com_height, self.dt, cfg.estimator, wc.g, self.torque_reference
        )
        self.stabilizer = CoMStabilizer(
            cfg.stabilizer, com_height=wc.com_height, g=wc.g, dt=self.dt, n_axes=2
        )
        self.posture = PostureFeedback(cfg.posture)
        self.ankle = AnkleCompliance(cfg.ankle_compliance, self.dt)
        self.landing = LandingAdapter(cfg.landing, self.dt)
        self.leveler = SoleLeveler(cfg.leveling, self.dt)
        self.conformation = SoleConformation(cfg.conformation, self.dt)
        self._standing = np.zeros(2, dtype=bool)
        self._off_ik = np.zeros((2, 3))
        self._lev_yaw = np.zeros(2)
        self._tilt_limits = np.asarray(self.ankle.limits[1:], dtype=float).copy()
        self._tilt_low = -self._tilt_limits  # np.clip as minimum(maximum()): same bits
        self.ik = WholeBodyIK(robot, cfg.ik)
        self.q_arms = {
            side: np.array([q_init[robot.joint_q_index(n)] for n in names])
            for side, names in robot.arm_joints.items()
        }
        #: Multi-body correction of the CoM reference (zero when disabled).
        pat = self.pattern
        self._sole_T = np.array([pat.sole_transforms(k) for k in range(pat.n_samples)])
        self.correction: CoMCorrection = multibody_correction(
            robot,
            self.pattern,
            q_init,
            cfg.ik,
            self.q_arms,
            cfg.dynamics_filter,
            sole_transforms=self._sole_T,
        )
        self.com_ref = np.asarray(self.pattern.com + self.correction.com)
        self.dcm_ref = np.asarray(self.pattern.dcm + self.correction.dcm)
        self.metrics_tracker = WalkingMetrics(cfg.metrics, robot, self.pattern, self.dt)
        # per-tick buffers and the pattern's per-tick references, precomputed
        pat = self.pattern
        n = pat.n_samples
        yaw = 0.5 * (pat.feet.yaw[:, 0] + pat.feet.yaw[:, 1])
        c, sn = np.cos(yaw), np.sin(yaw)
        self._R_torso = np.zeros((n, 3, 3))
        self._R_torso[:, 0, 0] = c
        self._R_torso[:, 0, 1] = -sn
        self._R_torso[:, 1, 0] = sn
        self._R_torso[:, 1, 1] = c
        self._R_torso[:, 2, 2] = 1.0
        self._foot_position = pat.feet.position
        self._contact = pat.feet.contact
        self._swing_phase = pat.feet.swing_phase
        self._z_plan = np.ascontiguousarray(self._sole_T[:, :, 2, 3])
        self._T_cmd = np.zeros((2, 4, 4))
        self._T_target = np.zeros((2, 4, 4))
        self._shifted = (np.zeros(3), np.zeros(3), np.zeros(3))
        self._adapted_refs = (np.zeros(3), np.zeros(3), np.zeros(3))
        self._support = pat.support
        self._feet_cmd = np.zeros((2, 3))
        self._vrp = pat.vrp
        self._phase = pat.phase
        self._fz_des = np.ascontiguousarray(pat.wrenches.force_local[:, :, 2])
        self._tau_des = np.ascontiguousarray(pat.wrenches.torque_local[:, :, :2])
        self._com_cmd = np.zeros(3)
        self._zero2 = np.zeros(2)
        self._dcm_err_h = np.zeros(2)  # DCM error in the heading frame (dcm_cop_gain)
        self._z_meas = np.zeros(2)
        self._relative_touch = cfg.landing.touch_height == "relative"
        self._dz_prev = np.zeros(2)  # last tick's Δp_z per foot (relative touch height)
        self._landed = np.zeros(2, dtype=bool)
        self._odometry = cfg.foot_anchor == "odometry"
        self._anchor = np.zeros((2, 2))
        self._anchor_yaw = np.zeros(2)
        self._latched = np.zeros(2, dtype=bool)
        self._reanchor = self._odometry and cfg.reanchor and plan.n_steps > 0
        self._yaw_plan = pat.feet.yaw
        self._liftoff_err = np.zeros((2, 3))  # [dx, dy, dyaw] real - plan at lift-off
        self._was_contact = np.ones(2, dtype=bool)
        self._reanchor_xy = np.zeros((2, 3))
        self._transform = np.zeros(5)
        self._stance_landed = np.ones(2, dtype=bool)
        self._com_ik = np.zeros(3)
        self._Rz = np.eye(3)
        self._R_torso_buf = np.eye(3)
        self._shift_foot = np.zeros((2, 2))
        self._shift = np.zeros(3)
        self._vrp_err = np.zeros(2)
        self._dcm_err = np.zeros(2)
        self._t0 = 0.0
        self._k = 0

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
        self.estimator.reset()
        self.stabilizer.reset()
        self.posture.reset()
        self.ankle.reset()
        self.landing.reset()
        self.leveler.reset()
        self.conformation.reset()
        if self.step_adjuster is not None:
            self.step_adjuster.reset()
        self._shift_foot.fill(0.0)
        self._anchor[:] = self._foot_position[0, :, :2]
        self._anchor_yaw[:] = self._yaw_plan[0]
        self._latched.fill(True)
        self._liftoff_err.fill(0.0)
        self._was_contact.fill(True)
        self._transform.fill(0.0)
        self._stance_landed.fill(True)
        self._dz_prev.fill(0.0)
        self.metrics_tracker.reset()
        self._t0 = float(obs.t)
        self._k = 0

    def pattern_index(self, t: float) -> int:
        """Pattern sample used at time ``t`` [s] of the run."""
        tau = t - self._t0 - self.config.start_time
        return self.pattern.index(max(tau, 0.0))

    def step(self, obs: Any) -> Command:
        """One control tick (see the module docstring)."""
        cfg = self.config
        k = self.pattern_index(float(obs.t))
        ft = obs.ft
        fl, fr = ft["l_ft"], ft["r_ft"]
        # Feet where the estimator assumes them: planned plus the landing offsets (last tick)
        h = self.landing.offset
        feet = self._feet_cmd
        feet[:] = self._foot_position[k]
        feet[:, 2] += h
        adj = self.step_adjuster
        if adj is not None:
            feet[:, :2] += adj.feet
        latched = self._latched
        if self._odometry:
            if latched[0]:
                feet[0, :2] = self._anchor[0]
            if latched[1]:
                feet[1, :2] = self._anchor[1]
        est = self.estimator.update(
            obs.q_joints,
            obs.v_joints,
            obs.imu.orientation,
            obs.imu.angular_velocity,
            (fl.force, fr.force),
            (fl.torque, fr.torque),
            feet,
            self._contact[k],
        )
        supported = est.supported
        if self._odometry:  # leg odometry: a foot is anchored where it became loaded
            for i in (0, 1):
                if not est.loaded[i]:
                    latched[i] = False
                elif not latched[i]:
                    latched[i] = True
                    self._anchor[i] = est.sole_position[i, :2]
                    self._anchor_yaw[i] = est.sole_yaw[i]
        # Early contacts of the swing foot -> landing offsets of this tick
        z_meas = self._z_meas
        cop, (l0, l1) = est.cop, est.loaded.tolist()
        if self._relative_touch:  # the other loaded foot's command + the real difference
            zt, dz = self._T_target[:, 2, 3].tolist(), self._dz_prev
            dzs = float(est.sole_position[0, 2] - est.sole_position[1, 2])
            z_meas[0] = zt[1] - dz[0] + dzs if l1 else math.nan
            z_meas[1] = zt[0] - dz[1] - dzs if l0 else math.nan
        else:
            z_meas[0] = cop[0, 2] if l0 else math.nan
            z_meas[1] = cop[1, 2] if l1 else math.nan
        h = self.landing.update(
            est.fz, self._contact[k], self._swing_phase[k], self._z_plan[k], z_meas
        )

        # CoM stabilizer, Eq. (27)
        com_cmd = self._com_cmd
        com_des = self.com_ref[k]
        dcm_des = self.dcm_ref[k]
        vrp_des = self._vrp[k]
        if adj is not None:
            sup = int(self._support[k])
            touched = sup >= 0 and bool(self.landing.touched[1 - sup])
            adj.update(k, est.dcm, dcm_des, supported, touched)
            com_des, dcm_des, vrp_des = self._adapted(com_des, dcm_des, vrp_des, adj.offsets)
            self.metrics_tracker.record_shift(k, adj.feet, adj.final_com_offset)
        if cfg.landing.support_shift_gain > 0.0:
            com_des, dcm_des, vrp_des = self._support_shift(k, est, com_des, dcm_des, vrp_des)
        com_cmd[:] = com_des
        if cfg.stabilizer_enabled:
            ve, de = self._vrp_err, self._dcm_err
            if supported:
                (v0, v1, _), (r0, r1, _) = est.vrp.tolist(), vrp_des.tolist()
                (d0, d1, _), (e0, e1, _) = est.dcm.tolist(), dcm_des.tolist()
                ve[0], ve[1] = v0 - r0, v1 - r1
                de[0], de[1] = d0 - e0, d1 - e1
            else:
                ve.fill(0.0)
                de.fill(0.0)
            off_c = self.stabilizer.update(ve, de).offset
            com_cmd[0] += off_c[0]
            com_cmd[1] += off_c[1]
        # Posture feedback -> Δτ^d
        if cfg.posture_enabled and supported:
            delta_tau = self.posture.update(est.tilt, est.tilt_rate).delta_tau
        else:
            delta_tau = self._zero2
        # Ankle compliance, Eqs. (18)-(20) with Eq. (19)
        landed = self._landed
        np.greater(self.landing.touched, self._contact[k], out=landed)  # touched & ~contact
        dcm_err = None
        if supported and cfg.ankle_compliance.dcm_cop_gain != (0.0, 0.0):
            (d0, d1, _), (e0, e1, _) = est.dcm.tolist(), dcm_des.tolist()
            Rh = self._R_torso[k]  # the path heading
            c_, s_ = float(Rh[0, 0]), float(Rh[1, 0])
            dcm_err = self._dcm_err_h
            dcm_err[0] = c_ * (d0 - e0) + s_ * (d1 - e1)
            dcm_err[1] = -s_ * (d0 - e0) + c_ * (d1 - e1)
        ank = self.ankle.update(
            est.wrench,
            self._fz_des[k],
            self._tau_des[k],
            delta_tau,
            landed=landed,
            dcm_error=dcm_err,
        )
        off = ank.offset
        if self._relative_touch:
            self._dz_prev[:] = off[:, 0]
        # Targets, Eq. (21), and IK
        T = self._T_cmd
        T[:] = self._sole_T[k]
        T[:, 2, 3] += h
        if adj is not None:
            T[:, :2, 3] += adj.feet
        # built here in the checked form: skip the per-tick validation
        R_torso, com_ik = self._R_torso[k], com_cmd
        if self._reanchor:
            com_ik = self._com_ik
            com_ik[:] = com_cmd
            R_torso = self._reanchored(k, T, com_ik, R_torso)
        if cfg.leveling.enabled:  # swing soles levelled; the sum kept inside ±limit
            standing = self._standing
            np.logical_or(self.landing.touched, self._contact[k], out=standing)
            rel = self._lev_yaw
            heading = math.atan2(float(R_torso[1, 0]), float(R_torso[0, 0]))
            y0, y1 = self._yaw_plan[k].tolist()
            rel[0], rel[1] = _wrap(y0 - heading), _wrap(y1 - heading)
            lev = self.leveler.update(est.tilt, standing, rel)
            off_ik = self._off_ik
            off_ik[:] = off
            off_ik[:, 1:] += lev
            tilt_ik = off_ik[:, 1:]
            np.minimum(
                np.maximum(tilt_ik, self._tilt_low, out=tilt_ik), self._tilt_limits, out=tilt_ik
            )
        else:
            off_ik = off
        if cfg.conformation.enabled:  # after the clamp: the IK's soles follow real ones
            if off_ik is off:
                off_ik = self._off_ik
                off_ik[:] = off
            self.conformation.step(  # adds its corrections to off_ik
                est.R_world_base,
                self.estimator.R_base_soles,
                off,
                off_ik,
                self._tilt_limits,
                est.fz,
                self._contact[k],
                self.landing.touched,
            )
        Tt = offset_sole_poses(T, off_ik, out=self._T_target)  # Eq. (21), both soles
        if cfg.leveling.enabled:  # a levelled swing foot's path kept in the real world too
            self.leveler.level_positions(T, Tt, self._standing)
        T_l, T_r = Tt[0], Tt[1]
        targets = IKTargets.trusted(T_l, T_r, com_ik, R_torso, self.q_arms)
        q_cmd = self.ik.solve(targets)
        ik_ok = self.ik.ok
        self.metrics_tracker.update(float(obs.t), k, dcm_des, est, off, ik_ok)
        if not cfg.log:
            return Command(q=q_cmd.copy())
        # One fresh buffer per tick (the log keeps it), filled by one concatenation.
        buf = np.concatenate(
            (
                ank.desired[:, 0],
                est.fz,
                ank.desired[:, 1:],
                est.wrench[:, 1:],
                off,
                com_des,
                com_cmd,
                est.com,
                dcm_des,
                est.dcm,
                vrp_des,
                est.vrp,
                est.zmp,
                delta_tau,
                est.tilt,
                h,
            ),
            axis=None,
        )
        info: dict[str, np.ndarray | float] = {
            key: buf[sl] if shape is None else buf[sl].reshape(shape)
            for key, sl, shape in _INFO_LAYOUT
        }
        info["com_offset"] = com_cmd[:2] - com_des[:2]
        if adj is not None:
            info["foot_shift"] = adj.feet.copy()
        info["landing_offset"] = buf[_LANDING_OFFSET]
        if cfg.leveling.enabled:
            info["leveling"] = self.leveler.offset.copy()
            info["leveling_shift"] = self.leveler.shift.copy()
        if cfg.conformation.enabled:
            info["conformation"] = self.conformation.correction.copy()
        info["phase"] = float(self._phase[k])
        info["supported"] = float(supported)
        info["ik_ok"] = float(ik_ok)
        return Command(q=q_cmd.copy(), info=info)

    def _reanchored(
        self, k: int, T: np.ndarray, com: np.ndarray, R_torso: np.ndarray
    ) -> np.ndarray:
        """Move the sole and CoM targets (in place) and the torso target to the real stance.

        See ``WalkingControllerConfig.reanchor``. Returns the torso target.
        """
        contact = self._contact[k]
        yaw_plan = self._yaw_plan[k]
        latched, anchor = self._latched, self._anchor
        err = self._liftoff_err
        for i in (0, 1):  # a planned lift-off: remember how far the foot is from its plan
            if self._was_contact[i] and not contact[i]:
                self._stance_landed[i] = False
                if latched[i]:
                    err[i, 0] = anchor[i, 0] - T[i, 0, 3]
                    err[i, 1] = anchor[i, 1] - T[i, 1, 3]
                    err[i, 2] = _wrap(float(self._anchor_yaw[i]) - float(yaw_plan[i]))
                else:
                    err[i].fill(0.0)
            self._was_contact[i] = contact[i]
            if contact[i] and latched[i]:
                self._stance_landed[i] = True
        # blend by the planned load shares of the feet standing where they landed (the
        # measured shares chatter with the contacts)
        landed = self._stance_landed
        f0, f1 = self._fz_des[k].tolist()
        w0 = f0 if (landed[0] and contact[0]) else 0.0
        w1 = f1 if (landed[1] and contact[1]) else 0.0
        ay = self._anchor_yaw
        xf = self._transform  # [delta, rx, ry, px - rx, py - ry]: kept while not standing
        if w0 + w1 > 1e-9:
            w0, w1 = w0 / (w0 + w1), w1 / (w0 + w1)
            # planar transform real -> plan, blended by the load shares
            d0 = _wrap(float(yaw_plan[0]) - float(ay[0]))
            d1 = _wrap(float(yaw_plan[1]) - float(ay[1]))
            xf[0] = w0 * d0 + w1 * d1
            xf[1] = w0 * anchor[0, 0] + w1 * anchor[1, 0]
            xf[2] = w0 * anchor[0, 1] + w1 * anchor[1, 1]
            xf[3] = w0 * T[0, 0, 3] + w1 * T[1, 0, 3] - xf[1]
            xf[4] = w0 * T[0, 1, 3] + w1 * T[1, 1, 3] - xf[2]
        delta, rx, ry, tx, ty = xf.tolist()
        px, py = rx + tx, ry + ty
        c, sn = math.cos(delta), math.sin(delta)

        def to_ik(x: float, y: float) -> tuple[float, float]:
            x, y = x - rx, y - ry
            return c * x - sn * y + px, sn * x + c * y + py

        new = self._reanchor_xy
        for i in (0, 1):
            if contact[i] and self._stance_landed[i]:  # standing: where it was loaded
                x, y = float(anchor[i, 0]), float(anchor[i, 1])
                yaw = float(ay[i])
            else:  # swinging (or not landed yet): the plan, from where it lifted off
                s_ = 1.0 if contact[i] else float(self._swing_phase[k, i])
                f = 1.0 - s_ * s_ * s_ * (10.0 - 15.0 * s_ + 6.0 * s_ * s_)
                x = float(T[i, 0, 3]) + f * float(err[i, 0])
                y = float(T[i, 1, 3]) + f * float(err[i, 1])
                yaw = float(yaw_plan[i]) + f * float(err[i, 2])
            new[i, 0], new[i, 1] = to_ik(x, y)
            new[i, 2] = yaw + delta
        for i in (0, 1):
            T[i, 0, 3], T[i, 1, 3] = new[i, 0], new[i, 1]
            cy, sy = math.cos(new[i, 2]), math.sin(new[i, 2])
            T[i, 0, 0], T[i, 0, 1], T[i, 1, 0], T[i, 1, 1] = cy, -sy, sy, cy
        com[0], com[1] = to_ik(float(com[0]), float(com[1]))
        Rz = self._Rz
        Rz[0, 0], Rz[0, 1], Rz[1, 0], Rz[1, 1] = c, -sn, sn, c
        return np.matmul(Rz, R_torso, out=self._R_torso_buf)

    def _adapted(
        self, com: np.ndarray, dcm: np.ndarray, vrp: np.ndarray, offsets: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """References plus the step adjustment's horizontal offsets (into buffers)."""
        out = self._adapted_refs
        for o, r, d in zip(out, (com, dcm, vrp), offsets, strict=True):
            o[:] = r
            o[:2] += d
        return out

    def _support_shift(
        self, k: int, est: Any, com: np.ndarray, dcm: np.ndarray, vrp: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """References moved towards the support an early-landed foot found (LandingConfig)."""
        lc = self.config.landing
        shift = self._shift_foot
        contact = self._contact[k]
        touched = self.landing.touched
        w = est.wrench
        # The two feet on Python floats (numpy calls on 2-vectors cost more than the algebra);
        # the numpy path only on the rare ticks where a foot found support.
        f_min, h_min = self.config.estimator.contact_force, lc.support_shift_height
        off = self.landing.offset
        found0 = not contact[0] and touched[0] and w[0, 0] > f_min and off[0] > h_min
        found1 = not contact[1] and touched[1] and w[1, 0] > f_min and off[1] > h_min
        if found0 or found1:
            found = np.array((found0, found1))
            fz = np.where(found, w[:, 0], 1.0)
            cx = -w[:, 2] / fz  # CoP in the sole frame (torques about the sole centre)
            cy = w[:, 1] / fz
            yaw = self.pattern.feet.yaw[k]
            c, sn = np.cos(yaw), np.sin(yaw)
            g = lc.support_shift_gain
            shift[found, 0] = (g * (c * cx - sn * cy))[found]
            shift[found, 1] = (g * (sn * cx + c * cy))[found]
        (s00, s01), (s10, s11) = shift.tolist()
        if not contact[0] and not touched[0]:
            s00 = s01 = 0.0
        if not contact[1] and not touched[1]:
            s10 = s11 = 0.0
        lim = lc.support_shift_limit
        # np.clip(x, -lim, lim), NaN kept
        s00 = -lim if s00 < -lim else (lim if s00 > lim else s00)
        s01 = -lim if s01 < -lim else (lim if s01 > lim else s01)
        s10 = -lim if s10 < -lim else (lim if s10 > lim else s10)
        s11 = -lim if s11 < -lim else (lim if s11 > lim else s11)
        shift[0, 0], shift[0, 1], shift[1, 0], shift[1, 1] = s00, s01, s10, s11
        fz0, fz1 = self._fz_des[k].tolist()
        total = fz0 + fz1
        a0, a1 = (fz0 / total, fz1 / total) if total > 1e-9 else (0.0, 0.0)
        d = self._shift
        d[0] = a0 * s00 + a1 * s10
        d[1] = a0 * s01 + a1 * s11
        d[2] = 0.0
        # into buffers (used within this tick only)
        out_c, out_d, out_v = self._shifted
        np.add(com, d, out=out_c)
        np.add(dcm, d, out=out_d)
        np.add(vrp, d, out=out_v)
        return out_c, out_d, out_v

    def metrics(self) -> dict[str, Any]:
        """Controller metrics merged into ``metrics.json`` (see :class:`WalkingMetrics`)."""
        return self.metrics_tracker.result()
