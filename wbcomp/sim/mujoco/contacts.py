"""MuJoCo's contacts read back per contact point and per contact body.

MuJoCo reports one contact per touching (sphere, terrain geom) pair: its position, its
frame (first row: the normal, pointing from ``geom1`` to ``geom2``) and, through
``mj_contactForce``, the force in that frame that ``geom1`` exerts on ``geom2``. A
sphere may touch two terrain geoms at once (a box edge and the ground); its forces add.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["ContactReading", "read_contacts"]


@dataclass(frozen=True)
class ContactReading:
    """The contact forces on the robot, per contact point (spheres in body order).

    Attributes:
        points: (n, 3) [m] world position of each contact point (sphere bottom, see
            :mod:`wbcomp.sim.mujoco.model`).
        forces: (n, 3) [N] world force of the terrain on each sphere.
        torques: (n, 3) [N·m] world pure torque on each sphere (torsional and rolling
            friction; zero with ``condim`` 3).
        normal_forces: (n,) [N] normal force on each sphere (>= 0).
        contact_points: (n, 3) [m] normal-force-weighted mean contact position of each
            sphere (its point where it carries no force).
        depth: (n,) [m] penetration of each sphere (> 0 inside the terrain); where it
            touches nothing, minus the clearance of its point above the terrain.
    """

    points: np.ndarray
    forces: np.ndarray
    torques: np.ndarray
    normal_forces: np.ndarray
    contact_points: np.ndarray
    depth: np.ndarray


def read_contacts(
    mj: Any,
    model: Any,
    data: Any,
    point_of_geom: np.ndarray,
    offsets: np.ndarray,
    terrain: Any,
) -> ContactReading:
    """The :class:`ContactReading` of ``data`` (the contacts of MuJoCo's last step).

    Args:
        mj: The ``mujoco`` module.
        model: ``MjModel``.
        data: ``MjData``.
        point_of_geom: (ngeom,) contact point index of each geom, −1 for the terrain.
        offsets: (n, 3) [m] point minus sphere centre, in the sphere's geom frame.
        terrain: The :class:`~wbcomp.sim.terrain.Terrain` (the clearance of the points
            that touch nothing).
    """
    geom_ids = np.flatnonzero(point_of_geom >= 0)
    order = point_of_geom[geom_ids]
    n = offsets.shape[0]
    points = np.empty((n, 3))
    rot = data.geom_xmat[geom_ids].reshape(-1, 3, 3)
    points[order] = data.geom_xpos[geom_ids] + np.einsum("nij,nj->ni", rot, offsets[order])
    ncon = int(data.ncon)
    forces = np.zeros((n, 3))
    torques = np.zeros((n, 3))
    normal = np.zeros(n)
    weighted = np.zeros((n, 3))
    depth = np.minimum(terrain.penetration(points)[0], 0.0)
    if ncon:
        con = data.contact
        geom = con.geom[:ncon]
        robot2 = point_of_geom[geom[:, 1]] >= 0
        k = np.where(robot2, point_of_geom[geom[:, 1]], point_of_geom[geom[:, 0]])
        sign = np.where(robot2, 1.0, -1.0)[:, None]
        local = _local_wrenches(mj, model, data, ncon)
        frame = con.frame[:ncon].reshape(-1, 3, 3)  # rows: normal, tangent 1, tangent 2
        np.add.at(forces, k, sign * np.einsum("nji,nj->ni", frame, local[:, :3]))
        np.add.at(torques, k, sign * np.einsum("nji,nj->ni", frame, local[:, 3:]))
        fn = np.maximum(local[:, 0], 0.0)
        np.add.at(normal, k, fn)
        np.add.at(weighted, k, fn[:, None] * con.pos[:ncon])
        touched = np.unique(k)
        depth[touched] = -np.inf
        np.maximum.at(depth, k, -con.dist[:ncon])
    carrying = normal > 0.0
    contact_points = points.copy()
    contact_points[carrying] = weighted[carrying] / normal[carrying, None]
    return ContactReading(points, forces, torques, normal, contact_points, depth)


def _local_wrenches(mj: Any, model: Any, data: Any, ncon: int) -> np.ndarray:
    """(ncon, 6) force and torque of each contact in its contact frame (``geom1`` on ``geom2``).

    Elliptic cones store exactly these components in ``efc_force`` (normal first); the
    pyramidal ones are converted by ``mj_contactForce``.
    """
    out = np.zeros((ncon, 6))
    con = data.contact
    if int(model.opt.cone) == int(mj.mjtCone.mjCONE_ELLIPTIC):
        adr, dim = con.efc_address[:ncon], con.dim[:ncon]
        for d in np.unique(dim):
            rows = np.flatnonzero((dim == d) & (adr >= 0))
            idx = adr[rows, None] + np.arange(d)
            out[rows, :d] = data.efc_force[idx]
        return out
    for i in range(ncon):
        if con.efc_address[i] >= 0:
            mj.mj_contactForce(model, data, i, out[i])
    return out
