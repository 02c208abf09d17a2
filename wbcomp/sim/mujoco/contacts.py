"""MuJoCo's contacts read back per contact, per contact geom and per contact body.

MuJoCo reports one or more contacts per touching (robot geom, terrain geom) pair (a
sphere one, a plate up to 8 on a box and 4 on a plane): their positions, their frames
(first row: the normal, pointing from ``geom1`` to ``geom2``) and the force in that frame
that ``geom1`` exerts on ``geom2``. The geom's readings are the sums over its contacts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["ContactReading", "read_contacts"]


@dataclass(frozen=True)
class ContactReading:
    """The contact forces on the robot, per contact geom (in body order) and per contact.

    Attributes:
        points: (n, 3) [m] world position of each geom's reference point (a sphere's
            bottom, a plate's face centre, see :mod:`wbcomp.sim.mujoco.geoms`).
        forces: (n, 3) [N] world force of the terrain on each geom.
        torques: (n, 3) [N·m] world pure torque on each geom (torsional and rolling
            friction; zero with ``condim`` 3).
        normal_forces: (n,) [N] normal force on each geom (>= 0).
        contact_points: (n, 3) [m] normal-force-weighted mean contact position of each
            geom (its reference point where it carries no force).
        depth: (n,) [m] penetration of each geom (> 0 inside the terrain); where it
            touches nothing, minus the clearance of its reference point.
        contact_geom: (m,) geom index (row of the arrays above) of each contact.
        contact_pos: (m, 3) [m] world position of each contact.
        contact_force: (m, 3) [N] world force of the terrain on the robot at each contact.
        contact_torque: (m, 3) [N·m] world pure torque of each contact.
        contact_depth: (m,) [m] penetration of each contact (minus MuJoCo's distance).
    """

    points: np.ndarray
    forces: np.ndarray
    torques: np.ndarray
    normal_forces: np.ndarray
    contact_points: np.ndarray
    depth: np.ndarray
    contact_geom: np.ndarray
    contact_pos: np.ndarray
    contact_force: np.ndarray
    contact_torque: np.ndarray
    contact_depth: np.ndarray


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
        point_of_geom: (ngeom,) contact geom index (row) of each geom, −1 for the terrain.
        offsets: (n, 3) [m] reference point minus geom centre, in the geom frame.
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
    k = np.zeros(0, dtype=int)
    f_world = t_world = np.zeros((0, 3))
    pos = np.zeros((0, 3))
    dist = np.zeros(0)
    if ncon:
        con = data.contact
        k, local, f_world, t_world = _world_wrenches(mj, model, data, point_of_geom, ncon)
        pos = con.pos[:ncon].copy()
        dist = -con.dist[:ncon].copy()
        np.add.at(forces, k, f_world)
        np.add.at(torques, k, t_world)
        fn = np.maximum(local[:, 0], 0.0)
        np.add.at(normal, k, fn)
        np.add.at(weighted, k, fn[:, None] * pos)
        touched = np.unique(k)
        depth[touched] = -np.inf
        np.maximum.at(depth, k, dist)
    carrying = normal > 0.0
    contact_points = points.copy()
    contact_points[carrying] = weighted[carrying] / normal[carrying, None]
    return ContactReading(
        points, forces, torques, normal, contact_points, depth, k, pos, f_world, t_world, dist
    )


def _world_wrenches(
    mj: Any, model: Any, data: Any, point_of_geom: np.ndarray, ncon: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per contact: its geom row, local wrench, world force and torque on the robot."""
    con = data.contact
    geom = con.geom[:ncon]
    robot2 = point_of_geom[geom[:, 1]] >= 0
    k = np.where(robot2, point_of_geom[geom[:, 1]], point_of_geom[geom[:, 0]])
    sign = np.where(robot2, 1.0, -1.0)[:, None]
    local = _local_wrenches(mj, model, data, ncon)
    frame = con.frame[:ncon].reshape(-1, 3, 3)  # rows: normal, tangent 1, tangent 2
    f_world = sign * np.einsum("nji,nj->ni", frame, local[:, :3])
    t_world = sign * np.einsum("nji,nj->ni", frame, local[:, 3:])
    return k, local, f_world, t_world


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
