"""wbcomp: whole-body compliance control for position-controlled humanoid robots.

Implements the viscoelastic-model compliance control of Li et al. (ankle compliance for
walking on uneven terrain, arm joint compliance for falling protection) on Pinocchio
kinematics, a PlaCo inverse-kinematics layer and a built-in contact simulator.

The public names below are imported lazily: ``import wbcomp.control`` (numpy and scipy
only) does not pull in Pinocchio, PlaCo or the simulator, while ``wbcomp.load_robot``
and friends load their module on first access.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._version import __version__
from .exceptions import (
    ConfigError,
    ControlError,
    FrameError,
    IKError,
    NameLookupError,
    ParameterError,
    RobotDescriptionError,
    SimulationError,
    WbcompError,
)

#: Public name -> sub-module that defines it.
_LAZY: dict[str, str] = {
    # compliance core (paper Sec. II)
    "COMPLIANCE_PRESETS": "control",
    "ComplianceAxisConfig": "control",
    "ComplianceController": "control",
    "DerivativeFilterConfig": "control",
    "ForwardDifference": "control",
    "Gains": "control",
    "TABLE_I_Q": "control",
    "ViscoelasticModel": "control",
    "get_preset": "control",
    "lqr_gains": "control",
    "place_gains": "control",
    "table_i_presets": "control",
    # robot model and kinematics
    "ContactBody": "robot",
    "HandHeight": "robot",
    "Robot": "robot",
    "RobotFrames": "robot",
    "SoleGeometry": "robot",
    "available_robots": "robot",
    "load_robot": "robot",
    # inverse kinematics
    "IKConfig": "ik",
    "IKTargets": "ik",
    "IKTaskConfig": "ik",
    "WholeBodyIK": "ik",
    "offset_sole_pose": "ik",
    # falling protection (paper Sec. IV)
    "ArmCompliance": "falling",
    "ArmComplianceConfig": "falling",
    "ARM_COMPLIANCE_PRESETS": "falling",
    "falling_metrics": "falling",
    "FallDetector": "falling",
    "FallDetectorConfig": "falling",
    "HandHeightEstimator": "falling",
    "ImpactConfig": "falling",
    "ProtectiveMotion": "falling",
    "ProtectiveMotionConfig": "falling",
    "VirtualImpactModel": "falling",
    "load_protective_motion": "falling",
    # simulator backend
    "Backend": "interfaces",
    "ContactSimulator": "sim",
    "GroundTruth": "interfaces",
    "ImuReading": "interfaces",
    "Observation": "interfaces",
    "SimConfig": "sim",
    "Wrench": "interfaces",
    # scenario runner
    "Command": "interfaces",
    "Controller": "interfaces",
    "ControllerContext": "runner",
    "RunResult": "runner",
    "TaskConfig": "runner",
    "load_task": "runner",
    "register_controller": "runner",
    "run_task": "runner",
    "FAULT_KINDS": "runner",
    "FaultCampaign": "runner",
    "SafetyConfig": "runner",
    "run_fault_campaign": "runner",
    # viewer
    "LiveViewer": "viz",
    "write_replay_html": "viz",
    # walking (paper Sec. III-B)
    "AnkleCompliance": "walking.ankle",
    "AnkleComplianceConfig": "walking.ankle",
    "EstimatorConfig": "walking.estimator",
    "StateEstimator": "walking.estimator",
    "WalkingController": "walking.controller",
    "WalkingControllerConfig": "walking.controller",
    "CoMStabilizer": "walking",
    "Footstep": "walking",
    "FootstepPlan": "walking",
    "PhaseKind": "walking",
    "PostureConfig": "walking",
    "PostureFeedback": "walking",
    "StabilizerConfig": "walking",
    "WalkingConfig": "walking",
    "WalkingPattern": "walking",
    "design_stabilizer_gains": "walking",
    "distribute_torque": "walking",
    "generate_pattern": "walking",
    "straight_walk": "walking",
    "turning_walk": "walking",
}

#: Public names whose attribute in the sub-module has another name.
_RENAMED: dict[str, str] = {"COMPLIANCE_PRESETS": "PRESETS", "IKTaskConfig": "TaskConfig"}

__all__ = [
    "ARM_COMPLIANCE_PRESETS",
    "AnkleCompliance",
    "AnkleComplianceConfig",
    "ArmCompliance",
    "ArmComplianceConfig",
    "Backend",
    "COMPLIANCE_PRESETS",
    "CoMStabilizer",
    "Command",
    "ComplianceAxisConfig",
    "ComplianceController",
    "ConfigError",
    "ContactBody",
    "ContactSimulator",
    "ControlError",
    "Controller",
    "ControllerContext",
    "DerivativeFilterConfig",
    "EstimatorConfig",
    "FAULT_KINDS",
    "FallDetector",
    "FallDetectorConfig",
    "FaultCampaign",
    "Footstep",
    "FootstepPlan",
    "ForwardDifference",
    "FrameError",
    "Gains",
    "GroundTruth",
    "HandHeight",
    "HandHeightEstimator",
    "IKConfig",
    "IKError",
    "IKTargets",
    "IKTaskConfig",
    "ImpactConfig",
    "ImuReading",
    "LiveViewer",
    "NameLookupError",
    "Observation",
    "ParameterError",
    "PhaseKind",
    "PostureConfig",
    "PostureFeedback",
    "ProtectiveMotion",
    "ProtectiveMotionConfig",
    "Robot",
    "RobotDescriptionError",
    "RobotFrames",
    "RunResult",
    "SafetyConfig",
    "SimConfig",
    "SimulationError",
    "SoleGeometry",
    "StabilizerConfig",
    "StateEstimator",
    "TABLE_I_Q",
    "TaskConfig",
    "VirtualImpactModel",
    "ViscoelasticModel",
    "WalkingConfig",
    "WalkingController",
    "WalkingControllerConfig",
    "WalkingPattern",
    "WbcompError",
    "WholeBodyIK",
    "Wrench",
    "__version__",
    "available_robots",
    "design_stabilizer_gains",
    "distribute_torque",
    "falling_metrics",
    "generate_pattern",
    "get_preset",
    "load_protective_motion",
    "load_robot",
    "load_task",
    "lqr_gains",
    "offset_sole_pose",
    "place_gains",
    "register_controller",
    "run_fault_campaign",
    "run_task",
    "straight_walk",
    "table_i_presets",
    "turning_walk",
    "write_replay_html",
]


def __getattr__(name: str) -> Any:
    """Import the sub-module that defines ``name`` on first access (PEP 562)."""
    module_name = _LAZY.get(name)
    if module_name is None:
        raise AttributeError(f"module 'wbcomp' has no attribute {name!r}")
    module = importlib.import_module(f".{module_name}", __name__)
    value = getattr(module, _RENAMED.get(name, name))
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs only
    from .control import (
        PRESETS as COMPLIANCE_PRESETS,
    )
    from .control import (
        TABLE_I_Q,
        ComplianceAxisConfig,
        ComplianceController,
        DerivativeFilterConfig,
        ForwardDifference,
        Gains,
        ViscoelasticModel,
        get_preset,
        lqr_gains,
        place_gains,
        table_i_presets,
    )
    from .falling import (
        ARM_COMPLIANCE_PRESETS,
        ArmCompliance,
        ArmComplianceConfig,
        FallDetector,
        FallDetectorConfig,
        HandHeightEstimator,
        ImpactConfig,
        ProtectiveMotion,
        ProtectiveMotionConfig,
        VirtualImpactModel,
        falling_metrics,
        load_protective_motion,
    )
    from .ik import IKConfig, IKTargets, WholeBodyIK, offset_sole_pose
    from .ik import TaskConfig as IKTaskConfig
    from .interfaces import (
        Backend,
        Command,
        Controller,
        GroundTruth,
        ImuReading,
        Observation,
        Wrench,
    )
    from .robot import (
        ContactBody,
        HandHeight,
        Robot,
        RobotFrames,
        SoleGeometry,
        available_robots,
        load_robot,
    )
    from .runner import (
        FAULT_KINDS,
        ControllerContext,
        FaultCampaign,
        RunResult,
        SafetyConfig,
        TaskConfig,
        load_task,
        register_controller,
        run_fault_campaign,
        run_task,
    )
    from .sim import ContactSimulator, SimConfig
    from .viz import LiveViewer, write_replay_html
    from .walking import (
        CoMStabilizer,
        Footstep,
        FootstepPlan,
        PhaseKind,
        PostureConfig,
        PostureFeedback,
        StabilizerConfig,
        WalkingConfig,
        WalkingPattern,
        design_stabilizer_gains,
        distribute_torque,
        generate_pattern,
        straight_walk,
        turning_walk,
    )
    from .walking.ankle import AnkleCompliance, AnkleComplianceConfig
    from .walking.controller import WalkingController, WalkingControllerConfig
    from .walking.estimator import EstimatorConfig, StateEstimator
