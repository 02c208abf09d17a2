"""The soles as plates: how deep the terrain reaches through a sole's rectangle.

A sole is a rigid plate, the sole rectangle of the robot description (``robot.sole``)
in its sole frame. Whatever its contact model, no terrain should pass through it:
:func:`sole_penetrations` measures, from the sole frames' poses, the largest depth of the
ground and of every box top through each sole's face (``plate_penetration`` in
:mod:`wbcomp.sim._kernels`: the vertices of each box top over the plate, where the depth
is largest). Both plants report it in their ground truth (the soles' entries of
``penetration_by_body``), so a block rising between a sole's contact points shows.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _kernels as _k
from .terrain import Terrain

__all__ = ["sole_corners", "sole_penetrations"]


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
