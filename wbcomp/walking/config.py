"""Typed configuration of the walking pattern generator, CoM stabilizer and posture feedback.

Every timing, gain, weight and limit of :mod:`wbcomp.walking` lives here, so a task file can
tune walking without touching code. Example (YAML)::

    walking:
      step_time: 0.8
      ds_ratio: 0.2
      step_length: 0.30
      n_steps: 10
    stabilizer:
      q_weights: [1.0, 1.0, 4.0, 1.0, 1.0]
      r: 0.01
    posture:
      kp_pitch: 300.0

Each dataclass is a :class:`~wbcomp.config.ConfigBase`: the shared validator
:mod:`wbcomp.config` checks every field against its annotation, both in
``from_dict(d, path)`` (unknown keys, wrong types and out-of-range values raise
:class:`~wbcomp.exceptions.ConfigError` naming the dotted path, ``walking.step_time``) and
when the dataclass is built directly in code (``__post_init__``, path = the field name).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Annotated, ClassVar, Literal

from ..config import ConfigBase, NonNegative, Positive, Range, fail, validate

Side = Literal["left", "right"]
DsPolynomial = Literal["cubic", "quintic"]
GainMapping = Literal["q_weighted", "min_norm"]


def _at(path: str, name: str) -> str:
    return f"{path}.{name}" if path else name


@dataclass(frozen=True)
class WalkingConfig(ConfigBase):
    """Gait timing, geometry and robot constants of the DCM/VRP pattern generator.

    Sources of the defaults: the paper gives the robot's mass (50 kg, Sec. V-A) and the
    walking speed of Fig. 7(b) (1.35 km/h); the 0.8 s steps with 20 % double support and
    0.30 m length that give that speed (0.375 m/s x 0.8 s), the CoM height 0.80 m, the
    0.05 m swing height, the 0.18 m step width, the rest/shift/settle times and the 4 ms
    control period are wbcomp's estimates; the sole size and the F/T sensor height are
    those of wbcomp's BHR-6P model (the robot description). The DS interpolation
    polynomial is wbcomp's choice (the paper: "polynomial interpolation").

    Attributes:
        dt: Sampling period of the generated pattern (the control period) [s].
        step_time: Duration of one step, from one nominal VRP switch to the next [s].
        ds_ratio: Fraction of ``step_time`` spent in double support (DS) [-], in (0, 1).
        ds_split: Fraction of the DS phase placed *before* the nominal VRP switch [-], in
            [0, 1]; 0.5 centres the DS on the switch (Englsberger's continuous DS scheme).
        ds_polynomial: DCM interpolation in DS: ``"quintic"`` matches DCM position, velocity
            and acceleration at both ends (continuous VRP *and* VRP rate, hence continuous
            desired force rate); ``"cubic"`` matches position and velocity (continuous VRP).
        com_height: Height z_c of the CoM above the contact surface [m]; b = sqrt(z_c / g).
        swing_height: Apex of the swing foot above the straight lift-off/touch-down line [m].
        step_length: Forward displacement between consecutive footholds [m].
        step_width: Lateral distance between the left and right sole centres [m].
        yaw_per_step: Heading change per step for turning walks [rad] (0: straight).
        n_steps: Number of steps of the default plan (the last one closes the feet).
        first_side: Side of the first *swing* foot.
        initial_rest_time: Standing still at the start, CoM between the feet [s].
        initial_shift_time: Initial DS phase shifting the DCM toward the first stance foot [s].
        final_settle_time: Standing at the end while the CoM converges to the final DCM [s].
        mass: Total robot mass m [kg].
        g: Gravity acceleration [m/s²].
        sole_length: Sole length (x, foot frame), used for CoP-in-sole checks [m].
        sole_width: Sole width (y, foot frame) [m].
        force_reference_height: Height of the point the desired ankle torques are expressed
            about, above the sole (the F/T sensor of BHR-6P is 0.03 m above the sole) [m].
    """

    dt: Annotated[float, Positive] = 0.004
    step_time: Annotated[float, Positive] = 0.8
    ds_ratio: Annotated[float, Range(0.0, 1.0, lo_open=True, hi_open=True)] = 0.2
    ds_split: Annotated[float, Range(0.0, 1.0)] = 0.5
    ds_polynomial: DsPolynomial = "quintic"
    com_height: Annotated[float, Positive] = 0.80
    swing_height: Annotated[float, NonNegative] = 0.05
    step_length: float = 0.30
    step_width: Annotated[float, Positive] = 0.18
    yaw_per_step: float = 0.0
    n_steps: Annotated[int, Range(1)] = 10
    first_side: Side = "right"
    initial_rest_time: Annotated[float, NonNegative] = 0.2
    initial_shift_time: Annotated[float, Positive] = 1.0
    final_settle_time: Annotated[float, NonNegative] = 1.5
    mass: Annotated[float, Positive] = 50.0
    g: Annotated[float, Positive] = 9.81
    sole_length: Annotated[float, Positive] = 0.27
    sole_width: Annotated[float, Positive] = 0.16
    force_reference_height: float = 0.03

    def __post_init__(self) -> None:
        validate(self)

    def _validate(self, path: str) -> None:
        if self.dt > self.step_time:
            fail(_at(path, "dt"), f"must be <= step_time ({self.step_time}), got {self.dt}")

    @property
    def ds_time(self) -> float:
        """Duration T_DS of a double-support phase [s]."""
        return self.ds_ratio * self.step_time

    @property
    def ss_time(self) -> float:
        """Duration of a single-support phase [s]."""
        return self.step_time - self.ds_time

    @property
    def omega(self) -> float:
        """Natural frequency 1/b = sqrt(g / z_c) of the LIPM [1/s]."""
        return math.sqrt(self.g / self.com_height)

    @property
    def b(self) -> float:
        """Time constant b = sqrt(z_c / g) of Eqs. (22)-(24) [s]."""
        return math.sqrt(self.com_height / self.g)

    default_path: ClassVar[str] = "walking"


@dataclass(frozen=True)
class StabilizerConfig(ConfigBase):
    """Gains design and limits of the CoM stabilizer, Eqs. (27)-(29).

    Attributes:
        enabled: Run the stabilizer (YAML ``stabilizer: off`` is ``enabled: false``).
        q_weights: Diagonal of the output weight Q on Y = [γ, ξ, x_c, ẋ_c, ẍ_c]
            (Table I, the paper: diag(1, 1, 4, 1, 1), its five entries read as the
            stabilizer's output weight, wbcomp's reading) [1/m², 1/m², 1/m², s²/m², s⁴/m²].
        r: Weight R of the jerk input in the LQR cost [s⁶/m²]. Not given in the paper
            (wbcomp's estimate); 0.01 puts the fast closed-loop pole near -10 rad/s (see
            :func:`~wbcomp.walking.stabilizer.design_stabilizer_gains`).
        gain_mapping: How the 3 state-feedback gains are spread over the 5 output gains
            K1..K5: ``"q_weighted"`` (the Q-weighted pseudo-inverse of C, default) or
            ``"min_norm"`` (the plain Moore-Penrose pseudo-inverse); the paper does not say
            how K1..K5 follow from Eq. (28) (wbcomp's choice).
        offset_limit: Clamp of the CoM offset |Δx_c| per axis [m]. This and the two
            clamps below are wbcomp's estimates (the paper prints none).
        velocity_limit: Clamp of |Δẋ_c| per axis [m/s].
        acceleration_limit: Clamp of |Δẍ_c| per axis [m/s²].
    """

    enabled: bool = True
    q_weights: Annotated[tuple[float, ...], NonNegative] = (1.0, 1.0, 4.0, 1.0, 1.0)
    r: Annotated[float, Positive] = 0.01
    gain_mapping: GainMapping = "q_weighted"
    offset_limit: Annotated[float, Positive] = 0.05
    velocity_limit: Annotated[float, Positive] = 0.5
    acceleration_limit: Annotated[float, Positive] = 5.0

    def __post_init__(self) -> None:
        validate(self)

    def _validate(self, path: str) -> None:
        if len(self.q_weights) != 5:
            fail(_at(path, "q_weights"), f"must have 5 entries, got {len(self.q_weights)}")
        if not any(w > 0 for w in self.q_weights):
            fail(_at(path, "q_weights"), "must have at least one entry > 0")

    default_path: ClassVar[str] = "stabilizer"


def mass_ratio(mass: float, reference_mass: float) -> float:
    """``mass / reference_mass``: the factor of gains given for ``reference_mass`` [kg].

    Raises:
        ConfigError: ``mass`` (``walking.mass``) is not a finite number > 0.
    """
    if not (math.isfinite(mass) and mass > 0.0):
        fail("walking.mass", f"must be a finite number > 0 [kg], got {mass!r}")
    return mass / reference_mass


@dataclass(frozen=True)
class PostureConfig(ConfigBase):
    """PD posture feedback on the torso giving the ankle torque modifications Δτ^d.

    The feedback is the paper's (Sec. III-A, after its ref. [15]); its law there is an
    inverted-pendulum posture controller without printed gains: the PD form and every
    number here are wbcomp's estimates.

    Attributes:
        enabled: Run the posture feedback (YAML ``posture: off`` is ``enabled: false``).
        kp_roll: Proportional gain on the torso roll error [N·m/rad].
        kp_pitch: Proportional gain on the torso pitch error [N·m/rad].
        kd_roll: Derivative gain on the torso roll-rate error [N·m·s/rad].
        kd_pitch: Derivative gain on the torso pitch-rate error [N·m·s/rad].
        torque_limit: Clamp of |Δτ^d| per axis [N·m].
        min_total_force: Below this total measured vertical force the Eq. (19) split falls
            back to half-half [N].
        reference_mass: [kg] mass of the robot that ``kp_*``, ``kd_*`` and
            ``torque_limit`` are given for (BHR-6P's 50 kg, the paper). The walking
            controller applies them scaled by m / ``reference_mass`` (m: ``walking.mass``,
            the robot's mass unless the task sets it; :meth:`for_mass`), so that a torso
            tilt shifts the feet's centre of pressure (Δτ^d / (m g)) by the same distance
            per radian, up to the same limit, on every robot (wbcomp's choice).
    """

    enabled: bool = True
    kp_roll: Annotated[float, NonNegative] = 300.0
    kp_pitch: Annotated[float, NonNegative] = 300.0
    kd_roll: Annotated[float, NonNegative] = 30.0
    kd_pitch: Annotated[float, NonNegative] = 30.0
    torque_limit: Annotated[float, Positive] = 40.0
    min_total_force: Annotated[float, Positive] = 10.0
    reference_mass: Annotated[float, Positive] = 50.0

    def __post_init__(self) -> None:
        validate(self)

    def for_mass(self, mass: float) -> PostureConfig:
        """The gains and the torque limit scaled to a robot of ``mass`` [kg].

        Returns:
            A copy with ``kp_*``, ``kd_*`` and ``torque_limit`` multiplied by
            ``mass / reference_mass`` and ``reference_mass = mass`` (the same law again).

        Raises:
            ConfigError: ``mass`` is not a finite number > 0.
        """
        s = mass_ratio(mass, self.reference_mass)
        return dataclasses.replace(
            self,
            kp_roll=self.kp_roll * s,
            kp_pitch=self.kp_pitch * s,
            kd_roll=self.kd_roll * s,
            kd_pitch=self.kd_pitch * s,
            torque_limit=self.torque_limit * s,
            reference_mass=float(mass),
        )

    default_path: ClassVar[str] = "posture"
