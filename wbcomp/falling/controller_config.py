"""Configuration of the falling runner controllers (``arm_compliance``, ``fall_protection``).

Every class is a :class:`~wbcomp.config.ConfigBase`: ``from_dict`` checks each field
against its annotation and raises a :class:`~wbcomp.exceptions.ConfigError` naming the
dotted path. Each stage of ``fall_protection`` has an ``enabled`` switch, so the task file
may write it ``on``/``off`` or as a mapping of its settings (see :mod:`wbcomp.config`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, Any, ClassVar, Literal

from ..config import ConfigBase, NonNegative, Positive, Range, fail
from .arm_compliance import ArmComplianceConfig
from .config import FallDetectorConfig, ProtectiveMotionConfig, check_built
from .rest_posture import RestPostureConfig

__all__ = [
    "ArmComplianceControllerConfig",
    "ArmHoldStageConfig",
    "DetectionStageConfig",
    "FallProtectionConfig",
    "InnerControllerConfig",
    "ProtectiveMotionStageConfig",
    "RestStageConfig",
]


@dataclass(frozen=True)
class InnerControllerConfig(ConfigBase):
    """The wrapped controller.

    Attributes:
        name: Registered controller name (``hold``, ``walking``...) or ``module:attr``.
        config: Its configuration (validated by that controller).
    """

    name: str = "hold"
    config: dict[str, Any] = field(default_factory=dict)

    def _validate(self, path: str) -> None:
        if not self.name:
            fail(f"{path}.name" if path else "name", "must be a controller name")


@dataclass(frozen=True)
class ArmComplianceControllerConfig(ConfigBase):
    """Configuration of the ``arm_compliance`` controller.

    Attributes:
        inner: Controller giving the nominal command q^d (default ``hold``).
        arm_compliance: Arm compliance settings (``enabled: false`` gives rigid arms).
    """

    inner: InnerControllerConfig = field(default_factory=InnerControllerConfig)
    arm_compliance: ArmComplianceConfig = field(default_factory=ArmComplianceConfig)

    default_path: ClassVar[str] = "controller.config"


@dataclass(frozen=True)
class DetectionStageConfig(ConfigBase):
    """Fall detection stage of ``fall_protection``.

    Attributes:
        enabled: Run the detector (false: never leave normal control).
        act: Act on a detection (false: monitor only, the detection is logged and
            reported but normal control continues; for checking the detector on tasks).
        detector: Thresholds of the :class:`~wbcomp.falling.FallDetector`.
    """

    enabled: bool = True
    act: bool = True
    detector: FallDetectorConfig = field(default_factory=FallDetectorConfig)


@dataclass(frozen=True)
class ProtectiveMotionStageConfig(ConfigBase):
    """Protective motion stage of ``fall_protection``.

    Sources: the paper plays the off-line motion once the fall is detected; the blend,
    the start condition and its times are wbcomp's additions (values: wbcomp's estimates).

    Attributes:
        enabled: Play the protective motion after a detection (false: freeze the last
            command of the inner controller).
        blend_time: [s] the difference between the last inner command and the motion's
            first sample fades out over this time (quintic smoothstep).
        time_offset: [s] the motion is sampled at ``time since start + time_offset``.
        start: When the motion clock starts: ``"detection"`` (at the detection) or
            ``"tilt"`` (once the measured forward torso tilt reaches the tilt the motion was
            optimised from, ``motion.initial_tilt``, so that the open-loop motion meets
            the fall in the state it was planned for; the last command is held meanwhile).
        max_wait: [s] with ``start: tilt``, start at the latest this long after detection.
        file: A ``.npz`` file written by :meth:`ProtectiveMotion.save` to play instead of the
            motion of ``motion`` (whose settings are then only used for ``initial_tilt``).
        motion: Optimisation/mapping settings of the motion; the defaults use the
            committed BHR-6P file, other settings regenerate (slow) and cache it.
    """

    enabled: bool = True
    blend_time: Annotated[float, NonNegative] = 0.1
    time_offset: Annotated[float, NonNegative] = 0.0
    start: Literal["detection", "tilt"] = "tilt"
    max_wait: Annotated[float, NonNegative] = 0.3
    file: str | None = None
    motion: ProtectiveMotionConfig = field(default_factory=ProtectiveMotionConfig)


@dataclass(frozen=True)
class ArmHoldStageConfig(ConfigBase):
    """Hold stage of the compliant arms in ``fall_protection``: cushion, brake, then support.

    Each arm's compliance offsets are bounded by a stroke (``offset_limit``) and frozen
    (held at their value) once that hand has been on the ground (estimated height
    ``<= contact_height``) for ``delay``: the compliance cushions the touchdown, then the
    arm, position-controlled at its yielded posture, carries the torso (the servo's torque
    limit still lets it give way under overload). Without it, Eq. (32) keeps the arms
    yielding as long as the hands are below h0, until they no longer carry the torso,
    which then lands on the chest.

    The stroke is enforced in one of two ways (``limit_mode``):

    * ``"core"`` (default): the bound is part of the compliance core's own ``Δq`` bounds
      (:meth:`~wbcomp.falling.ArmCompliance.set_stroke_limit`), whose anti-windup stops
      ``Δq`` and ``Δq̇`` at it: nothing runs past the stroke;
    * ``"clip"``: the core runs unbounded and its output is clipped; its
      ``Δq`` winds up past the limit, which then acts as a latch (the applied offset
      stays at the limit until the core comes back below it).

    ``brake_deceleration`` adds a stroke governor on the applied offsets: their growth
    rate is bounded by ``sqrt(2·a·(limit − |Δq|))``, so each arm decelerates at most at
    ``a`` before the end of its stroke instead of hitting it at full yield rate (a hard
    stop of the falling torso on the arm).

    Sources: the whole stage is wbcomp's addition (the paper's arms comply until the robot
    lies on the ground); every value is wbcomp's estimate, tuned on the built-in plant.

    Attributes:
        enabled: Freeze the offsets after the touchdown (false: the compliance acts until
            the end, the paper's behaviour; ``offset_limit`` still applies).
        contact_height: [m] estimated hand height that counts as a touchdown.
        delay: [s] time the hand stays compliant after its touchdown.
        offset_limit: [rad] largest |Δq| applied to (shoulder pitch, shoulder roll, elbow)
            of each arm during the fall (the stroke of the cushion); ``None``: only the
            compliance's own ``dp_limit`` and the joint range.
        limit_mode: ``"core"`` or ``"clip"``, see above.
        brake_deceleration: [rad/s²] deceleration of the stroke governor (> 0), or
            ``None`` (no governor). Needs ``offset_limit``.
        latch: Until an arm is frozen, its applied offsets never move back towards zero
            (each |Δq| only grows): a yield, once made, is kept (what the ``clip``
            windup does by accident at the stroke end).
        support_fraction: After its freeze, each arm's offsets move to this fraction of
            their frozen value (1: stay where they stopped; < 1: the arm re-extends
            part of its yield and pushes the torso back up, onto straighter arms whose
            servos hold it within their torque limits).
        support_time: [s] duration of that move (quintic smoothstep).
    """

    enabled: bool = True
    contact_height: float = 0.005
    delay: Annotated[float, NonNegative] = 0.05
    offset_limit: Annotated[tuple[float, float, float], NonNegative] | None = None
    limit_mode: Literal["core", "clip"] = "core"
    brake_deceleration: Annotated[float, Positive] | None = None
    latch: bool = False
    support_fraction: Annotated[float, Range(0.0, 1.0)] = 1.0
    support_time: Annotated[float, Positive] = 0.3

    def __post_init__(self) -> None:
        check_built(self)

    def _validate(self, path: str) -> None:
        if self.brake_deceleration is not None and self.offset_limit is None:
            where = f"{path}.brake_deceleration" if path else "brake_deceleration"
            fail(where, "needs an offset_limit")


@dataclass(frozen=True)
class RestStageConfig(ConfigBase):
    """Resting stage of ``fall_protection``: after the touchdown, the whole body goes to rest.

    ``delay`` after the first estimated hand touchdown, the command (protective motion plus
    the arm offsets) is blended over ``duration`` into the resting posture of
    :func:`~wbcomp.falling.rest_posture.select_rest_posture`: on the knees and hands at the
    modelled touchdown's knee-to-hand distance, every arm joint inside
    ``posture.max_torque_ratio`` of its torque limit under the resting load (the candidates
    are searched once at start-up around the modelled touchdown posture); ``select_delay``
    after the touchdown, into the candidate for the distance measured then. Where the search
    finds no candidate (a robot whose ranges the grid does not fit) the stage does not act,
    and the controller metric ``rest_candidates`` is 0. Without it the
    motion goes on to the posture it was optimised to reach at the chest touchdown (legs
    extended), and the robot rests on its toes and hands with the shoulders at their torque
    limit.

    Sources: the stage is wbcomp's addition (the paper's robot lies on the ground); the
    values are wbcomp's estimates.

    Attributes:
        enabled: Go to the resting posture (false, the default: the protective motion to
            its end). ``rest: on`` turns it on; a mapping of settings needs
            ``enabled: true``.
        contact_height: [m] estimated hand height that counts as the touchdown.
        delay: [s] from the first hand touchdown to the start of the blend.
        select_delay: [s] from the first hand touchdown to the second choice of the resting
            posture, for the knee-to-hand distance measured then (IMU and encoders: the
            hands may have slid during the landing); a second blend of ``duration`` follows.
        duration: [s] of each blend (quintic smoothstep).
        keep_offsets: Blend the protective motion into the resting postures and add the
            arm compliance offsets (frozen by ``arm_hold``) on top; false: blend the
            command with its offsets, which re-extends the yielded arms against the ground.
        posture: Search of the resting posture.
    """

    enabled: bool = False
    contact_height: float = 0.005
    delay: Annotated[float, NonNegative] = 0.05
    select_delay: Annotated[float, NonNegative] = 0.3
    duration: Annotated[float, Positive] = 0.3
    keep_offsets: bool = False
    posture: RestPostureConfig = field(default_factory=RestPostureConfig)

    def __post_init__(self) -> None:
        check_built(self)


@dataclass(frozen=True)
class FallProtectionConfig(ConfigBase):
    """Configuration of the ``fall_protection`` controller.

    Attributes:
        inner: Normal controller (``hold``, ``walking``...).
        detection: Fall detection stage.
        protective_motion: Protective motion stage.
        arm_compliance: Arm compliance stage (active after the detection only).
        arm_hold: When each arm's compliance offsets are frozen (after its touchdown).
        strut_hold: ``arm_hold`` for a protective motion whose arms land as struts
            (straight, the hands under the shoulders: ``arm_strategy``): a strut carries by
            its alignment and is not cushioned by a bent elbow.
        rest: The resting posture after the touchdown (off by default).
    """

    inner: InnerControllerConfig = field(default_factory=InnerControllerConfig)
    detection: DetectionStageConfig = field(default_factory=DetectionStageConfig)
    protective_motion: ProtectiveMotionStageConfig = field(
        default_factory=ProtectiveMotionStageConfig
    )
    arm_compliance: ArmComplianceConfig = field(default_factory=ArmComplianceConfig)
    arm_hold: ArmHoldStageConfig = field(default_factory=ArmHoldStageConfig)
    strut_hold: ArmHoldStageConfig = field(default_factory=ArmHoldStageConfig)
    rest: RestStageConfig = field(default_factory=RestStageConfig)

    default_path: ClassVar[str] = "controller.config"
