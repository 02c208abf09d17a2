"""Terrain: flat ground plus axis-aligned boxes the controller is not told about.

The simulator asks one question, for all contact points at once: how deep is each point
inside the terrain and along which outward normal (:meth:`Terrain.penetration`). A box
stands on the ground; its top face pushes points up, and (optionally) its four side faces
push points out sideways, so a toe walking into an obstacle is stopped instead of being
lifted onto it. Inside a box the face of least penetration wins; where boxes overlap the
one giving the largest penetration wins.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

import numpy as np

from ..config import ConfigBase, Positive
from . import _kernels as _k

__all__ = ["BoxConfig", "Terrain", "TerrainConfig"]


@dataclass(frozen=True)
class BoxConfig(ConfigBase):
    """An axis-aligned box standing on the ground.

    Attributes:
        center: (x, y) [m] centre of the box footprint.
        size: (length along x, width along y) [m].
        height: [m] of the top face above the ground.
    """

    center: tuple[float, float] = (0.0, 0.0)
    size: Annotated[tuple[float, float], Positive] = (0.1, 0.1)
    height: Annotated[float, Positive] = 0.025


@dataclass(frozen=True)
class TerrainConfig(ConfigBase):
    """Flat ground and boxes.

    Attributes:
        ground_height: [m] height of the flat ground.
        boxes: Obstacles standing on the ground.
        side_faces: Box side faces push points out sideways (else only top faces act).
    """

    ground_height: float = 0.0
    boxes: tuple[BoxConfig, ...] = ()
    side_faces: bool = True


class Terrain:
    """Geometric queries on a :class:`TerrainConfig`.

    The penetration law is compiled (``_terrain`` in :mod:`wbcomp.sim._kernels`, run by
    the simulator on all contact points at once); this object holds the boxes.

    Args:
        config: The terrain description.

    Attributes:
        boxes: (5, n_boxes) the boxes as the kernels read them: centre x, centre y [m],
            half length, half width [m], top height [m].
    """

    def __init__(self, config: TerrainConfig | None = None) -> None:
        self.config = config if config is not None else TerrainConfig()
        boxes = self.config.boxes
        self._ground = float(self.config.ground_height)
        self.boxes = np.zeros((5, len(boxes)))
        for j, box in enumerate(boxes):
            top = self._ground + box.height
            self.boxes[:, j] = (
                box.center[0],
                box.center[1],
                0.5 * box.size[0],
                0.5 * box.size[1],
                top,
            )

    @property
    def max_height(self) -> float:
        """Highest terrain point [m] (ground or a box top)."""
        return float(max([self._ground, *self.boxes[_k.B_TOP].tolist()]))

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Terrain top height [m] under the points ``(x, y)`` (arrays of equal shape)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        h = np.full(np.broadcast(x, y).shape, self._ground)
        if self.boxes.shape[1]:
            cx, cy, hx, hy, top = self.boxes
            inside = (np.abs(x[..., None] - cx) < hx) & (np.abs(y[..., None] - cy) < hy)
            h = np.maximum(h, np.where(inside, top, self._ground).max(axis=-1))
        return h

    @property
    def flat(self) -> bool:
        """Whether the terrain is the bare ground (every normal is +z)."""
        return self.boxes.shape[1] == 0

    def penetration(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Penetration depth and outward normal of the terrain at each point.

        Args:
            points: (n, 3) [m] world positions.

        Returns:
            ``(depth, normal)``: depth (n,) [m], positive inside the terrain (negative
            values are clearances above the ground, meaningful only outside boxes), and
            unit outward normals (n, 3).
        """
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        P = np.zeros((_k.N_PROWS, points.shape[0]))
        P[_k.PTS : _k.PTS + 3] = points.T
        _k.penetration(P, self.boxes, self._ground, bool(self.config.side_faces))
        return P[_k.DEPTH].copy(), P[_k.NORMAL : _k.NORMAL + 3].T.copy()
