"""Falling-forwards protection (Section IV-B of the paper).

* :mod:`~wbcomp.falling.impact`: Eq. (32) virtual hand-ground spring-damper and the
  kinematic hand-height estimate from the IMU and encoders.
* :mod:`~wbcomp.falling.detection`: IMU fall detector (tilt, tilt rate, optional DCM).
* :mod:`~wbcomp.falling.pendulum`: reduced fall models after ref. [19] (telescopic inverted
  pendulum with flywheel until the knees touch, then fixed-length pendulum on the knees):
  parameters, geometry, equations of motion and impact maps.
* :mod:`~wbcomp.falling.fall_integrator`, :mod:`~wbcomp.falling.fall_simulation`: their
  integration until the chest touches down, and the sampled fall.
* :mod:`~wbcomp.falling.profiles`: via-point profiles and the quintic smoothstep.
* :mod:`~wbcomp.falling.fall_optimization`: deterministic SLSQP optimisation of the fall,
  two-phase vs single model.
* :mod:`~wbcomp.falling.wholebody`: robot ↔ reduced model (parameters, whole-body mapping).
* :mod:`~wbcomp.falling.protective_motion`: the whole-body protective motion and its cache.
* :mod:`~wbcomp.falling.arm_compliance`: compliant arms from the virtual impact estimate
  (Eqs. (30)-(32)).
* :mod:`~wbcomp.falling.controller_config`: their configuration (ConfigBase dataclasses).
* :mod:`~wbcomp.falling.controllers`: the ``arm_compliance`` and ``fall_protection`` runner
  controllers (imported on demand; they import no simulator).
* :mod:`~wbcomp.falling.metrics`: ground-truth metrics of the falling tasks, from the log.

The mode comparisons and the push sweep of ``docs/falling.md`` are a research script,
``experiments/falling.py`` at the repository root.
"""

from .arm_compliance import (
    ARM_COMPLIANCE_PRESETS,
    ArmCompliance,
    ArmComplianceConfig,
    ArmComplianceState,
)
from .config import (
    FallDetectorConfig,
    FallJointsConfig,
    ImpactConfig,
    OptimizerConfig,
    ProtectiveMotionConfig,
)
from .detection import FallDetector, TorsoTilt, torso_tilt
from .fall_optimization import (
    FallOptimizationResult,
    FallProblem,
    ModelComparison,
    compare_models,
    optimize_fall,
)
from .fall_simulation import FallEvents, FallSimulation, simulate
from .impact import HandHeightEstimator, HandState, VirtualImpactModel
from .metrics import FallingMetricsConfig, add_falling_metrics, falling_metrics
from .pendulum import FallModel, SagittalGeometry
from .profiles import ViaPointProfile
from .protective_motion import (
    ProtectiveMotion,
    generate,
    load_protective_motion,
    map_to_whole_body,
    settings_hash,
)
from .wholebody import WholeBodyFallMap

__all__ = [
    "ARM_COMPLIANCE_PRESETS",
    "ArmCompliance",
    "ArmComplianceConfig",
    "ArmComplianceState",
    "FallDetector",
    "FallDetectorConfig",
    "FallEvents",
    "FallJointsConfig",
    "FallModel",
    "FallOptimizationResult",
    "FallProblem",
    "FallSimulation",
    "FallingMetricsConfig",
    "HandHeightEstimator",
    "HandState",
    "ImpactConfig",
    "ModelComparison",
    "OptimizerConfig",
    "ProtectiveMotion",
    "ProtectiveMotionConfig",
    "SagittalGeometry",
    "TorsoTilt",
    "ViaPointProfile",
    "VirtualImpactModel",
    "WholeBodyFallMap",
    "add_falling_metrics",
    "compare_models",
    "falling_metrics",
    "generate",
    "load_protective_motion",
    "map_to_whole_body",
    "optimize_fall",
    "settings_hash",
    "simulate",
    "torso_tilt",
]
