"""Excitation experiments: record (t, p, f) of one compliance axis on a plant.

The robot hangs in a stiff fixture (a :class:`~wbcomp.sim.actions.Hoist` on the pelvis
with lateral and angular hold) with its soles just above the ground. One foot is pressed
down onto the ground (the other is lifted clear) and a chirp or steps of the commanded
sole position are added to that posture:

- ``z``: the sole height [m], force ``f_z`` [N] of the ankle F/T sensor;
- ``roll`` / ``pitch``: the sole's rotation about its x / y axis [rad], torque
  ``τ_x`` / ``τ_y`` [N·m] of the F/T sensor;
- ``arm``: the shoulder-pitch joint [rad] of the held robot, its arm reaching forward
  and its hand pressed on a box top, torque ``τ = Jᵀ F`` [N·m] (Eq. (30)) of the hand's
  contact force.

The sole's offsets become leg joint offsets through the leg Jacobian at the standing
posture (6x6, sole frame origin, world axes; the body is held, so the base does not
move). The loop is plain: ``reset``, then one ``step`` per control period, reading the
:class:`~wbcomp.interfaces.Observation`. It runs on any
:class:`~wbcomp.interfaces.Backend` built by ``make_backend(robot, sim_config, terrain,
actions, sensors, seed)``; by default the plant ``sim.backend`` names (the built-in
:class:`~wbcomp.sim.ContactSimulator` or :class:`~wbcomp.sim.mujoco.MujocoBackend`).

The recorded ``p`` is the *commanded* offset, so the identified model holds everything
between the command and the force: servo, structure, sole or glove contact, and the
fixture in series (keep the fixture much stiffer than the contact). On a plant with
torque-driven servos (MuJoCo) that includes the servos' stiffness (``I_j ω²``, softer than
the sole), and the servos with the leg's inertia ring near 20 Hz, a mode Eq. (5) lacks:
there, excite below it and end the chirp smoothly (``f_end=10``, ``taper=0.5``,
``lead=0.2``; docs/method.md, identified contact models).

The hand has no F/T sensor and the :class:`Observation` carries no joint torque: the
``arm`` axis reads the hand's contact force from the plant's ground truth (on a robot:
a wrist F/T sensor or the joint's motor current).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np
import pinocchio as pin

from ..config import ConfigBase, NonNegative, Positive
from ..control.identification import Record
from ..exceptions import ConfigError
from ..interfaces import Backend, Observation
from ..sim.actions import HoistConfig
from ..sim.sensors import SensorsConfig
from ..sim.simulator import SimConfig
from ..sim.terrain import BoxConfig, TerrainConfig
from .backend import build_backend
from .task import InitialState, initial_state

__all__ = [
    "AXES",
    "BackendFactory",
    "ExcitationConfig",
    "excitation_offset",
    "run_excitation",
]

#: The axes an experiment can excite.
AXES = ("z", "roll", "pitch", "arm")
#: Default amplitude per axis [m] or [rad]: small enough that no sole point lifts off
#: under the default preload (0.5 mm press: corners at ±0.08 m / ±0.135 m).
DEFAULT_AMPLITUDE = {"z": 2.5e-4, "roll": 3e-3, "pitch": 2e-3, "arm": 3e-4}
#: Default press below the touch height per axis [m]; the arm's amplitude keeps the hand
#: pressed (about 0.6 m of lever) and its torque below the shoulder's 40 N·m limit.
DEFAULT_PRELOAD = {"z": 5e-4, "roll": 5e-4, "pitch": 5e-4, "arm": 5e-4}

#: ``make_backend(robot, sim_config, terrain, actions, sensors, seed) -> Backend``.
BackendFactory = Callable[..., Backend]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
#: Component of the sole's [Δx; Δθ] (world axes) each ankle axis excites.
_SOLE_COMPONENT = {"z": 2, "roll": 3, "pitch": 4}
#: [rad] shoulder pitch of the ``arm`` experiment: the arm reaches forward (the
#: protective posture's shoulder angle), so the shoulder pitch moves the hand vertically.
ARM_SHOULDER_PITCH = -1.3729


def _fixture() -> HoistConfig:
    """A stiff hoist on the torso: holds position and orientation like a test rig."""
    return HoistConfig(
        name="fixture",
        frame="pelvis",
        stiffness=1.0e8,
        damping=2.0e4,
        lateral_stiffness=1.0e8,
        lateral_damping=2.0e4,
        angular_stiffness=2.0e5,
        angular_damping=1.0e3,
        rope=False,
    )


@dataclass(frozen=True)
class ExcitationConfig(ConfigBase):
    """One excitation experiment.

    Attributes:
        axis: ``z``, ``roll``, ``pitch`` (ankle, Fig. 4) or ``arm`` (shoulder pitch, Fig. 5).
        side: ``left`` or ``right`` foot or hand.
        signal: ``chirp`` (logarithmic sweep ``f_start`` → ``f_end``) or ``steps``
            (a square wave of period ``1 / f_start``).
        amplitude: [m] or [rad] of the signal (``None``: :data:`DEFAULT_AMPLITUDE`).
        f_start: [Hz] first frequency of the sweep (and the steps' frequency).
        f_end: [Hz] last frequency of the sweep.
        duration: [s] of the excitation.
        settle: [s] before the excitation: the press is ramped in over the first half
            and held over the second.
        tail: [s] held after the excitation.
        taper: [s] raised-cosine fade-out at the end of a chirp, so that it ends at rest
            instead of on a step (0: none). The step excites the modes Eq. (5) lacks (on
            MuJoCo, the torque servos and the leg's inertia ring at about 20 Hz).
        lead: [s] of the held press recorded before the excitation (``None``: from the
            end of the press ramp, ``settle / 2``). On a plant with compliant servos the
            ramp's end rings: record from later.
        clearance: [m] soles (or the hand) above the ground at reset.
        preload: [m] press below the touch height, the contact's preload (``None``:
            :data:`DEFAULT_PRELOAD`).
        lift: [m] the other foot is lifted clear of the ground.
        fixture: The hoist holding the torso.
        sim: Plant settings (control period, servos, contact).
        sensors: Sensor faults of the plant (noise, bias, delay; default: perfect).
        seed: Seed of the plant's sensor noise.
    """

    axis: Literal["z", "roll", "pitch", "arm"] = "z"
    side: Literal["left", "right"] = "left"
    signal: Literal["chirp", "steps"] = "chirp"
    amplitude: Annotated[float, Positive] | None = None
    f_start: Annotated[float, Positive] = 0.2
    f_end: Annotated[float, Positive] = 20.0
    duration: Annotated[float, Positive] = 8.0
    settle: Annotated[float, Positive] = 1.0
    tail: Annotated[float, NonNegative] = 0.5
    taper: Annotated[float, NonNegative] = 0.0
    lead: Annotated[float, Positive] | None = None
    clearance: Annotated[float, NonNegative] = 1.0e-3
    preload: Annotated[float, NonNegative] | None = None
    lift: Annotated[float, NonNegative] = 0.03
    fixture: HoistConfig = field(default_factory=_fixture)
    sim: SimConfig = field(default_factory=SimConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    seed: int = 0

    def _validate(self, path: str) -> None:
        if self.f_end <= self.f_start:
            raise ConfigError(f"{path}.f_end" if path else "f_end", "must exceed f_start")
        if self.lead is not None and self.lead > 0.5 * self.settle:
            raise ConfigError(f"{path}.lead" if path else "lead", "must not exceed settle / 2")
        if self.taper > self.duration:
            raise ConfigError(f"{path}.taper" if path else "taper", "must not exceed duration")

    @property
    def signal_amplitude(self) -> float:
        """The amplitude [m] or [rad] actually used."""
        return self.amplitude if self.amplitude is not None else DEFAULT_AMPLITUDE[self.axis]

    @property
    def press_depth(self) -> float:
        """Commanded travel [m] from the reset posture to the pressed one (clearance + preload)."""
        preload = self.preload if self.preload is not None else DEFAULT_PRELOAD[self.axis]
        return self.clearance + preload


def excitation_offset(cfg: ExcitationConfig, t: float) -> float:
    """The excitation signal at time ``t`` [s] (0 outside the excitation window).

    Returns:
        The offset [m] or [rad] added to the pressed posture.
    """
    s = t - cfg.settle
    if s < 0.0 or s > cfg.duration:
        return 0.0
    a = cfg.signal_amplitude
    if cfg.signal == "steps":
        return a if math.floor(2.0 * s * cfg.f_start) % 2 == 0 else -a
    rate = math.log(cfg.f_end / cfg.f_start) / cfg.duration
    phase = 2.0 * math.pi * cfg.f_start * math.expm1(rate * s) / rate
    left = cfg.duration - s
    if left < cfg.taper:
        a *= 0.5 - 0.5 * math.cos(math.pi * left / cfg.taper)
    return a * math.sin(phase)


def _press(cfg: ExcitationConfig, t: float) -> float:
    """Fraction of the press (and of the lift) reached at ``t``: a smooth ramp to 1."""
    x = min(max(t / (0.5 * cfg.settle), 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


def _sole_frame(robot: Any, side: str) -> str:
    return str(robot.frames.l_sole if side == "left" else robot.frames.r_sole)


def _lowest_point(robot: Any, q: np.ndarray, bodies: tuple[str, ...]) -> float:
    """Lowest world height [m] of the contact points of ``bodies`` at ``q``."""
    data = robot.fk(q)
    low = math.inf
    for body in robot.contact_bodies:
        if body.name in bodies:
            oMf = data.oMf[robot.frame_id(body.frame)]
            pts = np.asarray(body.points) @ oMf.rotation.T + oMf.translation
            low = min(low, float(pts[:, 2].min()))
    return low


def _initial_q(robot: Any, cfg: ExcitationConfig) -> np.ndarray:
    """Reset posture: standing, soles ``clearance`` above the ground.

    For ``arm`` the soles hang ``lift`` higher and the shoulder of ``side`` is pitched
    forward (:data:`ARM_SHOULDER_PITCH`): the hand is in front of the body, where the
    shoulder pitch moves it vertically.
    """
    if cfg.axis != "arm":
        q, _ = initial_state(robot, InitialState(base_offset=(0.0, 0.0, cfg.clearance)))
        return q
    joint = robot.arm_joints[cfg.side][0]
    initial = InitialState(
        base_offset=(0.0, 0.0, cfg.clearance + cfg.lift), joints={joint: ARM_SHOULDER_PITCH}
    )
    q, _ = initial_state(robot, initial)
    return q


def _terrain(robot: Any, cfg: ExcitationConfig, q0: np.ndarray) -> TerrainConfig:
    """Flat ground; for ``arm`` also a box whose top is ``clearance`` below the hand."""
    if cfg.axis != "arm":
        return TerrainConfig()
    hand = "l_hand" if cfg.side == "left" else "r_hand"
    top = _lowest_point(robot, q0, (hand,)) - cfg.clearance
    xy = robot.frame_position(q0, robot.frames.hand(cfg.side))[:2]
    box = BoxConfig(center=(float(xy[0]), float(xy[1])), size=(0.2, 0.2), height=top)
    return TerrainConfig(boxes=(box,))


def _leg(robot: Any, side: str) -> np.ndarray:
    """Actuated-joint indices of the 6 leg joints of ``side`` (hip yaw … ankle roll)."""
    joint = robot.model.frames[robot.frame_id(_sole_frame(robot, side))].parentJoint
    chain = [j for j in robot.model.supports[joint] if j > 1]  # without universe, base
    return np.array([robot.model.joints[j].idx_v - 6 for j in chain])


def _sole_to_legs(robot: Any, q: np.ndarray, side: str) -> tuple[np.ndarray, np.ndarray]:
    """Leg joints of ``side`` and the inverse of their 6x6 sole Jacobian at ``q``.

    ``Δq_leg = J⁻¹ [Δx; Δθ]`` moves the sole frame origin by ``Δx`` [m] and rotates it by
    ``Δθ`` [rad] (world axes) relative to the held body, to first order.
    """
    idx = _leg(robot, side)
    J = robot.frame_jacobian(q, _sole_frame(robot, side), _LWA)[:, 6 + idx]
    return idx, np.linalg.inv(J)


class _Drive:
    """Commanded joint positions and the axis' commanded ``p`` for a press and a signal."""

    def __init__(self, robot: Any, q0: np.ndarray, cfg: ExcitationConfig) -> None:
        self.cfg = cfg
        self.q0 = np.array(q0[7:], dtype=float)
        other = "right" if cfg.side == "left" else "left"
        if cfg.axis == "arm":
            self.arm = robot.joint_q_index(robot.arm_joints[cfg.side][0]) - 7
            jz = float(robot.arm_jacobian(q0, cfg.side)[2, 0])  # d z_hand / d q_shoulder
            self.press_angle = -cfg.press_depth / jz
        else:
            self.leg, self.leg_inv = _sole_to_legs(robot, q0, cfg.side)
            self.other, self.other_inv = _sole_to_legs(robot, q0, other)

    def __call__(self, press: float, signal: float) -> tuple[np.ndarray, float]:
        """``(q_cmd (n_joints,) [rad], p)`` for a press fraction and a signal value."""
        cfg, q = self.cfg, self.q0.copy()
        if cfg.axis == "arm":
            p = press * self.press_angle + signal
            q[self.arm] += p
            return q, p
        dx = np.zeros(6)
        dx[2] = -press * cfg.press_depth
        dx[_SOLE_COMPONENT[cfg.axis]] += signal
        q[self.leg] += self.leg_inv @ dx
        lift = np.zeros(6)
        lift[2] = press * cfg.lift
        q[self.other] += self.other_inv @ lift
        return q, float(dx[_SOLE_COMPONENT[cfg.axis]])


def _measure(robot: Any, cfg: ExcitationConfig, obs: Observation, backend: Backend) -> float:
    """The axis' measured force [N] or torque [N·m] (environment on the robot)."""
    if cfg.axis == "arm":
        gt = backend.ground_truth()
        force = np.asarray(gt.contact_forces["l_hand" if cfg.side == "left" else "r_hand"])
        return float(robot.arm_joint_torques(gt.q, cfg.side, force)[0])  # Eq. (30)
    wrench = obs.ft["l_ft" if cfg.side == "left" else "r_ft"]
    return float(
        {"z": wrench.force[2], "roll": wrench.torque[0], "pitch": wrench.torque[1]}[cfg.axis]
    )


def run_excitation(
    robot: Any, cfg: ExcitationConfig, make_backend: BackendFactory | None = None
) -> Record:
    """Run one excitation experiment and return its (t, p, f) record.

    Args:
        robot: The robot (``wbcomp.Robot``).
        cfg: The experiment.
        make_backend: Builds the plant, ``make_backend(robot, sim_config, terrain,
            actions, sensors, seed)`` (default: the plant ``cfg.sim.backend`` names,
            :class:`~wbcomp.sim.ContactSimulator` or
            :class:`~wbcomp.sim.mujoco.MujocoBackend`).

    Returns:
        The record from ``lead`` before the excitation to the end: ``t`` [s],
        commanded ``p`` [m] or [rad], measured ``f`` [N] or [N·m].
    """
    build = make_backend if make_backend is not None else build_backend
    q0 = _initial_q(robot, cfg)
    drive = _Drive(robot, q0, cfg)
    terrain = _terrain(robot, cfg, q0)
    backend = build(robot, cfg.sim, terrain, [cfg.fixture], cfg.sensors, cfg.seed)
    obs = backend.reset(q0)
    n_steps = round((cfg.settle + cfg.duration + cfg.tail) / backend.dt)
    lead = cfg.lead if cfg.lead is not None else 0.5 * cfg.settle
    start = math.ceil((cfg.settle - lead) / backend.dt)
    t, p, f = np.zeros(n_steps), np.zeros(n_steps), np.zeros(n_steps)
    for k in range(n_steps):
        t_next = obs.t + backend.dt  # the command is reached at the end of the period
        q_cmd, p[k] = drive(_press(cfg, t_next), excitation_offset(cfg, t_next))
        obs = backend.step(q_cmd)
        t[k], f[k] = obs.t, _measure(robot, cfg, obs, backend)
    return Record(t[start:], p[start:], f[start:])
