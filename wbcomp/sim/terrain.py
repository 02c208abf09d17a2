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
from ._fast import ZERO as _ZERO
from ._fast import count_nonzero as _count_nonzero
from ._fast import scalar as _scalar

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
    """Vectorised geometric queries on a :class:`TerrainConfig`.

    Args:
        config: The terrain description.
    """

    def __init__(self, config: TerrainConfig | None = None) -> None:
        self.config = config if config is not None else TerrainConfig()
        boxes = self.config.boxes
        self._ground = float(self.config.ground_height)
        self._ground0 = _scalar(self._ground)  # as a 0-d array (see wbcomp.sim._fast)
        self._n_boxes = len(boxes)
        self._cx = np.array([b.center[0] for b in boxes], dtype=float)
        self._cy = np.array([b.center[1] for b in boxes], dtype=float)
        self._hx = np.array([0.5 * b.size[0] for b in boxes], dtype=float)
        self._hy = np.array([0.5 * b.size[1] for b in boxes], dtype=float)
        self._top = self._ground + np.array([b.height for b in boxes], dtype=float)
        self._side = bool(self.config.side_faces)
        self._up: dict[int, np.ndarray] = {}  # point count -> read-only +z normals

    def _up_normals(self, n: int) -> np.ndarray:
        """A read-only (3, n) array of +z normals, made once per point count."""
        up = self._up.get(n)
        if up is None:
            up = np.zeros((3, n))
            up[2] = 1.0
            up.flags.writeable = False
            self._up[n] = up
        return up

    @property
    def max_height(self) -> float:
        """Highest terrain point [m] (ground or a box top)."""
        return float(max(self._ground, *self._top)) if self._n_boxes else self._ground

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Terrain top height [m] under the points ``(x, y)`` (arrays of equal shape)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        h = np.full(np.broadcast(x, y).shape, self._ground)
        if self._n_boxes:
            inside = (np.abs(x[..., None] - self._cx) < self._hx) & (
                np.abs(y[..., None] - self._cy) < self._hy
            )
            tops = np.where(inside, self._top, self._ground)
            h = np.maximum(h, tops.max(axis=-1))
        return h

    @property
    def flat(self) -> bool:
        """Whether the terrain is the bare ground (every normal is +z)."""
        return self._n_boxes == 0

    def penetration(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Penetration depth and outward normal of the terrain at each point.

        Args:
            points: (n, 3) [m] world positions.

        Returns:
            ``(depth, normal)``: depth (n,) [m], positive inside the terrain (negative
            values are clearances above the ground, meaningful only outside boxes), and
            unit outward normals (n, 3).
        """
        depth, normal = self.penetration_columns(np.ascontiguousarray(np.asarray(points).T))
        if normal is None:
            normal = np.zeros((depth.size, 3))
            normal[:, 2] = 1.0
            return depth, normal
        return depth, normal.T.copy()

    def penetration_columns(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """:meth:`penetration` on points stored as columns (the simulator's layout).

        Args:
            points: (3, n) [m] world positions, one point per column.

        Returns:
            ``(depth (n,), normal (3, n))``; ``normal`` (read-only when no point is in
            a box: a shared array of +z normals) is ``None`` on flat terrain,
            meaning +z everywhere.
        """
        z = points[2]
        depth = self._ground0 - z
        if not self._n_boxes:
            return depth, None
        x = points[0]
        y = points[1]
        dx = x[:, None] - self._cx
        side_x = self._hx - np.abs(dx)
        in_x = side_x > _ZERO
        if not _count_nonzero(in_x):  # no point over a box's x range: the ground only
            return depth, self._up_normals(points.shape[1])
        dy = y[:, None] - self._cy
        side_y = self._hy - np.abs(dy)
        top = self._top - z[:, None]
        inside = in_x & (side_y > _ZERO) & (top > _ZERO)
        if not _count_nonzero(inside):  # no point in a box: the ground everywhere
            return depth, self._up_normals(points.shape[1])
        if self._side:
            box_depth = np.minimum(top, np.minimum(side_x, side_y))
        else:
            box_depth = top
        box_depth = np.where(inside, box_depth, -np.inf)
        best = np.argmax(box_depth, axis=1)
        rows = np.arange(z.shape[0])
        d_box = box_depth[rows, best]
        use_box = d_box > depth
        normal = np.zeros_like(points)
        normal[2] = 1.0
        if not _count_nonzero(use_box):
            return depth, normal
        depth = np.where(use_box, d_box, depth)
        if self._side:
            sx = side_x[rows, best]
            sy = side_y[rows, best]
            tp = top[rows, best]
            on_x = use_box & (sx < tp) & (sx <= sy)
            on_y = use_box & (sy < tp) & (sy < sx)
            normal[2, on_x] = 0.0
            normal[0, on_x] = np.sign(dx[rows, best][on_x])
            normal[2, on_y] = 0.0
            normal[1, on_y] = np.sign(dy[rows, best][on_y])
        return depth, normal
