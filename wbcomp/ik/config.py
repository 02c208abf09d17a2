"""Configuration of the whole-body IK: task priorities, weights, tolerances, limits.

Every gain and weight of :class:`~wbcomp.ik.solver.WholeBodyIK` lives here, so a task file
can tune the IK without touching code. Example (YAML)::

    ik:
      soles: {priority: hard}
      com: {priority: soft, weight: 1000.0}
      torso: {priority: soft, weight: 10.0}
      arms: {priority: soft, weight: 1.0}
      posture_weight: 1.0e-3
      on_failure: hold

Weights are the factors of the squared residuals in the QP cost (PlaCo convention:
``weight * ||A dq - b||^2``); they only matter relative to each other. A ``hard`` task is an
equality constraint of the QP; it is also checked after every solve against its residual
tolerance (see :class:`TaskConfig`).

Both dataclasses are :class:`~wbcomp.config.ConfigBase`: the shared validator
checks every field against its annotation in ``from_dict`` and when built directly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Annotated, ClassVar, Literal

from ..config import ConfigBase, NonNegative, Positive, Range, validate

Priority = Literal["hard", "soft"]
OnFailure = Literal["raise", "hold", "best_effort"]


@dataclass(frozen=True)
class TaskConfig(ConfigBase):
    """Priority, weight and residual check of one IK task.

    Attributes:
        priority: ``"hard"`` (QP equality constraint) or ``"soft"`` (weighted cost).
        weight: Cost weight of a soft task [1 / task unit²]; ignored for hard tasks.
        orientation_weight: Weight of the orientation part of a pose task (soles) [1/rad²];
            ``None`` uses ``weight``. Ignored by non-pose tasks.
        max_residual: Largest residual accepted after a solve, in the task's unit ([m] for
            positions and the CoM, [rad] for orientations and joints). ``None``: hard tasks
            use :attr:`IKConfig.position_tolerance` / :attr:`IKConfig.orientation_tolerance`,
            soft tasks are not checked.
    """

    priority: Priority = "soft"
    weight: Annotated[float, Positive] = 1.0
    orientation_weight: Annotated[float, Positive] | None = None
    max_residual: Annotated[float, Positive] | None = None

    def __post_init__(self) -> None:
        validate(self)

    @property
    def hard(self) -> bool:
        """True for a hard (equality-constrained) task."""
        return self.priority == "hard"


@dataclass(frozen=True)
class IKConfig(ConfigBase):
    """Configuration of :class:`~wbcomp.ik.solver.WholeBodyIK`.

    Attributes:
        soles: Pose tasks of both soles (``T_world_lsole``, ``T_world_rsole``).
        com: Centre-of-mass position task (``com_world``).
        torso: Torso/waist orientation task (``R_world_torso``).
        arms: Arm joint targets (``q_arms``) [rad].
        posture_weight: Weight of the posture regularisation pulling every joint towards the
            reference posture (``robot.q_stand`` unless changed) [1/rad²]; 0 disables it.
        joint_weights: Joint name -> weight [1/rad²] of an extra soft task holding that joint
            at its reference posture (e.g. the waist joints while walking, so that the
            redundant waist does not let the pelvis tilt); joints not listed: none.
        damping: Weight of PlaCo's step regularisation ``||dq||²`` that keeps the QP strictly
            convex [1/rad²].
        position_tolerance: Residual bound for hard position/CoM tasks [m].
        orientation_tolerance: Residual bound for hard orientation tasks [rad].
        joint_tolerance: Residual bound for hard joint tasks (arms) [rad].
        on_failure: ``"raise"``: a QP failure or a missed hard target raises
            :class:`~wbcomp.exceptions.IKError`; ``"hold"``: the last valid command is returned
            and the solver's ``ok`` flag is False; ``"best_effort"``: a solved step that only
            misses a checked residual is kept (``ok`` False), so a target that jumped
            further than one velocity-limited step is reached over the next ticks instead
            of holding the robot still forever; a QP made infeasible by the velocity limits
            is solved once more without them (the runner's safety layer still clamps the
            joint velocities, so the IK's state may then run ahead of the command) and
            ``ok`` comes from the residual checks; only a QP that fails without the
            velocity limits, or a non-finite result, holds the last valid command.
        joint_limits: Enforce the robot's joint position limits ``q_min <= q <= q_max``.
        velocity_limits: Enforce ``|dq| <= v_max * dt`` on each tick.
        dt: Control period used by the velocity limits [s].
        max_iterations: Iteration cap of the convergence mode (``solve(..., converge=True)``).
        convergence_tolerance: The convergence mode stops once the joint step norm falls below
            this [rad].
    """

    soles: TaskConfig = field(default_factory=lambda: TaskConfig(priority="hard"))
    com: TaskConfig = field(default_factory=lambda: TaskConfig(priority="soft", weight=1000.0))
    torso: TaskConfig = field(default_factory=lambda: TaskConfig(priority="soft", weight=10.0))
    arms: TaskConfig = field(default_factory=lambda: TaskConfig(priority="soft", weight=1.0))
    posture_weight: Annotated[float, NonNegative] = 1e-3
    joint_weights: dict[str, Annotated[float, Positive]] = field(default_factory=dict)
    damping: Annotated[float, NonNegative] = 1e-6
    position_tolerance: Annotated[float, Positive] = 1e-3
    orientation_tolerance: Annotated[float, Positive] = 1e-2
    joint_tolerance: Annotated[float, Positive] = 1e-2
    on_failure: OnFailure = "raise"
    joint_limits: bool = True
    velocity_limits: bool = True
    dt: Annotated[float, Positive] = 0.004
    max_iterations: Annotated[int, Range(1)] = 200
    convergence_tolerance: Annotated[float, Positive] = 1e-10

    def __post_init__(self) -> None:
        validate(self)

    default_path: ClassVar[str] = "ik"
