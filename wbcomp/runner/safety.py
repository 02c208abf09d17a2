"""The safety layer between every controller and the robot.

Every command the runner sends to the robot passes through :class:`SafetyLayer` first.
It guarantees, whatever the controller does:

* the joint command is **finite**;
* it lies within the **position limits** ``robot.q_min + margin <= q <= robot.q_max -
  margin`` (``safety.position_margin`` [rad]);
* it moves by at most ``velocity_limit_scale · robot.v_max · dt`` per control period
  from the previous command actually sent (the **velocity limit**);
* the **compliance offsets** a controller reports in ``Command.info`` stay within their
  limits (see *Compliance offsets* below);
* a controller that **raises** or returns a **non-finite** command puts the robot into
  the **safe mode**: the last safe command is held.

Nothing is changed silently. Each tick where the layer had to act is an *event* of one
of the kinds of :data:`FAULT_KINDS`; ``metrics.json`` holds the number of ticks of each
kind under ``faults`` (all zero in a clean run) and the details under ``safety`` (first
time of each kind, clamped joints, whether, when and why the safe mode was entered, how
many ticks it held, when it latched), and
``log.npz`` holds per tick ``safety/events`` (one 0/1 column per kind, in
:data:`FAULT_KINDS` order), ``safety/safe_mode`` (0/1) and ``safety/q_raw`` (the
controller's own command, NaN when it gave none).

Configured from the task file::

    safety:
      enabled: true              # false: monitor only (count, change nothing; a non-finite
                                 # command or an exception then stops the run)
      velocity_limit_scale: 1.0  # fraction of robot.v_max allowed per control period
      position_margin: 0.0       # [rad] kept inside the joint range
      on_exception: hold         # or "raise": stop the run with the controller's error
      latch_after: 0.2           # [s] of continuous failure after which the safe mode latches
      offset_limits: {offset: [0.02, 0.0873, 0.0873], arm/offsets: [1.5708]}

**Safe mode.** With ``on_exception: hold`` (default) an exception raised by the
controller's ``reset`` or ``step``, or a command with a NaN or inf, is counted
(``controller_exception``, ``non_finite_command``) and the command of that tick is the
last safe command (the initial joint posture if there is none yet). The controller is
asked again on the next tick, and its commands are used again as soon as they are valid
(through the velocity limit, so the robot moves back to them without a jump): a transient
failure, e.g. a controller that raises on a 50 ms sensor dropout, costs the dropout and
no more. If it keeps failing for ``latch_after`` [s] in a row the safe mode *latches*:
the controller is no longer called and the robot holds the last safe command until the
end of the run (``latch_after: 0`` latches at the first failure; a failing ``reset``
always latches). With ``on_exception: raise`` the run stops: the exception propagates,
a non-finite command raises :class:`~wbcomp.exceptions.ControlError`, and no output is
written. A command that is not a :class:`~wbcomp.runner.Command` of shape
``(n_joints,)`` is a programming error and always raises
:class:`~wbcomp.exceptions.ControlError`.

**Compliance offsets.** The offsets of the compliance layers are already inside the joint
command when the runner sees it, so they cannot be clamped here; they are *checked*.
``offset_limits`` maps a ``Command.info`` key (matched exactly or as the last part of a
prefixed key, e.g. ``offset`` also matches ``walking/offset``) to the largest allowed
absolute value, one number or one per component of the last axis. The defaults are the
paper's clamps for the controllers shipped with wbcomp: the walking controller's
``offset`` (per foot ``[Δz [m], Δθ_r [rad], Δθ_p [rad]]``: ±0.02 m, ±5°, ±5°) and the
fall controller's ``arm/offsets`` (Table I ``arm_joint`` preset, ±π/2 rad). A controller
may also define ``compliance_limits() -> Mapping[str, ArrayLike]`` giving its own,
exact limits, which replace the configured ones for those keys. A value beyond its limit
(or not finite) is a ``compliance_offset_limit`` event. The compliance core
(:class:`~wbcomp.control.ComplianceController`) clamps ``|Δp|`` itself with anti-windup,
so this event means a layer bypassed or misconfigured it.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np
from numpy import all as all_true
from numpy import any as any_true

from ..exceptions import ConfigError, ControlError
from ..sim.observation import Observation
from ._kernels import limit_command as _limit_kernel
from .controller import Command, Controller
from .schema import ConfigBase, NonNegative, Range

__all__ = [
    "DEFAULT_OFFSET_LIMITS",
    "FAULT_KINDS",
    "SafetyConfig",
    "SafetyLayer",
    "SafeCommand",
]

#: Event kinds counted in ``metrics.json`` under ``faults`` (ticks on which it happened).
FAULT_KINDS = (
    "clamped_position",
    "clamped_velocity",
    "non_finite_command",
    "controller_exception",
    "compliance_offset_limit",
)

_POS, _VEL, _NAN, _EXC, _OFF = range(len(FAULT_KINDS))

#: The paper's compliance clamps for the info keys of the shipped controllers.
DEFAULT_OFFSET_LIMITS: dict[str, tuple[float, ...]] = {
    "offset": (0.02, math.radians(5.0), math.radians(5.0)),
    "arm/offsets": (math.pi / 2.0,),
}


@dataclass(frozen=True)
class SafetyConfig(ConfigBase):
    """Safety layer settings (the ``safety`` section of a task file).

    Attributes:
        enabled: Enforce the limits and the safe mode (``False``: monitor only, the
            events are counted but nothing is changed).
        velocity_limit_scale: Fraction of ``robot.v_max`` [rad/s] a command may move per
            control period, in (0, 1].
        position_margin: [rad] distance kept from ``robot.q_min`` / ``robot.q_max``.
        on_exception: ``"hold"``: a controller exception or a non-finite command enters
            the safe mode (hold the last safe command); ``"raise"``: stop the run.
        latch_after: [s] of continuous controller failure after which the safe mode
            latches (the controller is no longer called); 0 latches at the first failure.
        offset_limits: ``Command.info`` key -> largest absolute value of that compliance
            offset (one value, or one per component of its last axis), in the units of
            the key ([m] or [rad]); see the module docstring.
        offset_tolerance: Absolute tolerance of the offset check (units of the offset).
    """

    enabled: bool = True
    velocity_limit_scale: Annotated[float, Range(0.0, 1.0, lo_open=True)] = 1.0
    position_margin: Annotated[float, NonNegative] = 0.0
    on_exception: Literal["hold", "raise"] = "hold"
    latch_after: Annotated[float, NonNegative] = 0.2
    offset_limits: dict[str, tuple[Annotated[float, NonNegative], ...]] = field(
        default_factory=lambda: dict(DEFAULT_OFFSET_LIMITS)
    )
    offset_tolerance: Annotated[float, NonNegative] = 1e-9

    def _validate(self, path: str) -> None:
        for key, limits in self.offset_limits.items():
            if not key:
                raise ConfigError(f"{path}.offset_limits" if path else "offset_limits", "empty key")
            if len(limits) == 0:
                sub = f"{path}.offset_limits.{key}" if path else f"offset_limits.{key}"
                raise ConfigError(sub, "expected at least one limit")


@dataclass(frozen=True)
class SafeCommand:
    """What the safety layer lets through on one tick.

    Attributes:
        command: The command sent to the robot (``q`` within the limits; ``info`` is the
            controller's, empty on ticks where the controller gave none).
        raw: (n_joints,) [rad] the controller's own command (NaN when it gave none).
        events: (len(FAULT_KINDS),) 0/1 per event kind on this tick (read-only view).
        safe_mode: Whether the safe mode is active on this tick.
    """

    command: Command
    raw: np.ndarray
    events: np.ndarray
    safe_mode: bool


class SafetyLayer:
    """Filters every controller command (see the module docstring).

    Args:
        robot: The robot (``q_min``, ``q_max``, ``v_max`` [rad, rad/s], ``joint_names``).
        dt: [s] control period.
        config: Settings.
        q_init: (n_joints,) [rad] joint positions at the start (the first "previous
            command", and the safe posture if the controller fails before commanding).
        name: Controller name, for messages.
        path: Dotted path of ``config`` in the task file, for messages.

    Raises:
        ConfigError: ``position_margin`` leaves no room inside a joint range.
    """

    def __init__(
        self,
        robot: Any,
        dt: float,
        config: SafetyConfig | None = None,
        q_init: np.ndarray | None = None,
        name: str = "controller",
        path: str = "safety",
    ) -> None:
        cfg = config if config is not None else SafetyConfig()
        self.config = cfg
        self.name = name
        self.path = path
        self.joint_names = tuple(robot.joint_names)
        n = len(self.joint_names)
        self.n = n
        margin = cfg.position_margin
        self.q_low = np.asarray(robot.q_min, dtype=float) + margin
        self.q_high = np.asarray(robot.q_max, dtype=float) - margin
        if (self.q_low > self.q_high).any():
            j = int(np.argmax(self.q_low > self.q_high))
            raise ConfigError(
                f"{path}.position_margin",
                f"{margin:g} rad leaves no room in the range of {self.joint_names[j]} "
                f"[{robot.q_min[j]:g}, {robot.q_max[j]:g}] rad",
            )
        self.step_max = cfg.velocity_limit_scale * np.asarray(robot.v_max, dtype=float) * dt
        q0 = np.zeros(n) if q_init is None else np.array(q_init, dtype=float)
        if q0.shape != (n,) or not np.isfinite(q0).all():
            raise ControlError(f"safety layer: q_init must be a finite ({n},) array")
        self._q_init = q0
        self._prev = q0.copy()
        self._events = np.zeros(len(FAULT_KINDS))
        self._nan_q = np.full(n, np.nan)
        self._tmp = np.zeros(n)
        self._mask = np.zeros(n, dtype=bool)
        self._pos_mask = np.zeros(n, dtype=bool)
        self._limits: dict[str, np.ndarray] = {
            k: np.asarray(v, dtype=float) for k, v in cfg.offset_limits.items()
        }
        self._key_limit: dict[str, np.ndarray | None] = {}
        # Command.info keys (in order) -> the (key, limit) pairs to check among them.
        self._checked: dict[tuple[str, ...], list[tuple[str, np.ndarray]]] = {}
        self.counts = dict.fromkeys(FAULT_KINDS, 0)
        self.first_time: dict[str, float] = {}
        self.clamped_joints: dict[str, int] = {}
        self.offset_keys: dict[str, int] = {}
        self.safe_mode = False
        self.safe_mode_ticks = 0
        self.safe_mode_time: float | None = None
        self.safe_mode_reason: str | None = None
        self._failed = False  # the controller must not be called again (latched)
        self._failing_since: float | None = None  # start of the current failure streak
        self.latch_time: float | None = None
        self.metrics_error: str | None = None

    # ------------------------------------------------------------------ reporting
    def metrics(self) -> dict[str, Any]:
        """``{"faults": counts by kind, "safety": details}`` for ``metrics.json``."""
        return {
            "faults": dict(self.counts),
            "safety": {
                "enabled": self.config.enabled,
                "safe_mode": self.safe_mode_time is not None,
                "safe_mode_time_s": self.safe_mode_time,
                "safe_mode_reason": self.safe_mode_reason,
                "safe_mode_ticks": self.safe_mode_ticks,
                "latched_time_s": self.latch_time,
                "first_event_time_s": dict(self.first_time),
                "clamped_joints": dict(sorted(self.clamped_joints.items())),
                "offset_keys": dict(sorted(self.offset_keys.items())),
                "metrics_error": self.metrics_error,
            },
        }

    def _event(self, kind: int, t: float) -> None:
        name = FAULT_KINDS[kind]
        self._events[kind] = 1.0
        self.counts[name] += 1
        self.first_time.setdefault(name, float(t))

    def _enter_safe_mode(self, t: float, reason: str) -> None:
        if self.safe_mode_time is None:
            self.safe_mode_time = float(t)
            text = " ".join(reason.split())  # one line (numpy reprs span several)
            self.safe_mode_reason = text if len(text) <= 300 else text[:297] + "..."
        self.safe_mode = True
        if self._failing_since is None:
            self._failing_since = float(t)
        if float(t) - self._failing_since >= self.config.latch_after - 1e-9:
            self._failed = True
            if self.latch_time is None:
                self.latch_time = float(t)

    @property
    def failed(self) -> bool:
        """Whether the safe mode latched (the controller is no longer called)."""
        return self._failed

    # ------------------------------------------------------------------ controller calls
    def controller_metrics(self, controller: Controller) -> dict[str, Any]:
        """``controller.metrics()``; an exception there is reported, not raised (hold)."""
        try:
            return dict(controller.metrics())
        except Exception as exc:
            if not self.config.enabled or self.config.on_exception == "raise":
                raise
            self.metrics_error = f"metrics raised {type(exc).__name__}: {exc}"
            return {}

    def reset(self, controller: Controller, obs: Observation) -> None:
        """Call ``controller.reset(obs)``; an exception enters the safe mode (or raises)."""
        try:
            controller.reset(obs)
        except Exception as exc:
            if not self.config.enabled or self.config.on_exception == "raise":
                raise
            self._events[:] = 0.0
            self._event(_EXC, obs.t)
            self._enter_safe_mode(obs.t, f"reset raised {type(exc).__name__}: {exc}")
            self._failed = True  # a controller that failed to reset is never stepped
            self.latch_time = float(obs.t)

    def step(self, controller: Controller, obs: Observation) -> SafeCommand:
        """Ask the controller for its command and make it safe.

        Raises:
            ControlError: Not a :class:`Command` of shape ``(n_joints,)``; or a non-finite
                command with ``on_exception: raise`` or the layer disabled.
            Exception: The controller's own, with ``on_exception: raise`` or disabled.
        """
        events = self._events
        events[:] = 0.0
        t = obs.t
        cfg = self.config
        hold = cfg.enabled and cfg.on_exception == "hold"
        raw = self._nan_q
        info: Mapping[str, Any] = {}
        q: np.ndarray | None = None
        code = -1  # the compiled limits' result (-1: not run, or a non-finite command)
        if not self._failed:
            try:
                command = controller.step(obs)
            except Exception as exc:
                if not hold:
                    raise
                self._event(_EXC, t)
                self._enter_safe_mode(t, f"step raised {type(exc).__name__}: {exc}")
                command = None
            if command is not None:
                raw = self._check_shape(command, t)
                if _limit_kernel is not None:  # compiled: finiteness test and limits at once
                    limited = np.empty(self.n)
                    code = _limit_kernel(
                        raw,
                        self.q_low,
                        self.q_high,
                        self._prev,
                        self.step_max,
                        cfg.enabled,
                        limited,
                        self._pos_mask,
                        self._mask,
                    )
                    finite = code >= 0
                else:
                    finite = all_true(np.isfinite(raw))
                if finite:
                    q = raw
                    info = command.info
                    self.safe_mode = False
                    self._failing_since = None
                else:
                    self._event(_NAN, t)
                    if not hold:
                        bad = [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(raw))]
                        raise ControlError(
                            f"controller {self.name!r} returned a non-finite command at "
                            f"t={t:.4f} s for {bad}"
                        )
                    self._enter_safe_mode(t, f"non-finite command for joints {self._bad(raw)}")
        if q is None:  # safe mode: hold the last safe command
            self.safe_mode = True
            self.safe_mode_ticks += 1
            out = self._prev.copy()
        elif code >= 0:  # limited by the kernel: count its events like _limit does
            out = limited
            if code & 1:
                self._event(_POS, t)
                self._count_joints(self._pos_mask)
            if code & 2:
                self._event(_VEL, t)
                self._count_joints(self._mask)
            if info:
                self._check_offsets(controller, info, t)
        else:
            out = self._limit(q, t)
            if info:
                self._check_offsets(controller, info, t)
        self._prev[:] = out
        return SafeCommand(Command(q=out, info=info), raw, events, self.safe_mode)

    # ------------------------------------------------------------------ checks
    def _bad(self, q: np.ndarray) -> list[str]:
        return [self.joint_names[i] for i in np.flatnonzero(~np.isfinite(q))]

    def _check_shape(self, command: Any, t: float) -> np.ndarray:
        if not isinstance(command, Command):
            raise ControlError(
                f"controller {self.name!r} returned {type(command).__name__}, not Command"
            )
        try:
            q = np.asarray(command.q, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ControlError(
                f"controller {self.name!r} returned a command that is not an array of "
                f"numbers at t={t:.4f} s: {exc}"
            ) from None
        if q.shape != (self.n,):
            raise ControlError(
                f"controller {self.name!r} returned a command of shape {q.shape} at "
                f"t={t:.4f} s; expected ({self.n},)"
            )
        return q

    def _limit(self, q: np.ndarray, t: float) -> np.ndarray:
        """Position then velocity limits; counts and (if enabled) clamps."""
        enabled = self.config.enabled
        out = np.minimum(np.maximum(q, self.q_low), self.q_high)
        mask = self._mask
        np.not_equal(out, q, out=mask)
        if any_true(mask):
            self._event(_POS, t)
            self._count_joints(mask)
        if not enabled:  # monitor only: what is sent is the raw command
            out = np.array(q, dtype=float)
        delta = self._tmp
        np.subtract(out, self._prev, out=delta)
        np.greater(np.abs(delta), self.step_max, out=mask)
        if any_true(mask):
            self._event(_VEL, t)
            self._count_joints(mask)
            if enabled:
                np.clip(delta, -self.step_max, self.step_max, out=delta)
                np.add(self._prev, delta, out=out)
        return out

    def _count_joints(self, mask: np.ndarray) -> None:
        for i in np.flatnonzero(mask):
            name = self.joint_names[i]
            self.clamped_joints[name] = self.clamped_joints.get(name, 0) + 1

    def _limit_for(self, controller: Controller, key: str) -> np.ndarray | None:
        if key in self._key_limit:
            return self._key_limit[key]
        limits = dict(self._limits)
        own = getattr(controller, "compliance_limits", None)
        if callable(own):
            limits.update({k: np.asarray(v, dtype=float) for k, v in own().items()})
        found = limits.get(key)
        if found is None:
            for name, lim in limits.items():
                if key.endswith("/" + name):
                    found = lim
                    break
        self._key_limit[key] = found
        return found

    def _check_offsets(self, controller: Controller, info: Mapping[str, Any], t: float) -> None:
        keys = tuple(info)
        checked = self._checked.get(keys)
        if checked is None:
            if len(self._checked) >= 64:  # info keys that keep changing: bound the cache
                self._checked.clear()
            checked = []
            tol = self.config.offset_tolerance
            for key in keys:
                lim = self._limit_for(controller, key)
                if lim is not None:
                    checked.append((key, lim + tol))
            self._checked[keys] = checked
        for key, bound in checked:
            x = np.asarray(info[key], dtype=float)
            try:
                inside = np.abs(x) <= bound  # False for NaN
            except ValueError:
                raise ConfigError(
                    f"{self.path}.offset_limits",
                    f"{bound.size} limit(s) do not fit Command.info[{key!r}] of shape {x.shape}",
                ) from None
            if not all_true(inside):
                if self._events[_OFF] == 0.0:
                    self._event(_OFF, t)
                self.offset_keys[key] = self.offset_keys.get(key, 0) + 1
