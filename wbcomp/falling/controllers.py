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
            rest: on                           # rest on knees and hands (default off)

    ``detection: off`` never leaves normal control (the "no protection" baseline).
    The compliant joints of each arm (swing, roll, elbow: the order of ``offset_limit``)
    are chosen from the protective posture at the hand touchdown
    (:func:`~wbcomp.falling.arm_posture.compliance_joints`), without a motion the
    description's ``arm_joints``.
    ``arm_hold`` (:class:`ArmHoldStageConfig`) bounds the stroke of each arm's offsets
    inside the compliance core (no windup), optionally keeps every yield until the freeze
    (``latch``), freezes them shortly after that hand's estimated touchdown and may then
    re-extend them in part (``support_fraction``): the compliance cushions the touchdown,
    then the arms carry the torso instead of yielding until it lies on the chest. ``rest``
    (:class:`RestStageConfig`) then blends the whole body into a resting posture on the
    knees and hands chosen by the arm statics (:mod:`wbcomp.falling.rest_posture`).

Logged every tick (``ctrl/...``): ``fall/detected``, ``fall/tilt``, ``fall/tilt_rate``,
``fall/motion_time`` (NaN before the trigger), ``fall/rest_distance`` (the measured
knee-to-hand distance the resting posture was chosen for, NaN before), ``arm/offsets``
(6,), ``arm/hand_height`` (2,), ``arm/hand_rate`` (2,), ``arm/force`` (2,), ``arm/torque``
(6,), plus the inner controller's keys prefixed ``<inner name>/``. Controller metrics:
``detection_time_s`` (``None`` if never), ``max_arm_offset_rad``,
``peak_estimated_hand_force_N``, ``rest_distance_m``, ``rest_torque_ratio``, and the inner
controller's metrics prefixed ``<inner name>/``.

Ground-truth metrics (peak contact forces, true hand height error, torso speed) are not
controller metrics: see :mod:`wbcomp.falling.metrics`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from ..exceptions import ConfigError, ParameterError
from ..interfaces import Command, Observation
from ..runner.controller import ControllerContext, register_controller
from ..runner.hooks import register_metrics_hook
from .arm_compliance import ArmCompliance
from .arm_posture import compliance_joints
from .controller_config import ArmComplianceControllerConfig, FallProtectionConfig
from .detection import FallDetector
from .metrics import falling_metrics_hook
from .profiles import smoothstep
from .protective_motion import ProtectiveMotion, load_protective_motion
from .rest_posture import (
    RestCandidate,
    fit_distance,
    knee_hand_distance,
    motion_touchdown,
    rest_candidates,
    select_rest_posture,
)

__all__ = ["ArmComplianceController", "FallProtectionController"]


# ------------------------------------------------------------------------------ helpers
#: Resting-posture candidates per (robot, touchdown posture, search settings, hips): the
#: search takes ~1 s and is the same for every run of a task (a study's cells).
_REST_CANDIDATES: dict[tuple[Any, ...], list[RestCandidate]] = {}


def _cached_rest_candidates(
    robot: Any, q_touch: np.ndarray, config: Any, hips: tuple[str, ...]
) -> list[RestCandidate]:
    key = (robot.name, q_touch.tobytes(), repr(config.to_dict()), tuple(hips))
    if key not in _REST_CANDIDATES:
        _REST_CANDIDATES[key] = rest_candidates(robot, q_touch, config, hips)
    return _REST_CANDIDATES[key]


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
        self.motion: ProtectiveMotion | None = None
        stage = cfg.protective_motion
        if stage.enabled and stage.file is not None:
            try:
                self.motion = ProtectiveMotion.load(stage.file)
            except (OSError, KeyError, ValueError) as exc:
                raise ConfigError(f"{path}.protective_motion.file", f"cannot load: {exc}") from None
        elif stage.enabled:
            self.motion = load_protective_motion(robot, stage.motion)
        if self.motion is not None and tuple(self.motion.joint_names) != tuple(robot.joint_names):
            raise ParameterError(
                "protective_motion", self.motion.joint_names, "joint names differ from robot"
            )
        self.arms = ArmCompliance(robot, dt, self._arm_config(), self._compliant_joints())
        self._idx = self.arms.joint_indices
        self._hold = self._arm_hold()
        limit = self._hold.offset_limit
        self._offset_limit = None if limit is None else np.tile(np.asarray(limit, float), 2)
        if self._offset_limit is not None and self._hold.limit_mode == "core":
            self.arms.set_stroke_limit(self._offset_limit)
        self._rest_candidates: list[RestCandidate] = []
        self._rest_first: RestCandidate | None = None
        if cfg.rest.enabled and self.motion is not None:
            q_touch, distance = motion_touchdown(robot, self.motion)
            hips = stage.motion.joints.hip_pitch
            self._rest_candidates = _cached_rest_candidates(robot, q_touch, cfg.rest.posture, hips)
            if self._rest_candidates:  # none (a robot the grid does not fit): no rest stage
                self._rest_first = select_rest_posture(
                    self._rest_candidates, distance, cfg.rest.posture
                )
        self._reset_state()

    def _arm_config(self) -> Any:
        """The arm compliance settings for the motion's arm strategy.

        A strut lands on straight arms, the hands under the shoulders: its contact force
        passes along the arm, and a yield started early (``lead_time``) would fold the
        elbows before the touchdown. Eq. (32) then acts on the measured hand height.
        """
        arms = self.config.arm_compliance
        return replace(arms, lead_time=0.0) if self._struts() else arms

    def _struts(self) -> bool:
        """Whether the protective motion lands the arms as struts (``arm_strategy``)."""
        return self.motion is not None and self.motion.metadata.get("arm_strategy") == "strut"

    def _arm_hold(self) -> Any:
        """``strut_hold`` for a strut motion, else ``arm_hold``."""
        return self.config.strut_hold if self._struts() else self.config.arm_hold

    def _compliant_joints(self) -> dict[str, tuple[str, str, str]] | None:
        """(swing, roll, elbow) per arm in the motion's posture at the hand touchdown."""
        motion = self.motion
        if motion is None:
            return None
        t = motion.hand_contact_time
        return compliance_joints(
            self.robot, motion.configuration(t if math.isfinite(t) else motion.chest_contact_time)
        )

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
        self._rest_touchdown = math.inf  # [s] first estimated hand touchdown (rest stage)
        self._rest_second: RestCandidate | None = None  # for the measured distance
        self._rest_distance: float | None = None  # [m] measured knee-to-hand distance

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
        hold = self._hold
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

    def _rest_blend(self, t: float, obs: Observation, hands: Any, q: np.ndarray) -> np.ndarray:
        """The command blended into the resting postures (``rest``).

        ``q`` is the protective command, with the arm offsets or without them
        (``keep_offsets``: they are added after the blend). ``delay`` after the first hand
        touchdown, into the posture for the modelled
        knee-to-hand distance; ``select_delay`` after it, into the posture for the distance
        measured then (IMU and encoders), its hips fitted to that distance
        (:func:`~wbcomp.falling.rest_posture.fit_distance`), each over ``duration``.
        """
        rest = self.config.rest
        first = self._rest_first
        if first is None or self.motion_start is None:
            return q
        if not math.isfinite(self._rest_touchdown) and np.any(hands <= rest.contact_height):
            self._rest_touchdown = t
        since = t - self._rest_touchdown
        s1 = smoothstep((since - rest.delay) / rest.duration)
        q = q + s1 * (first.q[7:] - q)
        if since < rest.select_delay:
            return q
        if self._rest_second is None:
            q_est = self.arms.estimator.configuration(obs.imu.orientation, obs.q_joints)
            self._rest_distance = knee_hand_distance(self.robot, q_est)
            chosen = select_rest_posture(self._rest_candidates, self._rest_distance, rest.posture)
            hips = self.config.protective_motion.motion.joints.hip_pitch
            self._rest_second = fit_distance(self.robot, chosen, self._rest_distance, hips)
        s2 = smoothstep((since - rest.select_delay) / rest.duration)
        return q + s2 * (self._rest_second.q[7:] - q)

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
        keep = self.config.rest.keep_offsets
        if self.detected and keep:
            q = self._rest_blend(t, obs, np.asarray(state.hand_height), q)
        if self.detected and self.arms.enabled:
            state = state._replace(offsets=self._hold_offsets(t, state))
            q = q.copy()
            q[idx] = q[idx] + state.offsets
            self._max_offset = max(self._max_offset, float(np.max(np.abs(state.offsets))))
        else:  # log what is applied: no offsets before the detection
            state = state._replace(offsets=np.zeros_like(state.offsets))
        if self.detected and not keep:
            q = self._rest_blend(t, obs, np.asarray(state.hand_height), q)
        info["fall/rest_distance"] = (
            math.nan if self._rest_distance is None else self._rest_distance
        )
        if self.detected:
            self._peak_force = max(self._peak_force, float(np.max(state.force)))
        info.update(_arm_info(state))
        return Command(q=q, info=info)

    def metrics(self) -> dict[str, Any]:
        """Detection, arm offset, estimated hand force and resting-posture metrics.

        ``detection_time_s``, ``max_arm_offset_rad``, ``peak_estimated_hand_force_N``,
        ``rest_distance_m`` (the measured knee-to-hand distance the resting posture was
        chosen for), ``rest_torque_ratio`` (its worst static arm torque ratio) and
        ``rest_candidates`` (how many resting postures the search found; 0: the stage
        does not act, e.g. on a robot whose ranges the grid does not fit).
        """
        rest = self._rest_second if self._rest_second is not None else self._rest_first
        out: dict[str, Any] = {
            "detection_time_s": self.detection_time,
            "motion_start_time_s": self.motion_start,
            "max_arm_offset_rad": self._max_offset,
            "peak_estimated_hand_force_N": self._peak_force,
            "rest_distance_m": self._rest_distance,
            "rest_torque_ratio": None if rest is None else rest.torque_ratio,
            "rest_candidates": len(self._rest_candidates),
        }
        prefix = self.inner_name.rsplit(":", 1)[-1]
        out.update({f"{prefix}/{k}": v for k, v in self.inner.metrics().items()})
        return out


register_controller("arm_compliance", ArmComplianceController, replace=True)
register_controller("fall_protection", FallProtectionController, replace=True)
# Ground-truth falling metrics (hand height error, impact peaks...) in every run's metrics.
register_metrics_hook("falling", falling_metrics_hook)
