"""The robot as a MuJoCo model, written from its Pinocchio model at bench time.

:func:`mjcf_from_robot` writes an MJCF with the same kinematic tree, masses, CoMs and
inertias as ``robot.model`` (so the same number of DoF: a free joint plus one hinge per
actuated joint), sphere contact geoms at every point of ``robot.contact_bodies`` (the
points the built-in simulator's penalty contacts act on), a ground plane, and one position
actuator per joint. Only the contact spheres collide, and only with the ground (no
self-collision), like the built-in simulator.

The actuators approximate the built-in second-order servo (:class:`wbcomp.sim.ServoConfig`,
``q̈ = ω² (r − q) + 2ζω (ṙ − q̇)``): ``kp = ω² I_j``, ``kv = 2ζω I_j`` with ``I_j`` the
joint's diagonal entry of the mass matrix at ``robot.q_stand`` plus the rotor
``armature``, torques clamped to ``robot.tau_max``. They are torque sources, so unlike the built-in
kinematic servo they yield under load: the physics is similar, not identical. What the
comparison needs is the same model size, the same contact points and the same
simulated time per call; the integrator is MuJoCo's ``implicitfast`` (implicit in the
actuator damping) at the built-in substep.
"""

from __future__ import annotations

import math
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from ..exceptions import RobotDescriptionError

__all__ = ["mjcf_from_robot", "servo_gains"]


def _vec(x: Any) -> str:
    return " ".join(f"{float(v):.9g}" for v in np.asarray(x, dtype=float).reshape(-1))


def _quat_wxyz(rotation: np.ndarray) -> np.ndarray:
    import pinocchio as pin

    q = pin.Quaternion(np.asarray(rotation, dtype=float))
    return np.array([q.w, q.x, q.y, q.z])


def _axis(joint: Any) -> np.ndarray:
    name = joint.shortname()
    if name.endswith("RX"):
        return np.array([1.0, 0.0, 0.0])
    if name.endswith("RY"):
        return np.array([0.0, 1.0, 0.0])
    if name.endswith("RZ"):
        return np.array([0.0, 0.0, 1.0])
    if "RevoluteUnaligned" in name:
        return np.asarray(joint.extract().axis, dtype=float)
    raise RobotDescriptionError(f"mjcf_from_robot: unsupported joint type {name}")


def servo_gains(
    robot: Any, bandwidth: float, damping_ratio: float, armature: float
) -> tuple[np.ndarray, np.ndarray]:
    """``(kp [N·m/rad], kv [N·m·s/rad])`` per actuated joint matching a second-order servo.

    Args:
        robot: The robot.
        bandwidth: Servo natural frequency [Hz].
        damping_ratio: Servo damping ratio.
        armature: Rotor inertia added to every joint [kg·m²].
    """
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    mass = pin.crba(model, data, np.asarray(robot.q_stand, dtype=float))
    inertia = np.diag(mass)[6:] + armature
    omega = 2.0 * math.pi * bandwidth
    return omega * omega * inertia, 2.0 * damping_ratio * omega * inertia


def mjcf_from_robot(
    robot: Any,
    timestep: float,
    *,
    bandwidth: float = 20.0,
    damping_ratio: float = 1.0,
    armature: float = 0.02,
    sphere_radius: float = 0.004,
    friction: float = 0.9,
    integrator: str = "implicitfast",
) -> str:
    """MJCF text of ``robot`` (see the module docstring).

    Args:
        robot: A :class:`wbcomp.Robot` (floating base, revolute joints).
        timestep: MuJoCo time step [s] (the built-in simulator's substep).
        bandwidth: Servo natural frequency [Hz] for the actuator gains.
        damping_ratio: Servo damping ratio.
        armature: Rotor inertia of every joint [kg·m²].
        sphere_radius: Radius of the contact spheres [m]; a sole sphere's bottom is at
            the contact point.
        friction: Sliding friction coefficient of the contacts.
        integrator: MuJoCo integrator name.

    Returns:
        The MJCF document; load it with ``mujoco.MjModel.from_xml_string``. Actuator
        ``k`` drives ``robot.joint_names[k]``; ``qpos[7:]`` is in Pinocchio order with the
        quaternion converted (MuJoCo: w, x, y, z).

    Raises:
        RobotDescriptionError: The model has a joint type other than a free flyer at the
            root and revolute joints below.
    """
    model = robot.model
    if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
        raise RobotDescriptionError("mjcf_from_robot: joint 1 must be a free flyer")
    children: dict[int, list[int]] = {}
    for j in range(2, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)

    geoms: dict[int, list[str]] = {}
    for body in robot.contact_bodies:
        frame = model.frames[model.getFrameId(body.frame)]
        rot, trans = frame.placement.rotation, frame.placement.translation
        pts = np.asarray(body.points, dtype=float).reshape(-1, 3)
        centres = pts @ rot.T + trans + sphere_radius * rot[:, 2]
        lines = geoms.setdefault(int(frame.parentJoint), [])
        for k, c in enumerate(centres):
            lines.append(f'<geom name="{body.name}_{k}" class="contact" pos="{_vec(c)}"/>')

    def inertial(j: int) -> str:
        inert = model.inertias[j]
        if inert.mass <= 0.0:
            return ""
        i = inert.inertia
        full = _vec([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]])
        return f'<inertial pos="{_vec(inert.lever)}" mass="{inert.mass:.9g}" fullinertia="{full}"/>'

    def body_xml(j: int, depth: int) -> list[str]:
        pad = "  " * depth
        name = model.names[j]
        placement = model.jointPlacements[j]
        out = [
            f'{pad}<body name={quoteattr(name)} pos="{_vec(placement.translation)}" '
            f'quat="{_vec(_quat_wxyz(placement.rotation))}">'
        ]
        if j == 1:
            out.append(f"{pad}  <freejoint name={quoteattr(name)}/>")
        else:
            idx = robot.joint_names.index(name)
            lo, hi = robot.q_min[idx], robot.q_max[idx]
            out.append(
                f'{pad}  <joint name={quoteattr(name)} axis="{_vec(_axis(model.joints[j]))}" '
                f'range="{lo:.9g} {hi:.9g}" limited="true" armature="{armature:.9g}"/>'
            )
        if inertial(j):
            out.append(f"{pad}  {inertial(j)}")
        out.extend(f"{pad}  {g}" for g in geoms.get(j, []))
        for c in children.get(j, []):
            out.extend(body_xml(c, depth + 1))
        out.append(f"{pad}</body>")
        return out

    kp, kv = servo_gains(robot, bandwidth, damping_ratio, armature)
    actuators = []
    for k, name in enumerate(robot.joint_names):
        tau = float(robot.tau_max[k])
        actuators.append(
            f'    <position name={quoteattr(name)} joint={quoteattr(name)} kp="{kp[k]:.9g}" '
            f'kv="{kv[k]:.9g}" forcelimited="true" forcerange="{-tau:.9g} {tau:.9g}"/>'
        )
    body = "\n".join(body_xml(1, 2))
    acts = "\n".join(actuators)
    return f"""<mujoco model={quoteattr(robot.name)}>
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep:.9g}" integrator="{integrator}" gravity="0 0 -9.81"/>
  <default>
    <default class="contact">
      <geom type="sphere" size="{sphere_radius:.9g}" contype="1" conaffinity="0"
            friction="{friction:.9g} 0.005 0.0001" condim="3"/>
    </default>
  </default>
  <worldbody>
    <geom name="ground" type="plane" size="0 0 1" contype="0" conaffinity="1"
          friction="{friction:.9g} 0.005 0.0001"/>
{body}
  </worldbody>
  <actuator>
{acts}
  </actuator>
</mujoco>
"""
