"""Settings of the MuJoCo plant (:class:`~wbcomp.sim.mujoco.MujocoBackend`).

Importing this module does not import MuJoCo: a task file validates without it.

Convergence of the default ``timestep`` against one 4× finer (the table in
``docs/mujoco.md``): five of the seven shipped tasks agree within 10 % on verdict, maximum
tilt and every peak contact force; ``arm_lowering`` agrees but for its hands' impact peak
(14 %), and ``walk_uneven``'s verdict alternates with the step (it is marginal over the box
on this plant). The contact time constant ``solref[0]`` is fixed in seconds, not tied to
the step, and kept above two steps of 1 ms (MuJoCo would raise a smaller one to two
steps, ``refsafe``, and the contact stiffness would then depend on the step).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Literal

from ...config import ConfigBase, NonNegative, Positive, Range, fail

__all__ = ["MujocoConfig"]


@dataclass(frozen=True)
class MujocoConfig(ConfigBase):
    """MuJoCo model and solver options.

    Attributes:
        timestep: [s] MuJoCo time step; divides ``sim.dt``. 0.25 ms: the shipped tasks'
            verdicts, tilts and peak forces agree with 0.0625 ms; at 0.5 ms
            ``walk_uneven`` falls where the finer steps hold (docs/mujoco.md).
        integrator: MuJoCo integrator (``implicitfast``: actuator damping implicit).
        cone: Friction cone, ``elliptic`` or ``pyramidal``.
        solref: (time constant [s], damping ratio) of the contact constraints.
        solimp: MuJoCo's impedance ``(d0, dwidth, width [m], midpoint, power)``. With
            ``solref`` (wbcomp's estimate: 6.5 ms, critically damped, a constant
            impedance 0.5) the standing BHR-6P sinks 0.21 mm into the ground, the
            built-in's 0.25 mm (its sole cushions' 110 kN/m per point): the same contact
            stiffness. MuJoCo's defaults (20 ms, 0.9-0.95) are softer and harder at once.
        friction: Sliding friction coefficient (the built-in simulator's default 0.9).
        torsional_friction: [m] torsional friction of each contact (a length: the
            torque per newton of normal force about the normal). wbcomp's estimate:
            5 mm, the radius of the rubber patch around one contact of a plate; a
            plate's friction moment about its normal comes mostly from the sliding
            friction of its several contacts (up to 8 per box–box pair, 4 on a plane).
        rolling_friction: [m] rolling friction of a contact sphere.
        condim: Contact dimensionality: 3 (sliding), 4 (+ torsional), 6 (+ rolling).
        sole: Contact geometry of the soles and the planar pads: ``plate`` (default: one
            rigid box per body, its face the sole rectangle, :mod:`~wbcomp.sim.mujoco.geoms`)
            or ``points`` (a sphere on every contact point, the terrain boxes shrunk by
            the radius).
        plate_thickness: [m] thickness of a plate, into the body (wbcomp's estimate:
            2 cm, a sole's thickness; it bounds the depth at which a plate still finds
            the terrain's nearest face).
        sole_ribs: (lengthwise, crosswise) capsules on each sole's face with
            ``sole: plate`` (:mod:`~wbcomp.sim.mujoco.geoms`): a box edge under a sole is
            held at every rib it crosses, where the box–box collider alone holds it at
            one end of the edge. (3, 1): 8 contacts on flat ground, like the 3 × 3 points
            (wbcomp's choice); (0, 0): the bare plate.
        rib_radius: [m] radius of the sole ribs (wbcomp's estimate: 3 mm, the contact
            spheres' radius).
        plate_recess: [m] how far a ribbed sole's plate face lies behind the ribs'
            bottoms (wbcomp's estimate: 0.5 mm, within the standing sink of a rib): the
            plate carries what rises between the ribs.
        sphere_radius: [m] radius of the contact spheres; a sphere's bottom lies on its
            contact point; with ``sole: points`` the terrain boxes are shrunk by it.
        armature: [kg·m²] rotor inertia added to every actuated joint (wbcomp's
            estimate of a geared joint's reflected rotor inertia; it also enters the
            servo gains through ``I_j``).
        servo_inertia: Inertia ``I_j`` the servo's torque law scales with
            (:func:`~wbcomp.sim.mujoco.model.joint_inertia`): ``joint`` (default: the
            mass matrix's diagonal entry plus the armature, so a joint alone has the
            servo's bandwidth; a stance joint, which moves more, is softer) or
            ``whole_robot`` (the whole robot about the joint's axis: stiffer stance
            joints, closer to the built-in's kinematic servo, but a foot chatters on
            the box in ``stand_on_obstacle`` and the walks land 3-5 times harder).
        servo_tracking: How a joint follows the servo law (:mod:`~wbcomp.sim.mujoco.servo`):
            ``law`` (default: the law as a torque on ``I_j``, so the bandwidth also sets
            the load stiffness) or ``stiff`` (the law drives a reference state the joint
            tracks with ``servo_stiffness``: command response and load stiffness apart).
        servo_stiffness: [N·m/rad] load stiffness ``K`` of every joint with
            ``servo_tracking: stiff`` (wbcomp's estimate: 3e4, below the torsional
            stiffness of the size-32 to 40 harmonic drives of a humanoid's leg joints,
            about 5e4 to 1.3e5, which is in series with the motor-side position loop;
            100 N·m deflect a joint 0.19°).
        joint_damping: [N·m·s/rad] viscous damping of every actuated joint (wbcomp's
            estimate of a geared joint's friction: 5 N·m at 1 rad/s; the built-in's
            kinematic servos have none). It damps a ~90 Hz foot mode of the
            torque-source servos.
        iterations: Solver iterations per step (MuJoCo's default 100).
        tolerance: Solver tolerance (MuJoCo's default 1e-8).
    """

    timestep: Annotated[float, Range(0.0, 0.001, lo_open=True)] = 0.00025
    integrator: Literal["implicitfast", "implicit", "Euler"] = "implicitfast"
    cone: Literal["elliptic", "pyramidal"] = "elliptic"
    solref: Annotated[tuple[float, float], Positive] = (0.0065, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.5, 0.5, 0.001, 0.5, 2.0)
    friction: Annotated[float, Positive] = 0.9
    torsional_friction: Annotated[float, NonNegative] = 0.005
    rolling_friction: Annotated[float, NonNegative] = 0.0001
    condim: Literal[3, 4, 6] = 4
    sole: Literal["plate", "points"] = "plate"
    plate_thickness: Annotated[float, Positive] = 0.02
    sole_ribs: tuple[int, int] = (3, 1)
    rib_radius: Annotated[float, Positive] = 0.003
    plate_recess: Annotated[float, NonNegative] = 0.0005
    sphere_radius: Annotated[float, Positive] = 0.003
    armature: Annotated[float, NonNegative] = 0.2
    servo_inertia: Literal["joint", "whole_robot"] = "joint"
    servo_tracking: Literal["law", "stiff"] = "law"
    servo_stiffness: Annotated[float, Positive] = 3.0e4
    joint_damping: Annotated[float, NonNegative] = 5.0
    iterations: Annotated[int, Positive] = 100
    tolerance: Annotated[float, Positive] = 1e-8

    def _validate(self, path: str) -> None:
        if min(self.sole_ribs) < 0 or (self.sole_ribs[0] == 0) != (self.sole_ribs[1] == 0):
            fail(f"{path}.sole_ribs" if path else "sole_ribs", "needs two counts >= 1, or (0, 0)")
        d0, dwidth, width, mid, power = self.solimp
        where = f"{path}.solimp" if path else "solimp"
        if not (0.0 < d0 < 1.0 and 0.0 < dwidth < 1.0 and width > 0.0):
            fail(where, "needs 0 < d0 < 1, 0 < dwidth < 1 and width > 0")
        if not (0.0 < mid < 1.0 and power >= 1.0):
            fail(where, "needs 0 < midpoint < 1 and power >= 1")
