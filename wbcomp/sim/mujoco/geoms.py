"""The robot's contact geoms in the MuJoCo model: plates, sole ribs and spheres.

``sim.mujoco.sole: plate`` (the default): each contact body whose points lie in one plane
(the soles, the knee and chest pads) touches the terrain with one box geom, a rigid plate:

* a sole's plate is the sole rectangle of the robot description (``robot.sole``), a
  pad's the rectangle its points span;
* the plate's outer face lies in the points' plane, and the plate extends
  ``plate_thickness`` into the body (towards the body's parent joint);
* box–box and box–plane contacts find where terrain meets the face, its edges and its
  corners, so no terrain feature passes between the old contact points.

**Sole ribs** (``sole_ribs``, default 3 lengthwise and 1 crosswise). MuJoCo's box–box
collider (a separating-axis test) resolves a plate lying across a box edge with a single
contact whenever the edge and the plate are not exactly parallel: the whole load then sits
at one end of the edge line, and the next step, as the sole rolls by a fraction of a degree,
at the other end or at both (seen on ``walk_uneven``: the centre of pressure of the sole on
the box edge jumping 16 cm across the sole from one control period to the next). Each sole
therefore carries capsules of radius ``rib_radius`` on its face, their bottoms in the
sole plane: ``n`` lengthwise (along the sole's x axis, spread across its width) and ``m``
crosswise (along y, spread along its length), each reaching the sole's outline. A capsule
crossing a box edge touches it at the crossing, with the depth there, so an edge under
the sole is held at every rib it crosses and its centre of pressure moves continuously as
the sole rolls; on a plane or a box top each rib touches at both ends (3 + 1 ribs: 8
contacts, about the 3 × 3 points of the robot description). The sole's plate sits
``plate_recess`` behind the ribs' bottoms: it carries what rises between the ribs (a block
under the sole's centre, a box corner) and bounds how far terrain reaches through the sole.

A body whose points are not coplanar (the hands' spherical gloves) keeps one sphere per
point, as does every body with ``sole: points``: a sphere of radius ``sphere_radius`` sits
on each point, its centre ``r`` along the contact frame's z axis.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .config import MujocoConfig

__all__ = ["ContactGeom", "contact_geoms"]


@dataclass(frozen=True)
class ContactGeom:
    """One contact geom, placed in its parent joint's body.

    Attributes:
        name: Geom name (``<body>_plate`` or ``<body>_<k>``).
        body: Index of its contact body in ``robot.contact_bodies``.
        joint: Pinocchio index of the parent joint (the MuJoCo body it is attached to).
        kind: ``"box"``, ``"capsule"`` or ``"sphere"``.
        pos: (3,) [m] geom centre in the joint frame.
        rot: (3, 3) rotation of the geom frame in the joint frame (a capsule's axis: z).
        size: MuJoCo size: box half-extents (3,) [m], capsule (radius, half-length of
            its axis) [m] or the sphere radius (1,) [m].
        offset: (3,) [m] reference point (plate face centre, rib bottom or contact point)
            minus the geom centre, in the geom frame.
    """

    name: str
    body: int
    joint: int
    kind: str
    pos: np.ndarray
    rot: np.ndarray
    size: np.ndarray
    offset: np.ndarray


def _plane(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """``(centroid, basis)`` of coplanar points (basis rows: u, v, normal), else ``None``."""
    if points.shape[0] < 3:
        return None
    centroid = points.mean(axis=0)
    _, s, vt = np.linalg.svd(points - centroid)
    if s[1] < 1e-6 or s[2] > 1e-9:
        return None
    basis = vt.copy()
    basis[2] = np.cross(basis[0], basis[1])
    return centroid, basis


def _sole_side(robot: Any, body: Any) -> str | None:
    frames = robot.frames
    if body.frame == frames.l_sole:
        return "left"
    if body.frame == frames.r_sole:
        return "right"
    return None


def _plate(
    robot: Any, b: int, body: Any, thickness: float, recess: float = 0.0
) -> ContactGeom | None:
    """The plate of a coplanar contact body (module docstring), else ``None``.

    ``recess`` [m]: the plate's face lies that far behind the contact plane, into the body.
    """
    frame = robot.model.frames[robot.model.getFrameId(body.frame)]
    pts = np.asarray(body.points, dtype=float).reshape(-1, 3)
    side = _sole_side(robot, body)
    if side is not None:
        x0, x1, y0, y1 = robot.sole.bounds(side)
        centroid, basis = np.zeros(3), np.eye(3)
        lo, hi = np.array([x0, y0]), np.array([x1, y1])
    else:
        plane = _plane(pts)
        if plane is None:
            return None
        centroid, basis = plane
        uv = (pts - centroid) @ basis[:2].T
        lo, hi = uv.min(axis=0), uv.max(axis=0)
    rot_fj, t_fj = frame.placement.rotation, frame.placement.translation
    inward = basis[2] if float(basis[2] @ (-rot_fj.T @ t_fj - centroid)) > 0 else -basis[2]
    axes = np.array([basis[0], np.cross(inward, basis[0]), inward])  # rows, right-handed
    half = np.array([0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]), 0.5 * thickness])
    mid_uv = 0.5 * (lo + hi)
    face = centroid + mid_uv[0] * basis[0] + mid_uv[1] * basis[1]
    centre = face + (half[2] + recess) * inward
    return ContactGeom(
        name=f"{body.name}_plate",
        body=b,
        joint=int(frame.parentJoint),
        kind="box",
        pos=rot_fj @ centre + t_fj,
        rot=rot_fj @ axes.T,
        size=half,
        offset=np.array([0.0, 0.0, -half[2]]),
    )


def _ribs(
    plate: ContactGeom, name: str, counts: tuple[int, int], radius: float
) -> list[ContactGeom]:
    """The capsules on the face of a sole's plate (module docstring).

    Args:
        plate: The sole's plate (its face in the contact plane, not recessed).
        name: Contact body name.
        counts: (lengthwise, crosswise) number of ribs.
        radius: [m] capsule radius.
    """
    u, v, inward = plate.rot.T  # the plate's axes in the joint frame
    face = plate.pos - plate.size[2] * inward
    half_u, half_v = plate.size[0], plate.size[1]
    lines = [(u, half_u, v * c) for c in _spread(half_v, radius, counts[0])]
    lines += [(v, half_v, u * c) for c in _spread(half_u, radius, counts[1])]
    out = []
    for k, (axis, half_length, across) in enumerate(lines):
        rot = np.column_stack([-inward, np.cross(axis, -inward), axis])  # x: out, z: axis
        out.append(
            ContactGeom(
                name=f"{name}_rib_{k}",
                body=plate.body,
                joint=plate.joint,
                kind="capsule",
                pos=face + across + radius * inward,
                rot=rot,
                size=np.array([radius, half_length - radius]),
                offset=np.array([radius, 0.0, 0.0]),
            )
        )
    return out


def _spread(half: float, radius: float, n: int) -> np.ndarray:
    """(n,) [m] offsets of ``n`` ribs across a face of half-width ``half``, edge to edge."""
    if n == 1:
        return np.zeros(1)
    return np.linspace(-half + radius, half - radius, n)


def _sole(robot: Any, b: int, body: Any, config: MujocoConfig) -> list[ContactGeom]:
    """A sole's geoms: its plate, recessed behind its ribs (module docstring)."""
    thickness = config.plate_thickness
    plate = _plate(robot, b, body, thickness)
    assert plate is not None  # a sole is its rectangle, always planar
    if not any(config.sole_ribs):
        return [plate]
    recessed = _plate(robot, b, body, thickness, config.plate_recess)
    assert recessed is not None
    return [recessed, *_ribs(plate, body.name, config.sole_ribs, config.rib_radius)]


def _spheres(robot: Any, b: int, body: Any, radius: float) -> list[ContactGeom]:
    frame = robot.model.frames[robot.model.getFrameId(body.frame)]
    rot, trans = frame.placement.rotation, frame.placement.translation
    pts = np.asarray(body.points, dtype=float).reshape(-1, 3)
    centres = pts @ rot.T + trans + radius * rot[:, 2]
    return [
        ContactGeom(
            name=f"{body.name}_{k}",
            body=b,
            joint=int(frame.parentJoint),
            kind="sphere",
            pos=c,
            rot=np.eye(3),
            size=np.array([radius]),
            offset=-radius * rot[:, 2],
        )
        for k, c in enumerate(centres)
    ]


def contact_geoms(robot: Any, config: MujocoConfig) -> list[ContactGeom]:
    """The contact geoms of ``robot`` (plates, ribs or spheres, module docstring), body by body."""
    out: list[ContactGeom] = []
    for b, body in enumerate(robot.contact_bodies):
        if config.sole == "plate" and _sole_side(robot, body) is not None:
            out.extend(_sole(robot, b, body, config))
            continue
        plate = _plate(robot, b, body, config.plate_thickness) if config.sole == "plate" else None
        out.extend([plate] if plate is not None else _spheres(robot, b, body, config.sphere_radius))
    return out
