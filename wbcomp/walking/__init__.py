"""Walking: 3-D DCM/VRP pattern generation and CoM stabilization (paper Section III-B).

* :mod:`~wbcomp.walking.footsteps`: footstep plans (straight and turning walks).
* :mod:`~wbcomp.walking.schedule`: phase timing (rest, DS, SS, settle).
* :mod:`~wbcomp.walking.dcm`: DCM/VRP/CoM trajectories, Eqs. (22)-(26).
* :mod:`~wbcomp.walking.swing`: swing-foot polynomial trajectories;
  :mod:`~wbcomp.walking.landing` (early contacts) and :mod:`~wbcomp.walking.leveling`.
* :mod:`~wbcomp.walking.wrench`: desired force/CoP/torques per foot.
* :mod:`~wbcomp.walking.pattern`: everything sampled at the control period.
* :mod:`~wbcomp.walking.stabilizer`: CoM stabilizer, Eqs. (27)-(29).
* :mod:`~wbcomp.walking.posture`: torso posture feedback and Eq. (19).
* :mod:`~wbcomp.walking.step_adjustment`: optional DCM step adjustment (not in the paper).
* :mod:`~wbcomp.walking.step_timing`: optional DCM step timing, a single support whose DCM
  runs ahead ends early (not in the paper).
* :mod:`~wbcomp.walking.conformation`: the IK's sole targets follow soles the ankle
  compliance turns beyond its clamp's reach (not in the paper; on by default).
"""

from .config import PostureConfig, StabilizerConfig, WalkingConfig
from .conformation import SoleConformation, SoleConformationConfig
from .dcm import DcmSamples, DcmTrajectory, hermite_coefficients, plan_dcm
from .footsteps import (
    SIDES,
    Footstep,
    FootstepPlan,
    StepTransition,
    other_side,
    side_index,
    straight_walk,
    turning_walk,
)
from .pattern import PatternSample, WalkingPattern, generate_pattern
from .posture import PostureFeedback, PostureOutput, distribute_torque
from .schedule import GaitSchedule, PhaseKind, build_schedule
from .stabilizer import (
    CoMStabilizer,
    StabilizerGains,
    StabilizerOutput,
    design_stabilizer_gains,
    discrete_matrices,
    flexible_closed_loop,
    output_matrix,
    rigid_closed_loop,
    state_matrices,
)
from .step_adjustment import (
    PlanSensitivities,
    StepAdjuster,
    StepAdjustmentConfig,
    plan_sensitivities,
)
from .step_timing import StepTimer, StepTimingConfig
from .swing import FootTrajectories, foot_trajectories
from .wrench import ContactWrenches, contact_wrenches

__all__ = [
    "SIDES",
    "CoMStabilizer",
    "ContactWrenches",
    "DcmSamples",
    "DcmTrajectory",
    "FootTrajectories",
    "Footstep",
    "FootstepPlan",
    "GaitSchedule",
    "PatternSample",
    "PhaseKind",
    "PlanSensitivities",
    "PostureConfig",
    "PostureFeedback",
    "PostureOutput",
    "SoleConformation",
    "SoleConformationConfig",
    "StabilizerConfig",
    "StabilizerGains",
    "StabilizerOutput",
    "StepAdjuster",
    "StepAdjustmentConfig",
    "StepTimer",
    "StepTimingConfig",
    "StepTransition",
    "WalkingConfig",
    "WalkingPattern",
    "build_schedule",
    "contact_wrenches",
    "design_stabilizer_gains",
    "discrete_matrices",
    "distribute_torque",
    "flexible_closed_loop",
    "foot_trajectories",
    "generate_pattern",
    "hermite_coefficients",
    "other_side",
    "output_matrix",
    "plan_dcm",
    "plan_sensitivities",
    "rigid_closed_loop",
    "side_index",
    "state_matrices",
    "straight_walk",
    "turning_walk",
]
