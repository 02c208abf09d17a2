"""The contact points of the built-in simulator: the kernels' point and plate arrays.

Every contact point of every contact body is a column of the per-point array ``P``
(parameters and state, rows in :mod:`wbcomp.sim._kernels`) and of its integer companion
``PI``; a sole with plate contacts (``contact.plates``) has ``contact.plate_slots`` more
columns, the slots that hold terrain features reaching through its face
(:func:`~wbcomp.sim._kernels.plate_slots`).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import _kernels as _k
from ..contact import ContactConfig
from ..plates import plate_row, sole_corners, sole_penetrations

if TYPE_CHECKING:
    from ..simulator import ContactSimulator


def contact_bodies(
    robot: Any, config: ContactConfig, flat: bool
) -> tuple[tuple[str, ...], tuple[Any, ...]]:
    """``(plate bodies, contact bodies)``: the soles with plate slots, and every body.

    A sole with plate contacts (``config.plates``, on terrain with boxes) gets
    ``config.plate_slots`` more points (the slots, at its origin until they hold a feature).
    """
    plates = () if flat or not config.plates else tuple(sole_corners(robot))
    bodies = tuple(
        dataclasses.replace(b, points=np.vstack([b.points, np.zeros((config.plate_slots, 3))]))
        if b.name in plates
        else b
        for b in robot.contact_bodies
    )
    return plates, bodies


def setup_points(sim: ContactSimulator) -> None:
    """The per-point array ``P`` (parameters, state) and its integer companion ``PI``."""
    contact, model, h = sim.contact, sim.model, sim._h
    n = contact.n_points
    P = contact.point_array(h)
    PI = np.zeros((3, n), dtype=np.int64)
    PI[_k.BODY] = contact.body_index
    PI[_k.ACTIVE] = 1
    for b, body in enumerate(sim._contact_bodies):
        frame = model.frames[sim._body_fids[b]]
        sel = contact.body_index == b
        pts = np.asarray(body.points, dtype=float).reshape(-1, 3).T
        rot, pos = frame.placement.rotation, frame.placement.translation
        P[_k.LOC : _k.LOC + 3, sel] = rot @ pts + pos[:, None]  # in the parent joint
        PI[_k.JOINT, sel] = int(frame.parentJoint)
    starts = np.flatnonzero(np.diff(contact.body_index, prepend=-1))
    sim._body_starts = np.ascontiguousarray(starts, dtype=np.int64)
    sim._setup_plates(P, starts)
    sim._kP, sim._kPI = P, PI
    contact.anchors = P[_k.ANC : _k.ANC + 3]  # (the model's anchors are the kernel's)
    sim._f = P[_k.FORCE : _k.FORCE + 3]
    sim._points = P[_k.PTS : _k.PTS + 3]
    sim._fn = P[_k.FN]
    sim._depth = P[_k.DEPTH]
    sim._normal = None if sim._flat else P[_k.NORMAL : _k.NORMAL + 3]
    sim._threshold = float(sim.terrain.max_height + sim.config.activation_margin)


def setup_plates(sim: ContactSimulator, P: np.ndarray, starts: np.ndarray) -> None:
    """The plate array ``PL`` of the soles' slots, and the mask of the robot's own points."""
    cfg, model = sim.config.contact, sim.model
    corners = sole_corners(sim.robot)
    rows = []
    own = np.ones(P.shape[1], dtype=bool)
    for b, body in enumerate(sim._contact_bodies):
        if body.name not in sim._plate_bodies:
            continue
        hi = int(starts[b + 1]) if b + 1 < len(starts) else P.shape[1]
        lo = hi - cfg.plate_slots
        own[lo:hi] = False
        frame = model.frames[sim._body_fids[b]]
        local = corners[body.name][1] @ frame.placement.rotation.T + frame.placement.translation
        own_k, own_c = P[_k.K_N, starts[b] : lo], P[_k.C_N, starts[b] : lo]
        joint = int(frame.parentJoint)
        rows.append(plate_row(local, joint, (lo, hi), (own_k, own_c), cfg, sim._h))
    sim._kPL = np.array(rows).reshape(-1, _k.N_PLCOLS)
    sim._own = own
    P[_k.FEAT] = -1.0


def update_active(sim: ContactSimulator) -> None:
    """Every contact point at q; the bodies close enough to the terrain to touch it."""
    _k.update_active(sim._kP, sim._kPI, sim.kin.oR, sim.kin.op, sim._body_starts, sim._threshold)


def contact_state(sim: ContactSimulator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-point contact data of the last substep.

    A sole's plate contacts (``contact.plates``) are binned to its nearest own point:
    the per-body sums are exact, their split among the points is a binning.

    Returns:
        ``(points (n, 3) [m], forces (n, 3) [N], depth (n,) [m])`` in world frame,
        the robot's points stacked body after body (``robot.contact_bodies``).
    """
    own = sim._own
    points, forces = sim._points.T[own], sim._f.T[own].copy()
    depth = sim._depth[own].copy()
    if not own.all():
        body = sim.contact.body_index
        slots = np.flatnonzero(~own & (sim._depth > 0.0))
        ids = np.flatnonzero(own)
        for c in slots:
            mine = np.flatnonzero(body[ids] == body[c])
            k = mine[np.argmin(np.linalg.norm(points[mine] - sim._points[:, c], axis=1))]
            forces[k] += sim._f[:, c]
            depth[k] = max(depth[k], sim._depth[c])
    return points.copy(), forces, depth


def with_plates(sim: ContactSimulator, depth_body: list[float]) -> list[float]:
    """Per-body depths [m], a sole's raised to the terrain's depth through its plate."""
    poses = {
        r: (sim._role_rot[u], sim._role_pos[:, u])
        for u, r in enumerate(sim._roles)
        if r in ("l_sole", "r_sole")
    }
    plates = sole_penetrations(sim.terrain, sim._sole_corners, poses)
    names = sim._body_names
    return [max(d, plates.get(n, 0.0)) for n, d in zip(names, depth_body, strict=True)]


def body_wrenches(sim: ContactSimulator) -> tuple[np.ndarray, np.ndarray]:
    """Contact force (n_bodies, 3) [N] and moment about the world origin [N·m] per body."""
    force = sim._body_force.T.copy()
    moment = sim._body_moment.T + np.cross(sim._body_com, force)
    return force, moment
