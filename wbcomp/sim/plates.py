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
reaching through a sole becomes a contact point of it (a slot), so a block between the
sole's own points carries it and an edge under it holds it along the edge's ends.

The sole is a rigid plate whose compliance lies behind its face (``plate_share``, on by
default): every contact of the sole in contact, its own grid points and its slots alike,
shares the sole's flat stiffness ``K_flat`` [N/m] (the sum of its own points') by depth,
contact ``i`` of depth ``d_i > 0`` getting

    k_i = K_flat d_i / Σ d_j      [N/m]

(at most ``plate_share_max`` own points' stiffness; no cap by default). Flat on a face
each of the ``n`` own points has ``K_flat / n``, the robot's own per-point value, so the
sole's stiffness on flat ground is unchanged; partly on a box (its front row and the two
crossings of the box edge) the five contacts share ``K_flat``; rolled onto one edge the
two crossings carry the whole ``K_flat`` (fixed per-point springs would carry two
points' worth, and the edge sank 3.5 mm under the robot on one foot); on one corner the
corner does. The total force ``K_flat Σ d_i² / Σ d_j`` is continuous as contacts come
and go, and never stiffer than the sole flat: a law that adds an edge's stiffness to the
points' (``plate_line_ratio``) makes a sole partly on a box up to twice as stiff as flat.
Each contact keeps a grid point's damping ratio: its damper is ``c (k_i / k)^½`` (``c``,
``k`` one own point's damper and spring; a viscoelastic pad whose loss is a fraction of
its stiffness per cycle), so a lone corner has 3 own points' damper. Dampers in a fixed
ratio to the share (``c k_i / k``, at most 3 own points') gave the blind touchdowns of
``walk_rough`` (seed 0) a per-tick peak of 2.3 kN where MuJoCo's is 1.0 kN, and one own
point's damper on every contact left a lone corner at a third of the damping ratio: with
either,
``walk_uneven``'s largest tilt changed by 20-60 % with a 4× finer substep. The stick
springs keep the sole's ratio to each contact's stiffness, their dampers to its damper.

Without ``plate_share`` each own point keeps the robot's per-point stiffness and a slot
takes one own point's (``plate_point_ratio``) plus, with ``plate_line_ratio`` > 0, the
line foundation of the terrain edges it lumps:

    k_l = plate_line_ratio × K_flat / w      [N/m²] per metre of edge

(``w`` [m] the sole's width), the part of an edge reaching through the sole, of length
``L`` [m], lumped at its two ends, ``k_l L / 2`` each (the trapezoidal rule: the
foundation's exact force when the depth is affine along the edge; only the penetrating
part when one end is out), the slot's damper in the sole's ratio to its stiffness.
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
    cap = config.plate_share_max
    row[_k.PL_KMAX] = np.sum(stiffness) if cap is None else cap * float(np.mean(stiffness))
    row[_k.PL_COWN] = float(np.mean(damping))
    return row
