"""The soles as plates: how deep the terrain reaches through a sole's rectangle.

A sole is a rigid plate, the sole rectangle of the robot description (``robot.sole``)
in its sole frame. Whatever its contact model, no terrain should pass through it:
:func:`sole_penetrations` measures, from the sole frames' poses, the largest depth of the
ground and of every box top through each sole's face (``plate_penetration`` in
:mod:`wbcomp.sim._kernels`: the vertices of each box top over the plate, where the depth
is largest, or the overlap of the box's and the plate's top views where that is less: a
sole pressed against a box's side over a sliver of its top view is that far into the
box, whatever the box's height). Both plants report it in their ground truth (the soles'
entries of ``penetration_by_body``), so a block rising between a sole's contact points
shows.

In the built-in plant the plate is also a contact model (``sim.contact.plates``,
``plate_slots`` in :mod:`wbcomp.sim._kernels`): each box-top corner or edge crossing
reaching through a sole becomes a contact point of it, by default with one own point's
stiffness. Opt-in (``plate_line_ratio`` > 0, ``plate_share``; off by default, see
:class:`~wbcomp.sim.contact.ContactConfig`), its stiffness follows the contact's
extent, not the number of points that happen to lie on it: a terrain edge under the sole
is a line contact, the sole a line foundation along it of stiffness

    k_l = plate_line_ratio × K_flat / w      [N/m²] per metre of edge

(``K_flat`` [N/m] the sole's flat stiffness, the sum of its own points', ``w`` [m] its
width, so with ratio 1 an edge across the whole sole is as stiff as the sole flat on the
ground: a rigid plate whose compliance does not depend on what it stands on). The part
of an edge reaching through the sole, of length ``L`` [m], is lumped at its two ends,
``k_l L / 2`` each (the trapezoidal rule: the foundation's exact force when the depth is
affine along the edge; only the penetrating part when one end is out). Each end adds a
point stiffness, ``plate_point_ratio`` × one own point's (a box corner clipping the sole
over a few millimetres of edge is still a point contact). Damping and the stick spring
keep the sole's own ratios to the stiffness (:func:`plate_row`), so the contact's time
constant, and with it the substep it needs, does not change with its stiffness.

The sole's own points follow the same rule against faces (``plate_share``): those in
contact share the sole's flat stiffness ``K_flat`` by depth, point ``i`` of depth
``d_i > 0`` getting ``min(K_flat d_i / Σ d_j, plate_share_max k)`` (``k`` [N/m] one own
point's). Flat on a face each of the ``n`` points has ``K_flat / n``, the robot's own
per-point value, so the sole's stiffness on flat ground is unchanged; rolled onto one
edge the few points there carry the whole ``K_flat`` (the total force
``K_flat Σ d_i² / Σ d_j``, continuous as points come into contact), where fixed
per-point springs would carry a third of it on an edge. No point takes more than
``plate_share_max`` own points' stiffness (3: an edge of the 3 × 3 grid carries the
whole ``K_flat``, a lone corner a third of it): a lone corner carrying the whole
``K_flat``, and with it the whole sole's damper, met the ground at a fall's 7 m/s with
60 kN and drove the torque-saturated solve of the fallen robot to diverge. Like the
slots, this acts on terrain with boxes; on flat terrain the simulator's flat-ground
path keeps the fixed per-point springs.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _kernels as _k
from .terrain import Terrain

__all__ = ["line_stiffness", "plate_row", "sole_corners", "sole_penetrations"]


def sole_corners(robot: Any) -> dict[str, tuple[str, np.ndarray]]:
    """Contact body name -> (frame role, (4, 3) [m] sole corners in the sole frame)."""
    out = {}
    for body in robot.contact_bodies:
        for side, role in (("left", "l_sole"), ("right", "r_sole")):
            if body.frame == getattr(robot.frames, role):
                out[body.name] = (role, robot.sole.corners(side))
    return out


def sole_penetrations(
    terrain: Terrain,
    corners: dict[str, tuple[str, np.ndarray]],
    poses: dict[str, tuple[np.ndarray, np.ndarray]],
) -> dict[str, float]:
    """Body name -> largest depth [m] of the terrain through that sole plate (>= 0).

    Args:
        terrain: The terrain.
        corners: :func:`sole_corners` of the robot.
        poses: Frame role -> ``(R_world_sole (3, 3), p_world_sole (3,) [m])``.
    """
    out = {}
    ground = float(terrain.config.ground_height)
    for name, (role, local) in corners.items():
        rot, pos = poses[role]
        world = np.ascontiguousarray(local @ np.asarray(rot).T + np.asarray(pos))
        out[name] = float(_k.plate_penetration(world, terrain.boxes, ground))
    return out


def line_stiffness(corners: np.ndarray, own_stiffness: np.ndarray, ratio: float) -> float:
    """Stiffness [N/m²] per metre of terrain edge under a sole plate (module docstring).

    Args:
        corners: (4, 3) [m] the sole's corners, in order around it (any frame).
        own_stiffness: [N/m] normal stiffness of each of the sole's own points.
        ratio: ``sim.contact.plate_line_ratio``.

    Returns:
        ``ratio`` × the sole's flat stiffness (the sum of ``own_stiffness``) / its width
        (the shorter side): with ratio 1 a terrain edge across the whole sole is as stiff
        as the sole flat on the ground.
    """
    corners = np.asarray(corners, dtype=float)
    sides = np.linalg.norm(corners[[1, 3]] - corners[0], axis=1)
    return float(ratio * np.sum(own_stiffness) / np.min(sides))


def plate_row(
    corners: np.ndarray,
    joint: int,
    slots: tuple[int, int],
    own: tuple[np.ndarray, np.ndarray],
    config: Any,
    step: float,
) -> np.ndarray:
    """One row of the kernels' plate array ``PL`` (``N_PLCOLS`` in :mod:`~wbcomp.sim._kernels`).

    Args:
        corners: (4, 3) [m] the sole's corners in its parent joint's frame.
        joint: Index of that joint's placement in the kernels' ``rots``/``trans``.
        slots: ``(lo, hi)`` the sole's slot columns in the point array.
        own: ``(stiffness [N/m], damping [N·s/m])`` of the sole's own points.
        config: The contact configuration (:class:`~wbcomp.sim.contact.ContactConfig`).
        step: [s] the integration step of the slots' velocity gains.
    """
    stiffness, damping = (np.asarray(x, dtype=float) for x in own)
    row = np.zeros(_k.N_PLCOLS)
    row[_k.PL_JOINT] = joint
    row[_k.PL_LO], row[_k.PL_HI] = slots
    row[_k.PL_CORNERS : _k.PL_CORNERS + 12] = np.asarray(corners, dtype=float).ravel()
    row[_k.PL_DMAX], row[_k.PL_DRIFT] = config.plate_depth, config.plate_drift
    row[_k.PL_KLINE] = line_stiffness(corners, stiffness, config.plate_line_ratio)
    row[_k.PL_KPOINT] = config.plate_point_ratio * float(np.mean(stiffness))
    row[_k.PL_TAU] = float(np.sum(damping) / np.sum(stiffness))
    row[_k.PL_KT] = config.tangential_stiffness_ratio
    row[_k.PL_CT] = config.tangential_damping_ratio
    row[_k.PL_H] = step
    row[_k.PL_OWN] = slots[0] - stiffness.size
    row[_k.PL_KFLAT] = float(np.sum(stiffness)) if config.plate_share else 0.0
    row[_k.PL_KMAX] = config.plate_share_max * float(np.mean(stiffness))
    return row
