"""Runner controllers of the falling-protection layer: ``arm_compliance`` and ``fall_protection``.

Both wrap an *inner* controller (any registered controller, ``hold`` by default) built
with :meth:`wbcomp.runner.ControllerContext.make_controller`, so they compose with
standing and walking.

``arm_compliance`` (:class:`ArmComplianceController`)
    Runs the inner controller (e.g. ``hold`` of a kneeling posture) and adds the arm
    compliance offsets of :class:`~wbcomp.falling.arm_compliance.ArmCompliance` to its arm
    joint commands (Eqs. (30)-(32))::

        controller:
          name: arm_compliance
          config:
            inner: {name: hold, config: {posture: initial}}
            arm_compliance: {preset: paper}        # or {enabled: false}: rigid arms

``fall_protection`` (:class:`FallProtectionController`)
    Normal control by the inner controller until the :class:`~wbcomp.falling.FallDetector`
    fires; then the protective motion (:func:`~wbcomp.falling.load_protective_motion`,
    sampled at the time since the detection, blended from the last inner command over
    ``blend_time``) with arm compliance on its arm joints. Each stage is switchable::

        controller:
          name: fall_protection
          config:
            inner: {name: hold}
            detection: on                      # or a mapping: {enabled: true, detector: {...}}
            protective_motion: on              # off: freeze the last inner command instead
            arm_compliance: on                 # off: rigid arms (same motion)
            arm_hold: {offset_limit: [0.38, 0.1, 0.38], delay: 0.05, latch: true}  # off: paper

    ``detection: off`` never leaves normal control (the "no protection" baseline).
    ``arm_hold`` (:class:`ArmHoldStageConfig`) bounds the stroke of each arm's offsets
    inside the compliance core (no windup), optionally keeps every yield until the freeze
    (``latch``), freezes them shortly after that hand's estimated touchdown and may then
    re-extend them in part (``support_fraction``): the compliance cushions the touchdown,
    then the arms carry the torso instead of yielding until it lies on the chest.

Logged every tick (``ctrl/...``): ``fall/detected``, ``fall/tilt``, ``fall/tilt_rate``,
``fall/motion_time`` (NaN before the trigger), ``arm/offsets`` (6,), ``arm/hand_height``
(2,), ``arm/hand_rate`` (2,), ``arm/force`` (2,), ``arm/torque`` (6,), plus the inner
controller's keys prefixed ``<inner name>/``. Controller metrics: ``detection_time_s``
(``None`` if never), ``max_arm_offset_rad``, ``peak_estimated_hand_force_N``, and the inner
controller's metrics prefixed ``<inner name>/``.

Ground-truth metrics (peak contact forces, true hand height error, torso speed) are not
controller metrics: see :mod:`wbcomp.falling.metrics`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from ..exceptions import ConfigError, ParameterError
from ..interfaces import Command, Observation
from ..runner.controller import ControllerContext, register_controller
from ..runner.hooks import register_metrics_hook
from .arm_compliance import ArmCompliance, ArmComplianceConfig
from .config import FallDetectorConfig, ProtectiveMotionConfig
from .detection import FallDetector
from .metrics import falling_metrics_hook
from .profiles import smoothstep
from .protective_motion import ProtectiveMotion, load_protective_motion

__all__ = [
    "ArmComplianceController",
    "ArmComplianceControllerConfig",
    "DetectionStageConfig",
    "FallProtectionConfig",
    "ArmHoldStageConfig",
    "FallProtectionController",
    "InnerControllerConfig",
    "ProtectiveMotionStageConfig",
]


# ------------------------------------------------------------------------------ config
def _mapping(d: Any, path: str, valid: tuple[str, ...]) -> Mapping[str, Any]:
    if d is None:
        return {}
    if not isinstance(d, Mapping):
        raise ConfigError(path, f"must be a mapping, got {type(d).__name__}")
    for key in d:
        if key not in valid:
            raise ConfigError(f"{path}.{key}", f"unknown key; valid keys: {', '.join(valid)}")
    return d


def _switch(value: Any, path: str) -> tuple[bool | None, Mapping[str, Any]]:
    """A stage given as ``true``/``false`` or as a mapping (its ``enabled`` is popped)."""
    if value is None:
        return None, {}
    if isinstance(value, bool):
        return value, {}
    if not isinstance(value, Mapping):
        raise ConfigError(path, f"must be true, false or a mapping, got {value!r}")
    rest = dict(value)
    enabled = rest.pop("enabled", None)
    if enabled is not None and not isinstance(enabled, bool):
        raise ConfigError(f"{path}.enabled", f"must be true or false, got {enabled!r}")
    return enabled, rest


def _optional_str(value: Any, path: str) -> str | None:
    if value is not None and not isinstance(value, str):
        raise ConfigError(path, f"must be a string or null, got {value!r}")
    return value


def _number(value: Any, path: str, minimum: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(path, f"must be a finite number, got {value!r}")
    if value < minimum:
        raise ConfigError(path, f"must be >= {minimum:g}, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class InnerControllerConfig:
    """The wrapped controller.

    Attributes:
        name: Registered controller name (``hold``, ``walking``...) or ``module:attr``.
        config: Its configuration (validated by that controller).
    """

    name: str = "hold"
    config: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_dict(cls, d: Any, path: str = "inner") -> InnerControllerConfig:
        """Build from ``{name: ..., config: {...}}``; raises ConfigError naming the path."""
        d = _mapping(d, path, ("name", "config"))
        name = d.get("name", "hold")
        if not isinstance(name, str) or not name:
            raise ConfigError(f"{path}.name", f"must be a controller name, got {name!r}")
        config = d.get("config") or {}
        if not isinstance(config, Mapping):
            raise ConfigError(f"{path}.config", "must be a mapping")
        return cls(name=name, config=dict(config))


@dataclass(frozen=True)
class ArmComplianceControllerConfig:
    """Configuration of the ``arm_compliance`` controller.

    Attributes:
        inner: Controller giving the nominal command q^d (default ``hold``).
        arm_compliance: Arm compliance settings (``enabled: false`` gives rigid arms).
    """

    inner: InnerControllerConfig = field(default_factory=InnerControllerConfig)
    arm_compliance: ArmComplianceConfig = field(default_factory=ArmComplianceConfig)

    @classmethod
    def from_dict(cls, d: Any, path: str = "controller.config") -> ArmComplianceControllerConfig:
        """Build from the task file's mapping; ``arm_compliance`` may be ``on``/``off``."""
        d = _mapping(d, path, ("inner", "arm_compliance"))
        inner = InnerControllerConfig.from_dict(d.get("inner"), f"{path}.inner")
        enabled, sub = _switch(d.get("arm_compliance"), f"{path}.arm_compliance")
        if enabled is not None:
            sub = {**sub, "enabled": enabled}
        arms = ArmComplianceConfig.from_dict(sub, f"{path}.arm_compliance")
        return cls(inner=inner, arm_compliance=arms)


@dataclass(frozen=True)
class DetectionStageConfig:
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
class ProtectiveMotionStageConfig:
    """Protective motion stage of ``fall_protection``.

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
    blend_time: float = 0.1
    time_offset: float = 0.0
    start: str = "tilt"
    max_wait: float = 0.3
    file: str | None = None
    motion: ProtectiveMotionConfig = field(default_factory=ProtectiveMotionConfig)


@dataclass(frozen=True)
class ArmHoldStageConfig:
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
    * ``"clip"`` (session 2): the core runs unbounded and its output is clipped; its
      ``Δq`` winds up past the limit, which then acts as a latch (the applied offset
      stays at the limit until the core comes back below it).

    ``brake_deceleration`` adds a stroke governor on the applied offsets: their growth
    rate is bounded by ``sqrt(2·a·(limit − |Δq|))``, so each arm decelerates at most at
    ``a`` before the end of its stroke instead of hitting it at full yield rate (a hard
    stop of the falling torso on the arm).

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
            (each |Δq| only grows): a yield, once made, is kept. This is what the
            session-2 ``clip`` windup did by accident at the stroke end.
        support_fraction: After its freeze, each arm's offsets move to this fraction of
            their frozen value (1: stay where they stopped; < 1: the arm re-extends
            part of its yield and pushes the torso back up, onto straighter arms whose
            servos hold it within their torque limits).
        support_time: [s] duration of that move (quintic smoothstep).
    """

    enabled: bool = True
    contact_height: float = 0.005
    delay: float = 0.05
    offset_limit: tuple[float, float, float] | None = None
    limit_mode: str = "core"
    brake_deceleration: float | None = None
    latch: bool = False
    support_fraction: float = 1.0
    support_time: float = 0.3

    LIMIT_MODES: ClassVar[tuple[str, ...]] = ("core", "clip")

    def __post_init__(self) -> None:
        if not (math.isfinite(self.contact_height) and math.isfinite(self.delay)):
            raise ParameterError("arm_hold", self, "contact_height and delay must be finite")
        if self.delay < 0.0:
            raise ParameterError("delay", self.delay, "must be >= 0 [s]")
        limit = self.offset_limit
        if limit is not None and (
            len(limit) != 3 or not all(math.isfinite(v) and v >= 0.0 for v in limit)
        ):
            raise ParameterError("offset_limit", limit, "must be 3 finite numbers >= 0 [rad]")
        if self.limit_mode not in self.LIMIT_MODES:
            raise ParameterError(
                "limit_mode", self.limit_mode, f"must be one of {', '.join(self.LIMIT_MODES)}"
            )
        if not (math.isfinite(self.support_fraction) and 0.0 <= self.support_fraction <= 1.0):
            raise ParameterError("support_fraction", self.support_fraction, "must be in [0, 1]")
        if not (math.isfinite(self.support_time) and self.support_time > 0.0):
            raise ParameterError("support_time", self.support_time, "must be > 0 [s]")
        a = self.brake_deceleration
        if a is not None:
            if not (math.isfinite(a) and a > 0.0):
                raise ParameterError("brake_deceleration", a, "must be finite and > 0 [rad/s²]")
            if limit is None:
                raise ParameterError("brake_deceleration", a, "needs an offset_limit")


@dataclass(frozen=True)
class FallProtectionConfig:
    """Configuration of the ``fall_protection`` controller.

    Attributes:
        inner: Normal controller (``hold``, ``walking``...).
        detection: Fall detection stage.
        protective_motion: Protective motion stage.
        arm_compliance: Arm compliance stage (active after the detection only).
        arm_hold: When each arm's compliance offsets are frozen (after its touchdown).
    """

    inner: InnerControllerConfig = field(default_factory=InnerControllerConfig)
    detection: DetectionStageConfig = field(default_factory=DetectionStageConfig)
    protective_motion: ProtectiveMotionStageConfig = field(
        default_factory=ProtectiveMotionStageConfig
    )
    arm_compliance: ArmComplianceConfig = field(default_factory=ArmComplianceConfig)
    arm_hold: ArmHoldStageConfig = field(default_factory=ArmHoldStageConfig)

    KEYS = ("inner", "detection", "protective_motion", "arm_compliance", "arm_hold")

    @classmethod
    def from_dict(cls, d: Any, path: str = "controller.config") -> FallProtectionConfig:
        """Build from the task file's mapping.

        ``detection``, ``protective_motion`` and ``arm_compliance`` accept ``on``/``off``
        (YAML booleans) or a mapping of their settings, optionally with ``enabled``.

        Raises:
            ConfigError: Unknown key, wrong type or invalid value, naming the dotted path.
        """
        d = _mapping(d, path, cls.KEYS)
        inner = InnerControllerConfig.from_dict(d.get("inner"), f"{path}.inner")

        p = f"{path}.detection"
        enabled, sub = _switch(d.get("detection"), p)
        sub = _mapping(sub, p, ("act", "detector"))
        act = sub.get("act", True)
        if not isinstance(act, bool):
            raise ConfigError(f"{p}.act", f"must be true or false, got {act!r}")
        detection = DetectionStageConfig(
            enabled=True if enabled is None else enabled,
            act=act,
            detector=FallDetectorConfig.from_dict(sub.get("detector"), f"{p}.detector"),
        )

        p = f"{path}.protective_motion"
        enabled, sub = _switch(d.get("protective_motion"), p)
        sub = _mapping(sub, p, ("blend_time", "time_offset", "start", "max_wait", "file", "motion"))
        start = sub.get("start", "tilt")
        if start not in ("detection", "tilt"):
            raise ConfigError(f"{p}.start", f"must be 'detection' or 'tilt', got {start!r}")
        stage = ProtectiveMotionStageConfig(
            enabled=True if enabled is None else enabled,
            blend_time=_number(sub.get("blend_time", 0.1), f"{p}.blend_time"),
            time_offset=_number(sub.get("time_offset", 0.0), f"{p}.time_offset"),
            start=start,
            max_wait=_number(sub.get("max_wait", 0.3), f"{p}.max_wait"),
            file=_optional_str(sub.get("file"), f"{p}.file"),
            motion=ProtectiveMotionConfig.from_dict(sub.get("motion"), f"{p}.motion"),
        )

        p = f"{path}.arm_compliance"
        enabled, sub = _switch(d.get("arm_compliance"), p)
        if enabled is not None:
            sub = {**sub, "enabled": enabled}
        arms = ArmComplianceConfig.from_dict(sub, p)

        p = f"{path}.arm_hold"
        enabled, sub = _switch(d.get("arm_hold"), p)
        sub = _mapping(
            sub,
            p,
            (
                "contact_height",
                "delay",
                "offset_limit",
                "limit_mode",
                "brake_deceleration",
                "latch",
                "support_fraction",
                "support_time",
            ),
        )
        limit = sub.get("offset_limit")
        if limit is not None:
            if not isinstance(limit, list | tuple) or len(limit) != 3:
                raise ConfigError(
                    f"{p}.offset_limit", f"must be 3 numbers [rad] or null, got {limit!r}"
                )
            limit = tuple(_number(v, f"{p}.offset_limit.{i}") for i, v in enumerate(limit))
        mode = sub.get("limit_mode", "core")
        if mode not in ArmHoldStageConfig.LIMIT_MODES:
            valid = " or ".join(repr(m) for m in ArmHoldStageConfig.LIMIT_MODES)
            raise ConfigError(f"{p}.limit_mode", f"must be {valid}, got {mode!r}")
        brake = sub.get("brake_deceleration")
        if brake is not None:
            brake = _number(brake, f"{p}.brake_deceleration")
            if brake <= 0.0:
                raise ConfigError(f"{p}.brake_deceleration", f"must be > 0, got {brake!r}")
            if limit is None:
                raise ConfigError(f"{p}.brake_deceleration", "needs an offset_limit")
        latch = sub.get("latch", False)
        if not isinstance(latch, bool):
            raise ConfigError(f"{p}.latch", f"must be true or false, got {latch!r}")
        fraction = _number(sub.get("support_fraction", 1.0), f"{p}.support_fraction")
        if fraction > 1.0:
            raise ConfigError(f"{p}.support_fraction", f"must be in [0, 1], got {fraction!r}")
        support_time = _number(sub.get("support_time", 0.3), f"{p}.support_time")
        if support_time <= 0.0:
            raise ConfigError(f"{p}.support_time", f"must be > 0 [s], got {support_time!r}")
        hold = ArmHoldStageConfig(
            enabled=True if enabled is None else enabled,
            contact_height=_number(
                sub.get("contact_height", 0.005), f"{p}.contact_height", -math.inf
            ),
            delay=_number(sub.get("delay", 0.05), f"{p}.delay"),
            offset_limit=limit,
            limit_mode=mode,
            brake_deceleration=brake,
            latch=latch,
            support_fraction=fraction,
            support_time=support_time,
        )
        return cls(
            inner=inner,
            detection=detection,
            protective_motion=stage,
            arm_compliance=arms,
            arm_hold=hold,
        )


# ------------------------------------------------------------------------------ helpers
def _prefixed(name: str, info: Mapping[str, Any]) -> dict[str, Any]:
    prefix = name.rsplit(":", 1)[-1]
    return {f"{prefix}/{k}": v for k, v in info.items()}


def _arm_info(state: Any) -> dict[str, Any]:
    """Log entries of an :class:`ArmComplianceState`."""
    return {
        "arm/offsets": state.offsets,
        "arm/hand_height": state.hand_height,
        "arm/hand_rate": state.hand_rate,
        "arm/force": state.force,
        "arm/torque": state.torque,
    }


# ------------------------------------------------------------------------------ controllers
class ArmComplianceController:
    """``arm_compliance``: inner command plus the arm compliance offsets (a factory).

    Args:
        robot: The robot.
        dt: [s] control period.
        config: Configuration dict (:class:`ArmComplianceControllerConfig`).
        context: Runner context (used to build the inner controller).
    """

    def __init__(
        self, robot: Any, dt: float, config: dict[str, Any], context: ControllerContext
    ) -> None:
        path = context.config_path
        self.config = ArmComplianceControllerConfig.from_dict(config, path)
        inner = self.config.inner
        self.inner_name = inner.name
        self.inner = context.make_controller(inner.name, inner.config, f"{path}.inner.config")
        self.arms = ArmCompliance(robot, dt, self.config.arm_compliance)
        self._idx = self.arms.joint_indices
        self._max_offset = 0.0
        self._peak_force = 0.0

    def reset(self, obs: Observation) -> None:
        """Reset the inner controller and the compliance state."""
        self.inner.reset(obs)
        self.arms.reset()
        self._max_offset = 0.0
        self._peak_force = 0.0

    def step(self, obs: Observation) -> Command:
        """Inner command with ``q* = q^d + Δq`` on the arm joints."""
        cmd = self.inner.step(obs)
        q = np.array(cmd.q, dtype=float)
        idx = self._idx
        imu = obs.imu
        state = self.arms.update(
            imu.orientation, imu.angular_velocity, obs.q_joints, obs.v_joints, q[idx]
        )
        q[idx] += state.offsets
        self._max_offset = max(self._max_offset, float(np.max(np.abs(state.offsets))))
        self._peak_force = max(self._peak_force, float(np.max(state.force)))
        info = _prefixed(self.inner_name, cmd.info)
        info.update(_arm_info(state))
        return Command(q=q, info=info)

    def metrics(self) -> dict[str, Any]:
        """``max_arm_offset_rad``, ``peak_estimated_hand_force_N`` and the inner metrics."""
        out: dict[str, Any] = {
            "max_arm_offset_rad": self._max_offset,
            "peak_estimated_hand_force_N": self._peak_force,
        }
        prefix = self.inner_name.rsplit(":", 1)[-1]
        out.update({f"{prefix}/{k}": v for k, v in self.inner.metrics().items()})
        return out


class FallProtectionController:
    """``fall_protection``: normal control → detected fall → protective motion + compliant arms.

    Args:
        robot: The robot.
        dt: [s] control period.
        config: Configuration dict (:class:`FallProtectionConfig`).
        context: Runner context (used to build the inner controller).

    Attributes:
        motion: The protective motion (``None`` when that stage is off).
        detector: The fall detector.
        detected: Whether a fall has been detected.
        detection_time: [s] time of the detection (``None`` before).
    """

    def __init__(
        self, robot: Any, dt: float, config: dict[str, Any], context: ControllerContext
    ) -> None:
        path = context.config_path
        self.config = FallProtectionConfig.from_dict(config, path)
        cfg = self.config
        self.robot = robot
        self.dt = float(dt)
        self.inner_name = cfg.inner.name
        self.inner = context.make_controller(
            cfg.inner.name, cfg.inner.config, f"{path}.inner.config"
        )
        self.detector = FallDetector(cfg.detection.detector)
        self.arms = ArmCompliance(robot, dt, cfg.arm_compliance)
        self._idx = self.arms.joint_indices
        limit = cfg.arm_hold.offset_limit
        self._offset_limit = None if limit is None else np.tile(np.asarray(limit, float), 2)
        if self._offset_limit is not None and cfg.arm_hold.limit_mode == "core":
            self.arms.set_stroke_limit(self._offset_limit)
        self.motion: ProtectiveMotion | None = None
        stage = cfg.protective_motion
        if stage.enabled and stage.file is not None:
            try:
                self.motion = ProtectiveMotion.load(stage.file)
            except (OSError, KeyError, ValueError) as exc:
                raise ConfigError(f"{path}.protective_motion.file", f"cannot load: {exc}") from None
        elif stage.enabled:
            self.motion = load_protective_motion(robot, stage.motion)
            if tuple(self.motion.joint_names) != tuple(robot.joint_names):
                raise ParameterError(
                    "protective_motion", self.motion.joint_names, "joint names differ from robot"
                )
        self._reset_state()

    def _reset_state(self) -> None:
        self.detector.reset()
        self.arms.reset()
        self.detected = False
        self.detection_time: float | None = None
        self.motion_start: float | None = None
        self._q_last: np.ndarray | None = None
        self._q_frozen: np.ndarray | None = None
        self._blend_offset = np.zeros(self.robot.n_joints)
        self._max_offset = 0.0
        self._peak_force = 0.0
        self._touchdown = np.full(2, math.inf)  # [s] first estimated touchdown per hand
        self._held: np.ndarray | None = None  # (6,) offsets applied, frozen per side
        self._frozen = np.zeros(2, dtype=bool)
        self._governed = np.zeros(6)  # (6,) [rad] output of the stroke governor
        self._freeze_time = np.full(2, math.inf)  # [s] per side
        self._latched = np.zeros(6)  # (6,) [rad] largest yields so far (latch)

    def reset(self, obs: Observation) -> None:
        """Reset the inner controller, the detector and the compliance state."""
        self.inner.reset(obs)
        self._reset_state()

    def _trigger(self, t: float) -> None:
        """Fall detected at ``t``: freeze the last inner command, start the compliance."""
        self.detected = True
        self.detection_time = t
        last = self._q_last if self._q_last is not None else self.robot.q_stand[7:]
        self._q_frozen = np.array(last, dtype=float)
        self.arms.reset()
        self._governed.fill(0.0)
        self._latched.fill(0.0)

    def _maybe_start(self, t: float) -> None:
        """Start the motion clock at ``t`` if the start condition holds."""
        stage = self.config.protective_motion
        if self.motion is None or self.motion_start is not None or self.detection_time is None:
            return
        if stage.start == "tilt":
            last = self.detector.last
            tilt = last.pitch if last is not None else math.inf
            waited = t - self.detection_time
            if tilt < stage.motion.initial_tilt and waited < stage.max_wait:
                return
        self.motion_start = t
        start = self.motion.sample(stage.time_offset)
        self._blend_offset = np.asarray(self._q_frozen, dtype=float) - start

    def _protective_command(self, t: float) -> np.ndarray:
        """Joint targets at ``t`` after a detection."""
        stage = self.config.protective_motion
        if self.motion is None or self.motion_start is None:
            return np.array(self._q_frozen, dtype=float)
        tau = t - self.motion_start
        q = self.motion.sample(tau + stage.time_offset)
        if stage.blend_time > 0.0:
            q += (1.0 - smoothstep(tau / stage.blend_time)) * self._blend_offset
        return q

    def _hold_offsets(self, t: float, state: Any) -> np.ndarray:
        """Compliance offsets with the sides that have landed frozen (``arm_hold``)."""
        hold = self.config.arm_hold
        offsets = np.asarray(state.offsets, dtype=float)
        limit = self._offset_limit
        if limit is not None and hold.limit_mode == "clip":
            offsets = np.clip(offsets, -limit, limit)
        if limit is not None and hold.brake_deceleration is not None:
            offsets = self._govern(offsets, limit, hold.brake_deceleration)
        if hold.latch:
            prev = self._latched
            keep = (np.abs(offsets) < np.abs(prev)) & (offsets * prev >= 0.0)
            offsets = np.where(keep, prev, offsets)
            prev[:] = offsets
        if not hold.enabled:
            return offsets
        down = (np.asarray(state.hand_height) <= hold.contact_height) & ~np.isfinite(
            self._touchdown
        )
        self._touchdown[down] = t
        if self._held is None:
            self._held = offsets.copy()
        for i in range(2):
            side = slice(3 * i, 3 * i + 3)
            if not self._frozen[i]:
                self._held[side] = offsets[side]
                self._frozen[i] = t - self._touchdown[i] >= hold.delay
                self._freeze_time[i] = t
        if hold.support_fraction == 1.0:
            return self._held.copy()
        out = self._held.copy()
        for i in np.flatnonzero(self._frozen):
            s = smoothstep((t - self._freeze_time[i]) / hold.support_time)
            out[3 * i : 3 * i + 3] *= 1.0 - (1.0 - hold.support_fraction) * s
        return out

    def _govern(self, offsets: np.ndarray, limit: np.ndarray, decel: float) -> np.ndarray:
        """Stroke governor: the applied offsets brake at ``decel`` before the stroke end.

        The applied offset follows the compliance output; while it grows in magnitude its
        step is bounded by ``T·sqrt(2·decel·(limit − |Δq|))`` (the largest rate from which
        a constant deceleration ``decel`` stops at the limit), and never past the limit.
        Steps back towards zero are not bounded beyond the core's own rate limit.
        """
        g = self._governed
        step = offsets - g
        growing = step * np.where(g != 0.0, g, step) > 0.0
        room = np.maximum(limit - np.abs(g), 0.0)
        bound = np.minimum(self.dt * np.sqrt(2.0 * decel * room), room)
        step = np.where(growing, np.clip(step, -bound, bound), step)
        g += step
        return g.copy()

    def step(self, obs: Observation) -> Command:
        """Command of the current stage (see the module docstring)."""
        t = float(obs.t)
        imu = obs.imu
        info: dict[str, Any] = {}
        detection = self.config.detection
        if not self.detected:
            cmd = self.inner.step(obs)
            q = np.array(cmd.q, dtype=float)
            self._q_last = q
            info.update(_prefixed(self.inner_name, cmd.info))
        if detection.enabled:
            fired = self.detector.update(t, imu.orientation, imu.angular_velocity)
            if fired and self.detection_time is None:
                if detection.act:
                    self._trigger(t)
                else:
                    self.detection_time = t
        if self.detected:
            self._maybe_start(t)
            q = self._protective_command(t + self.dt)
        last = self.detector.last
        info["fall/detected"] = 1.0 if self.detection_time is not None else 0.0
        info["fall/tilt"] = last.pitch if last is not None else math.nan
        info["fall/tilt_rate"] = last.pitch_rate if last is not None else math.nan
        info["fall/motion_time"] = (
            t - self.motion_start if self.motion_start is not None else math.nan
        )
        idx = self._idx
        q_arm = q[idx]
        state = self.arms.update(
            imu.orientation, imu.angular_velocity, obs.q_joints, obs.v_joints, q_arm
        )
        if self.detected and self.arms.enabled:
            state = state._replace(offsets=self._hold_offsets(t, state))
            q = q.copy()
            q[idx] = q_arm + state.offsets
            self._max_offset = max(self._max_offset, float(np.max(np.abs(state.offsets))))
        else:  # log what is applied: no offsets before the detection
            state = state._replace(offsets=np.zeros_like(state.offsets))
        if self.detected:
            self._peak_force = max(self._peak_force, float(np.max(state.force)))
        info.update(_arm_info(state))
        return Command(q=q, info=info)

    def metrics(self) -> dict[str, Any]:
        """``detection_time_s``, ``max_arm_offset_rad``, ``peak_estimated_hand_force_N``."""
        out: dict[str, Any] = {
            "detection_time_s": self.detection_time,
            "motion_start_time_s": self.motion_start,
            "max_arm_offset_rad": self._max_offset,
            "peak_estimated_hand_force_N": self._peak_force,
        }
        prefix = self.inner_name.rsplit(":", 1)[-1]
        out.update({f"{prefix}/{k}": v for k, v in self.inner.metrics().items()})
        return out


register_controller("arm_compliance", ArmComplianceController, replace=True)
register_controller("fall_protection", FallProtectionController, replace=True)
# Ground-truth falling metrics (hand height error, impact peaks...) in every run's metrics.
register_metrics_hook("falling", falling_metrics_hook)
