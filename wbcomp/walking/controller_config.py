"""Configuration of the ``walking`` controller (the ``controller.config`` of a task)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Annotated, Any, ClassVar, Literal

from ..config import ConfigBase, NonNegative, from_dict
from ..exceptions import ConfigError
from ..ik import IKConfig
from .ankle import AnkleComplianceConfig
from .com_height import CoMHeightConfig
from .config import PostureConfig, StabilizerConfig, WalkingConfig
from .conformation import SoleConformationConfig
from .dynamics_filter import DynamicsFilterConfig
from .estimator import EstimatorConfig
from .landing import LandingConfig
from .leveling import LevelingConfig
from .metrics import WalkingMetricsConfig
from .paper_preset import PAPER_PRESETS, apply_paper_preset
from .step_adjustment import StepAdjustmentConfig
from .step_timing import StepTimingConfig
from .swing_ankle import SwingAnkleReliefConfig

__all__ = ["WalkingControllerConfig"]

Mode = Literal["walk", "stand"]
Preset = Literal["wbcomp", "paper", "paper_table_i", "paper_mujoco"]


#: Sections switched by a YAML ``on``/``off`` (their ``enabled`` field).
_SWITCHED = (
    "stabilizer",
    "posture",
    "ankle_compliance",
    "landing",
    "com_height",
    "leveling",
    "conformation",
    "swing_ankle",
    "step_adjustment",
    "step_timing",
    "dynamics_filter",
)


@dataclass(frozen=True)
class WalkingControllerConfig(ConfigBase):
    """Configuration of :class:`WalkingController` (the ``controller.config`` of a task).

    Every optional stage has an ``enabled`` field; in YAML, ``stage: on`` / ``stage: off``
    is short for ``stage: {enabled: true/false}``.

    Attributes:
        preset: ``"wbcomp"`` (default: every stage as configured below) or a preset of the
            printed laws alone (:mod:`~wbcomp.walking.paper_preset`): ``"paper"`` (design
            models identified on the built-in plant), ``"paper_mujoco"`` (identified on
            the MuJoCo plant) or ``"paper_table_i"`` (Table I's weights on the public BHR
            code base's torque model and wbcomp's z estimate).
            The preset is applied first; the other keys of the mapping change it.
        mode: ``"walk"`` (the plan of ``walking``) or ``"stand"`` (a plan of 0 steps: stand
            on the initial feet, e.g. for ``stand_on_obstacle``).
        start_time: [s] delay between the reset and the pattern's time 0.
        torque_reference: Point the ankle torques (measured and desired) are taken about:
            ``"sole"``, the sole centre on the ground, which is the centre of the Eq. (21)
            roll/pitch offsets (a change of f_z alone then leaves the torques unchanged), or
            ``"sensor"``, the F/T sensor (0.02 m behind and inside, 0.03 m above it).
        walking: Pattern generator (Eqs. (22)-(26)).
        stabilizer: CoM stabilizer gains design and limits (Eqs. (27)-(29)).
        posture: Posture feedback gains (Δτ^d) and the Eq. (19) threshold.
        ankle_compliance: Ankle compliance axes (Eqs. (18)-(21)).
        estimator: State estimation thresholds.
        landing: Early-contact handling of the swing foot (:class:`~wbcomp.walking.landing.
            LandingAdapter`): a swing foot that touches unknown terrain early is held at
            the height it touched.
        com_height: CoM height over unknown terrain (:mod:`~wbcomp.walking.com_height`;
            not in the paper, on by default): the CoM reference is raised by the height at
            which the loaded feet landed.
        leveling: Swing-foot leveling by the measured torso tilt
            (:class:`~wbcomp.walking.leveling.SoleLeveler`; not in the paper, on by default):
            the swing sole's orientation and, by ``position_gain``, its position about
            the standing sole.
        conformation: Sole conformation (:mod:`~wbcomp.walking.conformation`; not in the
            paper): a loaded sole the compliance turns beyond a fraction of its clamp is
            followed by the IK's sole target up to its real orientation, so that the body
            does not turn with a sole resting on an edge.
        swing_ankle: Swing ankle relief (:mod:`~wbcomp.walking.swing_ankle`; not in the
            paper, on by default): a swinging sole whose ankle pitch nears its joint limit
            is pitched (toes down) by what the ankle lacks, so that the IK does not turn
            the hips and the waist to hold it level.
        step_adjustment: DCM step adjustment of the swing foot's landing
            (:mod:`~wbcomp.walking.step_adjustment`; not in the paper, off by default).
        step_timing: DCM step timing (:mod:`~wbcomp.walking.step_timing`; not in the paper,
            off by default): a single support whose DCM runs ahead of the reference ends
            early, the pattern's clock advanced by the DCM's lead.
        dynamics_filter: Multi-body correction of the CoM reference
            (:mod:`~wbcomp.walking.dynamics_filter`).
        ik: Whole-body IK weights and limits (default ``on_failure: best_effort``).
        metrics: Thresholds of the controller metrics.
        log: Fill ``Command.info`` every tick.
    """

    preset: Preset = "wbcomp"
    mode: Mode = "walk"
    start_time: Annotated[float, NonNegative] = 0.0
    torque_reference: Literal["sole", "sensor"] = "sole"
    walking: WalkingConfig = field(default_factory=WalkingConfig)
    stabilizer: StabilizerConfig = field(default_factory=StabilizerConfig)
    posture: PostureConfig = field(default_factory=PostureConfig)
    ankle_compliance: AnkleComplianceConfig = field(default_factory=AnkleComplianceConfig)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    landing: LandingConfig = field(default_factory=LandingConfig)
    com_height: CoMHeightConfig = field(default_factory=CoMHeightConfig)
    leveling: LevelingConfig = field(default_factory=LevelingConfig)
    conformation: SoleConformationConfig = field(default_factory=SoleConformationConfig)
    swing_ankle: SwingAnkleReliefConfig = field(default_factory=SwingAnkleReliefConfig)
    step_adjustment: StepAdjustmentConfig = field(default_factory=StepAdjustmentConfig)
    step_timing: StepTimingConfig = field(default_factory=StepTimingConfig)
    dynamics_filter: DynamicsFilterConfig = field(default_factory=DynamicsFilterConfig)
    ik: IKConfig = field(default_factory=lambda: IKConfig(on_failure="best_effort"))
    metrics: WalkingMetricsConfig = field(default_factory=WalkingMetricsConfig)
    log: bool = True

    default_path: ClassVar[str] = "controller.config"

    @classmethod
    def from_dict(
        cls,
        data: Any,
        path: str | None = "controller.config",
        source: str | None = None,
        walking_defaults: Mapping[str, Any] | None = None,
    ) -> WalkingControllerConfig:
        """Build from the task file's mapping, with ``on``/``off`` for the stages.

        Args:
            data: The mapping (``None``: all defaults).
            path: Dotted path of ``data`` in the task file, for messages.
            source: File the data came from, for messages.
            walking_defaults: Values of :class:`WalkingConfig` fields used unless ``data``
                sets them (the controller passes the robot's mass, CoM height, foot width
                and control period).

        Raises:
            ConfigError: Unknown key, wrong type or invalid value, naming the dotted path.
        """
        path = "controller.config" if path is None else path
        if data is not None and not isinstance(data, Mapping):
            raise ConfigError(path, f"must be a mapping, got {type(data).__name__}", source)
        d = {
            key: {"enabled": value} if key in _SWITCHED and isinstance(value, bool) else value
            for key, value in (data or {}).items()
        }
        base = cls(walking=WalkingConfig.from_dict(dict(walking_defaults or {}), f"{path}.walking"))
        preset = d.pop("preset", "wbcomp")
        if preset != "wbcomp":
            if preset not in PAPER_PRESETS:
                valid = ", ".join(("wbcomp", *PAPER_PRESETS))
                rule = f"expected one of {valid}, got {preset!r}"
                raise ConfigError(f"{path}.preset", rule, source)
            base = apply_paper_preset(base, preset)
        return from_dict(cls, d, path, source, base=base)
