"""The robot and its terrain as a MuJoCo model (MJCF), written from the Pinocchio robot.

:func:`mjcf_from_robot` writes an MJCF with the same kinematic tree, masses, CoMs and
inertias as ``robot.model`` (a free joint plus one hinge per actuated joint, in
Pinocchio's order, so ``qpos[7:]`` is ``q[7:]``), the contact geoms of
:mod:`wbcomp.sim.mujoco.geoms` (by default a rigid plate per sole and pad, the soles'
plates with capsule ribs on their faces, spheres on the hands' points), the ground plane
and the terrain boxes, and one actuator per joint.

Contact geometry:

* Only the contact geoms collide, and only with the terrain (no self-collision), like the
  built-in simulator. A plate's face (a sole's: its ribs' bottoms) lies in its body's
  contact plane: on flat ground a sole rests at the same height as with point contacts.
  The terrain boxes are the boxes of the task (no shrink) when the soles are plates; a
  tilted box (a ramp's slope) is a box geom rotated by its slope about its own y axis.
* * **Box edges with spheres** (``sim.mujoco.sole: points``). In the built-in simulator a
  point is held up by a box top only when it lies inside the box footprint (a point
  exactly on an edge is not, and one within its penetration depth of an edge is pushed out
  sideways by the side face). A sphere would be held by a box's rounded edge up to ``r``
  outside the footprint; each box is therefore shrunk by ``r`` on each of its four sides
  (its height is kept). Then a sphere whose point lies more than ``r`` inside the
  footprint rests on the top face, one whose point lies on the edge is not held at the top
  height (it slides off the rounded edge), and a point moving sideways into the box meets
  its side where the built-in's side face is (the sphere's surface reaches the shrunk side
  when its centre reaches the true one). What differs is the width of the transition:
  ``r`` here, the penetration depth (about a millimetre) in the built-in. Box side faces
  always act (``terrain.side_faces`` is the built-in simulator's switch only).

Actuators (the servo law: :mod:`wbcomp.sim.mujoco.servo`): one ``general`` actuator per
joint whose force is ``kv (u − q̇)`` (:func:`velocity_gains`),
the velocity term implicit in the integrator, clamped to ``robot.tau_max`` when the
servo's torque limits are on.
"""

from __future__ import annotations

import math
from typing import Any
from xml.sax.saxutils import quoteattr

import numpy as np

from ...exceptions import RobotDescriptionError
from ..servo import ServoConfig
from ..terrain import TerrainConfig
from .config import MujocoConfig
from .geoms import contact_geoms

__all__ = ["joint_inertia", "mjcf_from_robot", "servo_gains", "velocity_gains"]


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


def joint_inertia(robot: Any, armature: float, whole_robot: bool = False) -> np.ndarray:
    """(n_joints,) [kg·m²] inertia each joint's servo acts on, at ``q_stand``, + armature.

    Args:
        robot: The robot.
        armature: [kg·m²] rotor inertia added to every joint.
        whole_robot: ``False``: the joint's diagonal entry of the mass matrix (the
            bodies beyond the joint, the rest of the robot free). ``True``: the inertia
            of the whole robot about the joint's axis (the bodies on both sides of it),
            which bounds what the joint moves whichever side is held (a stance leg's
            ankle moves the whole robot, a swing leg's only its foot).
    """
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    mass = pin.crba(model, data, np.asarray(robot.q_stand, dtype=float))
    if not whole_robot:
        return np.asarray(np.diag(mass)[6:] + armature, dtype=float)
    jac = pin.computeJointJacobians(model, data, np.asarray(robot.q_stand, dtype=float))
    axes = jac[:, 6:]  # world motion of each joint's unit rate, about the world origin
    total = sum(data.oMi[k].act(model.inertias[k]).matrix() for k in range(1, model.njoints))
    return np.einsum("ij,ik,kj->j", axes, total, axes) + armature


def servo_gains(
    robot: Any, bandwidth: float, damping_ratio: float, armature: float
) -> tuple[np.ndarray, np.ndarray]:
    """``(kp [N·m/rad], kv [N·m·s/rad])`` per actuated joint matching a second-order servo.

    ``kp = ω² I_j`` and ``kv = 2ζω I_j`` (``ω = 2π·bandwidth``): the joint alone, on its
    diagonal inertia ``I_j``, has the servo's natural frequency and damping ratio.

    Args:
        robot: The robot.
        bandwidth: [Hz] servo natural frequency.
        damping_ratio: Servo damping ratio ζ.
        armature: [kg·m²] rotor inertia added to every joint.
    """
    inertia = joint_inertia(robot, armature)
    omega = 2.0 * math.pi * bandwidth
    return omega * omega * inertia, 2.0 * damping_ratio * omega * inertia


def _contact_geom_xml(robot: Any, config: MujocoConfig) -> dict[int, list[str]]:
    """Contact geoms (:func:`~wbcomp.sim.mujoco.geoms.contact_geoms`) per parent joint."""
    geoms: dict[int, list[str]] = {}
    for g in contact_geoms(robot, config):
        geoms.setdefault(g.joint, []).append(
            f'<geom name="{g.name}" class="contact" type="{g.kind}" size="{_vec(g.size)}" '
            f'pos="{_vec(g.pos)}" quat="{_vec(_quat_wxyz(g.rot))}"/>'
        )
    return geoms


def _terrain_geoms(terrain: TerrainConfig, radius: float) -> list[str]:
    """The ground plane and the boxes, shrunk by ``radius`` (spheres, module docstring).

    A tilted box (``slope``) is the box rotated about its own y axis
    (:meth:`~wbcomp.sim.terrain.BoxConfig.solid`), its top face over the footprint.
    """
    g = float(terrain.ground_height)
    out = [f'<geom name="ground" class="terrain" type="plane" size="0 0 1" pos="0 0 {g:.9g}"/>']
    for i, box in enumerate(terrain.all_boxes()):
        centre, size = box.solid(g)
        half = (0.5 * size[0] - radius, 0.5 * size[1] - radius, 0.5 * size[2])
        if min(half[:2]) <= 0.0:
            raise RobotDescriptionError(
                f"terrain.boxes.{i}: a box narrower than two contact spheres "
                f"({2 * radius:g} m) has no top face in the MuJoCo model"
            )
        cz, sz = math.cos(0.5 * box.yaw), math.sin(0.5 * box.yaw)
        cp, sp = math.cos(0.5 * box.slope), -math.sin(0.5 * box.slope)
        quat = (cz * cp, -sz * sp + 0.0, cz * sp + 0.0, sz * cp)  # R_z(yaw) R_y(-slope)
        out.append(
            f'<geom name="box_{i}" class="terrain" type="box" size="{_vec(half)}" '
            f'pos="{_vec(centre)}" quat="{_vec(quat)}"/>'
        )
    return out


def _tree(robot: Any, geoms: dict[int, list[str]], armature: float, limited: bool) -> str:
    """The ``<body>`` tree of the robot (free joint at the root, hinges below)."""
    model = robot.model
    children: dict[int, list[int]] = {}
    for j in range(2, model.njoints):
        children.setdefault(int(model.parents[j]), []).append(j)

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
                f'range="{lo:.9g} {hi:.9g}" limited="{str(limited).lower()}" '
                f'armature="{armature:.9g}"/>'
            )
        if inertial(j):
            out.append(f"{pad}  {inertial(j)}")
        out.extend(f"{pad}  {g}" for g in geoms.get(j, []))
        for c in children.get(j, []):
            out.extend(body_xml(c, depth + 1))
        out.append(f"{pad}</body>")
        return out

    return "\n".join(body_xml(1, 2))


def velocity_gains(robot: Any, servo: ServoConfig, config: MujocoConfig) -> np.ndarray:
    """(n_joints,) [N·m·s/rad] velocity-loop gains ``kv = 2ζω I_j`` of the actuators.

    ``ω = 2π·servo.bandwidth``, ``I_j`` of :func:`joint_inertia` (``servo_inertia``).
    With ``servo_tracking: stiff``: ``kv = 2 √(K I_w)``, ``K = servo_stiffness``
    [N·m/rad], ``I_w`` the whole robot's inertia about the joint's axis.
    """
    if config.servo_tracking == "stiff":
        whole_inertia = joint_inertia(robot, config.armature, whole_robot=True)
        return 2.0 * np.sqrt(config.servo_stiffness * whole_inertia)
    whole = config.servo_inertia == "whole_robot"
    omega = 2.0 * math.pi * servo.bandwidth
    return 2.0 * servo.damping_ratio * omega * joint_inertia(robot, config.armature, whole)


def _actuators(robot: Any, servo: ServoConfig, config: MujocoConfig) -> str:
    """One velocity-loop actuator per joint: force ``kv (ctrl − q̇)``, torque-clamped."""
    kv = velocity_gains(robot, servo, config)
    # The rate feedback ``−kv q̇`` is MuJoCo's affine bias (integrated implicitly in q̇).
    bias = 'biastype="affine" '
    lines = []
    for k, name in enumerate(robot.joint_names):
        tau = float(robot.tau_max[k])
        limit = (
            f'forcelimited="true" forcerange="{-tau:.9g} {tau:.9g}"'
            if servo.torque_limits
            else 'forcelimited="false"'
        )
        lines.append(
            f"    <general name={quoteattr(name)} joint={quoteattr(name)} {bias}"
            f'gainprm="{kv[k]:.9g}" biasprm="0 0 {-kv[k]:.9g}" {limit}/>'
        )
    return "\n".join(lines)


def mjcf_from_robot(
    robot: Any,
    config: MujocoConfig | None = None,
    servo: ServoConfig | None = None,
    terrain: TerrainConfig | None = None,
    gravity: float = 9.81,
) -> str:
    """MJCF text of ``robot`` on ``terrain`` (see the module docstring).

    Args:
        robot: A :class:`wbcomp.Robot` (floating base, revolute joints).
        config: MuJoCo options (timestep, contacts, sphere radius, armature).
        servo: The servo configuration (bandwidth, damping ratio, torque limits).
        terrain: Ground height and boxes (default: flat ground at z = 0).
        gravity: [m/s²] magnitude of gravity (along −z).

    Returns:
        The MJCF document; load it with ``mujoco.MjModel.from_xml_string``. Actuator
        ``k`` drives ``robot.joint_names[k]``; ``qpos[7:]`` is in Pinocchio order with the
        quaternion converted (MuJoCo: w, x, y, z).

    Raises:
        RobotDescriptionError: The model has a joint type other than a free flyer at the
            root and revolute joints below, or a box too small for the spheres.
    """
    c = config if config is not None else MujocoConfig()
    servo = servo if servo is not None else ServoConfig()
    terrain = terrain if terrain is not None else TerrainConfig()
    model = robot.model
    if model.njoints < 2 or model.joints[1].shortname() != "JointModelFreeFlyer":
        raise RobotDescriptionError("mjcf_from_robot: joint 1 must be a free flyer")
    if not model.jointPlacements[1].isIdentity():
        raise RobotDescriptionError("mjcf_from_robot: the free flyer's placement must be identity")
    geoms = _contact_geom_xml(robot, c)
    body = _tree(robot, geoms, c.armature, servo.position_limits)
    shrink = c.sphere_radius if c.sole == "points" else 0.0
    ground = "\n".join(f"    {g}" for g in _terrain_geoms(terrain, shrink))
    friction = f"{c.friction:.9g} {c.torsional_friction:.9g} {c.rolling_friction:.9g}"
    contact = (
        f'condim="{c.condim}" friction="{friction}" solref="{_vec(c.solref)}" '
        f'solimp="{_vec(c.solimp)}"'
    )
    return f"""<mujoco model={quoteattr(robot.name)}>
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{c.timestep:.9g}" integrator="{c.integrator}" cone="{c.cone}"
          gravity="0 0 {-gravity:.9g}" iterations="{c.iterations}" tolerance="{c.tolerance:.9g}"/>
  <default>
    <joint damping="{c.joint_damping:.9g}"/>
    <default class="contact">
      <geom contype="1" conaffinity="0" mass="0"
            {contact}/>
    </default>
    <default class="terrain">
      <geom contype="0" conaffinity="1" {contact}/>
    </default>
  </default>
  <worldbody>
{ground}
{body}
  </worldbody>
  <actuator>
{_actuators(robot, servo, c)}
  </actuator>
</mujoco>
"""
