"""Typed configuration of the falling-protection layer (Section IV-B).

Three dataclasses, one per concept:

* :class:`ImpactConfig`: the virtual spring-damper of Eq. (32).
* :class:`FallDetectorConfig`: IMU-based fall detection thresholds.
* :class:`ProtectiveMotionConfig`: the reduced-model optimisation of the protective
  falling motion (after the paper's ref. [19]) and its whole-body mapping.

Each is a :class:`~wbcomp.config.ConfigBase`: ``from_dict(d, path=..., source=None)``
(the shared validator :mod:`wbcomp.config`) rejects unknown keys, wrong types and
out-of-range values with :class:`wbcomp.exceptions.ConfigError` naming the dotted path, and
``to_dict()`` gives back plain Python values (used to hash the optimisation settings). The
same checks run in ``__post_init__`` and raise :class:`wbcomp.exceptions.ParameterError`
when the dataclass is built directly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Any, ClassVar, Literal

from ..config import ConfigBase, NonNegative, Positive, Range, fail, validate
from ..exceptions import ConfigError, ParameterError


def _at(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


def check_built(obj: Any) -> None:
    """Validate a directly built config (:func:`~wbcomp.config.validate`).

    Raises:
        ParameterError: Naming the first bad field.
    """
    try:
        validate(obj)
    except ConfigError as exc:
        value = getattr(obj, exc.path.split(".")[0], None)
        raise ParameterError(exc.path, value, exc.rule) from None


@dataclass(frozen=True)
class ImpactConfig(ConfigBase):
    """Virtual spring-damper between hand and ground, Eq. (32).

    Sources: the paper prints the law but no values; K = 2e5 N/m, B = 1e5 N·s/m and
    h0 = 0.06 m come from the public code base of the BHR robot line. The damping gate is
    wbcomp's reading of the law (see :mod:`wbcomp.falling.impact`).

    Attributes:
        stiffness: K [N/m], virtual spring stiffness (public BHR code base).
        damping: B [N·s/m], virtual damping, acting on downward hand velocity only
            (public BHR code base).
        rest_height: h0 [m], rest length of the virtual spring: the estimated force is non-zero
            once the hand is lower than h0 above the knees, so the arms yield before contact
            (public BHR code base).
        damping_gate: True (wbcomp's reading, the default): the damping term acts only once
            the hand is within ``rest_height`` of the ground. False: Eq. (32) as printed,
            ``B·max(-ḣ, 0)`` at any height.
    """

    stiffness: Annotated[float, Positive] = 2.0e5
    damping: Annotated[float, Positive] = 1.0e5
    rest_height: Annotated[float, Positive] = 0.06
    damping_gate: bool = True

    def __post_init__(self) -> None:
        check_built(self)

    default_path: ClassVar[str] = "impact"


@dataclass(frozen=True)
class FallDetectorConfig(ConfigBase):
    """Thresholds of :class:`wbcomp.falling.FallDetector`.

    The detector looks at the forward pitch tilt of the torso (from the IMU orientation) and
    its rate (from the IMU gyro). A sample is "falling" when the tilt is above ``min_tilt``,
    the forward tilt rate is above ``tilt_rate_threshold`` and the tilt predicted
    ``prediction_horizon`` ahead (tilt + horizon·rate) is above ``tilt_threshold``. With
    ``prediction_horizon = 0`` this is a plain tilt threshold. Standing and walking on flat
    ground keep the torso within 0.1°; stepping onto the 2.5 cm box of ``walk_uneven``
    lurches it forwards to 9.6° at up to 1 rad/s, and the walking controller recovers. The
    defaults therefore ask for 0.19 rad (10.9°) of tilt, about the tilt from which the
    protective motion is played (``ProtectiveMotionConfig.initial_tilt``, 0.2 rad), so
    detecting later than that would not start the motion any earlier.

    Sources: the paper detects the fall with the IMU but gives no law or threshold; the
    detector and every threshold here are wbcomp's estimates (tuned on the built-in plant).

    Attributes:
        tilt_threshold: [rad] predicted forward tilt that declares a fall (default 0.3 rad,
            17°).
        min_tilt: [rad] minimum current forward tilt (default 0.19 rad), so that a fast but
            small torso oscillation (a lurch while walking) never fires.
        tilt_rate_threshold: [rad/s] minimum forward tilt rate (default 0.5 rad/s).
        prediction_horizon: [s] look-ahead used to predict the tilt (default 0.2 s).
        debounce_samples: number of consecutive falling samples before the detector latches.
        imu_pitch_offset: [rad] forward pitch of the IMU frame in the nominal upright posture
            (subtracted from the measured tilt).
        use_dcm: also declare a fall when the DCM is outside the support polygon by more than
            ``dcm_margin`` (needs the caller to pass the DCM distance).
        dcm_margin: [m] distance of the DCM outside the support polygon that counts as falling.
    """

    tilt_threshold: Annotated[float, Positive] = 0.3
    min_tilt: Annotated[float, NonNegative] = 0.19
    tilt_rate_threshold: Annotated[float, NonNegative] = 0.5
    prediction_horizon: Annotated[float, NonNegative] = 0.2
    debounce_samples: Annotated[int, Range(1)] = 3
    imu_pitch_offset: float = 0.0
    use_dcm: bool = False
    dcm_margin: Annotated[float, NonNegative] = 0.03

    def __post_init__(self) -> None:
        check_built(self)

    def _validate(self, path: str) -> None:
        if self.min_tilt > self.tilt_threshold:
            fail(_at(path, "min_tilt"), "must be <= tilt_threshold")

    default_path: ClassVar[str] = "fall_detector"


@dataclass(frozen=True)
class OptimizerConfig(ConfigBase):
    """Settings of the deterministic SLSQP run of the protective-motion optimisation.

    Sources: neither the paper nor its ref. [19] (as the paper describes it) gives the
    optimiser or the cost; every value here, the cost weights included, is wbcomp's
    estimate.

    Attributes:
        max_iterations: SLSQP iteration limit.
        tolerance: SLSQP ``ftol``.
        finite_difference_step: relative step of the finite-difference gradients.
        dt: [s] fixed RK4 step of the reduced-model simulation.
        horizon: [s] longest simulated fall; a fall that has not ended by then is infeasible.
        chest_weight: weight of the squared chest impact force in the objective.
        knee_weight: weight of the squared knee impact force in the objective.
        force_scale: [N] force used to normalise the objective.
        regularization: weight of the squared flywheel excursion (rad², keeps the solution
            unique when the impact terms are flat).
        seed: seed of the random pre-sampling of the decision space.
        samples: number of random decision vectors evaluated to pick the SLSQP starts.
        starts: number of SLSQP runs (from the best pre-samples and the fixed guesses).
    """

    max_iterations: Annotated[int, Range(1)] = 200
    tolerance: Annotated[float, Positive] = 1e-9
    finite_difference_step: Annotated[float, Positive] = 1e-6
    dt: Annotated[float, Positive] = 1e-3
    horizon: Annotated[float, Positive] = 2.0
    chest_weight: Annotated[float, NonNegative] = 1.0
    knee_weight: Annotated[float, NonNegative] = 0.5
    force_scale: Annotated[float, Positive] = 1000.0
    regularization: Annotated[float, NonNegative] = 1e-4
    seed: Annotated[int, NonNegative] = 0
    samples: Annotated[int, NonNegative] = 600
    starts: Annotated[int, Range(1)] = 3

    def __post_init__(self) -> None:
        check_built(self)


@dataclass(frozen=True)
class FallJointsConfig(ConfigBase):
    """Joints driven by the protective motion besides ``robot.arm_joints``.

    Attributes:
        hip_pitch: (left, right) hip pitch joints.
        knee: (left, right) knee joints.
        ankle_pitch: (left, right) ankle pitch joints (held at their standing angle).
        waist_pitch: waist pitch joint.
    """

    hip_pitch: tuple[str, str] = ("l_hip_pitch", "r_hip_pitch")
    knee: tuple[str, str] = ("l_knee_pitch", "r_knee_pitch")
    ankle_pitch: tuple[str, str] = ("l_ankle_pitch", "r_ankle_pitch")
    waist_pitch: str = "waist_pitch"


@dataclass(frozen=True)
class ProtectiveMotionConfig(ConfigBase):
    """Reduced-model protective falling motion (ref. [19]) and its whole-body mapping.

    Phase 1 is a telescopic inverted pendulum with flywheel pivoting on the toe edge until the
    knees touch; phase 2 an inverted pendulum with flywheel of fixed length pivoting on the
    knee until the chest touches. See :mod:`wbcomp.falling.pendulum` for the derivation.

    Sources: the two models and their sequence are the paper's (Sec. IV-B, after its ref.
    [19]); the reduced-model parameters (geometry, mass, inertia, joint ranges, rate and
    torque limits, pad stiffnesses) are read off the robot description (for BHR-6P:
    wbcomp's model built from the published figures; the 50 kg mass is the paper's);
    every setting below (initial state, margins, arm posture, sampling) is wbcomp's
    estimate.

    Attributes:
        initial_tilt: [rad] forward rotation of the whole (rigid, standing-posture) robot about
            the toe edge when the protective motion starts.
        initial_tilt_rate: [rad/s] its rate at that time.
        flywheel_inertia: [kg·m²] pitch inertia of the flywheel; ``None`` = the robot's
            centroidal pitch inertia in the standing posture.
        min_knee_margin: [rad] margin kept from the knee joint limits.
        min_flywheel_margin: [rad] margin kept from the hip/waist pitch joint limits.
        waist_share: fraction of the flywheel (upper-body pitch) angle realised by the waist
            pitch joint, the rest by both hip pitch joints.
        flywheel_torque_limit: [N·m] limit of the flywheel torque; ``None`` = twice the hip
            pitch joint torque limit.
        min_segment_duration: [s] shortest duration of a profile segment.
        max_segment_duration: [s] longest duration of a profile segment.
        chest_stiffness: [N/m] contact stiffness used to turn the chest touchdown velocity into
            an estimated peak force (F = v·sqrt(k·m_eff)); ``None`` = the robot's chest pad.
        knee_stiffness: [N/m] same for the knees (both knees together); ``None`` = the robot's
            knee pads (sum of both).
        arm_ready_time: [s] time at which the arms reach their protective posture.
        elbow_flexion: [rad] elbow bend of the protective arm posture (magnitude). Small
            (wbcomp's estimate, 0.15): the elbow (30 N·m) is the weakest arm joint, and the
            hand load's lever about it, ``|F| · l_forearm · sin(forearm tilt)``, grows with
            the bend; with 0.3 the landed elbows sit at their torque limit and fold on both
            plants (``wbcomp.falling.arm_statics``).
        arm_contact_angle: [rad] angle, from the downward vertical and positive forwards, of the
            shoulder→hand line when the hands touch the ground; sets the shoulder pitch of
            the protective arm posture (wbcomp's estimate, 0.5: the hands land ahead of the
            shoulders, near the friction angle atan 0.8 = 0.67 of the sliding hands, so the
            touchdown's backward friction force does not sweep the arms back under the
            body; with 0.3 they are swept back and the chest lands).
        arm_strategy: how the arms take the landing. ``swing``: the protective posture
            above (the arm swung to ``arm_contact_angle``, a lever on the shoulder).
            ``strut``: each arm straight (elbow on its extension stop) with the hand under
            the shoulder when it lands, its shoulder joints within the reach of the time
            left at their velocity limits (a trapezoidal rate over ``arm_ramp_time``); a
            force along the arm then loads its stops, not its actuators. ``auto``
            (default): ``swing`` if the arm statics say its arms carry it (every arm
            joint's ``|τ|/τ_max`` within ``arm_max_torque_ratio`` under the weight share
            of a robot resting on its knees and hands, in the swing posture at the
            modelled hand touchdown), else ``strut`` (``wbcomp.falling.arm_strategy``).
            If neither carries, the fall is optimised again with the shoulders above the
            straight arm's length plus ``strut_clearance`` until the strut's travel time
            plus ``strut_hold_margin`` (the hands then land once posed), and its strut is
            taken if it carries (``strut`` forced: always, if that fall is feasible).
        arm_max_torque_ratio: [-] the ``auto`` bound (1.0: within the torque limits).
        arm_ramp_time: [s] rate ramp of the ``strut`` arm motion at each end.
        strut_clearance: [m] shoulder height kept above the straight arm's length
            (wbcomp's estimate, set on Talos' ``fall_forward``: with less, the modelled hands
            land before the arms are posed).
        strut_hold_margin: [s] time the shoulders stay up after the strut's travel time
            (wbcomp's estimate, set on Talos' ``fall_forward``: the hands land 0.07 s
            before the end of the hold, the arms posed).
        head_frame: frame at the head centre; the head (a sphere of ``head_radius``) must stay
            above the ground until the chest touches. Empty string: no head constraint.
        head_radius: [m] radius of the head.
        hip_clearance: [m] smallest height of the hip axes (thigh thickness).
        sample_period: [s] period of the stored whole-body joint trajectory.
        hold_time: [s] time the final posture is kept after the modelled chest contact (the
            stored trajectory ends there; :meth:`ProtectiveMotion.sample` holds it after).
        optimizer: settings of the numerical optimisation.
        joints: joint names of the legs and waist.
    """

    initial_tilt: float = 0.20
    initial_tilt_rate: float = 0.8
    flywheel_inertia: Annotated[float, Positive] | None = None
    min_knee_margin: Annotated[float, NonNegative] = 0.05
    min_flywheel_margin: Annotated[float, NonNegative] = 0.05
    waist_share: Annotated[float, Range(0.0, 1.0)] = 0.4
    flywheel_torque_limit: Annotated[float, Positive] | None = None
    min_segment_duration: Annotated[float, Positive] = 0.08
    max_segment_duration: Annotated[float, Positive] = 1.0
    chest_stiffness: Annotated[float, Positive] | None = None
    knee_stiffness: Annotated[float, Positive] | None = None
    arm_ready_time: Annotated[float, NonNegative] = 0.3
    elbow_flexion: Annotated[float, NonNegative] = 0.15
    arm_contact_angle: float = 0.5
    arm_strategy: Literal["auto", "swing", "strut"] = "auto"
    arm_max_torque_ratio: Annotated[float, Positive] = 1.0
    arm_ramp_time: Annotated[float, Positive] = 0.04
    strut_clearance: Annotated[float, NonNegative] = 0.09
    strut_hold_margin: Annotated[float, NonNegative] = 0.07
    head_frame: str = "head"
    head_radius: Annotated[float, NonNegative] = 0.09
    hip_clearance: Annotated[float, NonNegative] = 0.06
    sample_period: Annotated[float, Positive] = 0.004
    hold_time: Annotated[float, NonNegative] = 0.5
    optimizer: OptimizerConfig = field(default_factory=OptimizerConfig)
    joints: FallJointsConfig = field(default_factory=FallJointsConfig)

    def __post_init__(self) -> None:
        check_built(self)

    def _validate(self, path: str) -> None:
        if self.max_segment_duration <= self.min_segment_duration:
            fail(_at(path, "max_segment_duration"), "must be > min_segment_duration")

    default_path: ClassVar[str] = "protective_motion"
