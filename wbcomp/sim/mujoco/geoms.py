"""The robot's contact geoms in the MuJoCo model: plates and spheres.

``sim.mujoco.sole: plate`` (the default): each contact body whose points lie in one plane
(the soles, the knee and chest pads) touches the terrain with one box geom, a rigid plate:

* a sole's plate is the sole rectangle of the robot description (``robot.sole``), a
  pad's the rectangle its points span;
* the plate's outer face lies in the points' plane, and the plate extends
  ``plate_thickness`` into the body (towards the body's parent joint);
* box–box and box–plane contacts find where terrain meets the face, its edges and its
  corners, so no terrain feature passes between the old contact points.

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
        kind: ``"box"`` or ``"sphere"``.
        pos: (3,) [m] geom centre in the joint frame.
        rot: (3, 3) rotation of the geom frame in the joint frame.
        size: MuJoCo size: box half-extents (3,) [m] or the sphere radius (1,) [m].
        offset: (3,) [m] reference point (plate face centre or contact point) minus the
            geom centre, in the geom frame.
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


def _plate(robot: Any, b: int, body: Any, thickness: float) -> ContactGeom | None:
    """The plate of a coplanar contact body (module docstring), else ``None``."""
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
    centre = face + half[2] * inward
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
    """The contact geoms of ``robot`` (plates or spheres, module docstring), body by body."""
    out: list[ContactGeom] = []
    for b, body in enumerate(robot.contact_bodies):
        plate = _plate(robot, b, body, config.plate_thickness) if config.sole == "plate" else None
        out.extend([plate] if plate is not None else _spheres(robot, b, body, config.sphere_radius))
    return out
