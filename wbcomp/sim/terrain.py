"""Terrain: flat ground plus boxes (yawed, optionally tilted) the controller is not told about.

A box may be tilted about its own y axis (``slope``): its top face then rises along the
box's x axis, a rotated box (not a sheared one), so a ramp is a tilted box and both plants
build the same solid. A ramp (``ramps``: up a slope onto a plateau and, optionally, down
again) and a seeded rough field (``rough``: small blocks of random footprints, heights and
yaw angles) expand into boxes (:meth:`TerrainConfig.all_boxes`), so both plants build the
same boxes.

The simulator asks one question, for all contact points at once: how deep is each point
inside the terrain and along which outward normal (:meth:`Terrain.penetration`). A box
stands on the ground; its top face pushes points out along its normal (up, or up and
back on a tilted box), and (optionally) its four side faces push points out sideways, so
a toe walking into an obstacle is stopped instead of being lifted onto it. Inside a box
the face of least penetration wins; where boxes overlap the one giving the largest
penetration wins.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated

import numpy as np

from ..config import ConfigBase, NonNegative, Positive, Range, fail
from . import _kernels as _k

__all__ = ["MAX_SLOPE", "BoxConfig", "RampConfig", "RoughConfig", "Terrain", "TerrainConfig"]

#: [rad] steepest slope of a tilted box or ramp (20 degrees; wbcomp's estimate of the most a
#: walking humanoid's sole and friction cone take, the ramps of interest being a few degrees).
MAX_SLOPE = 0.35


@dataclass(frozen=True)
class BoxConfig(ConfigBase):
    """A box standing on the ground, yawed about the vertical and optionally tilted.

    A tilted box (``slope`` != 0) is the box rotated about its own y axis: its top face
    rises along the box's x axis with the slope, its end faces lean by the slope (they
    stay perpendicular to the top face), its long sides stay vertical. ``center`` and
    ``size`` are the top face's footprint (seen from above), ``height`` its height at the
    centre; the box reaches down into the ground.

    Attributes:
        center: (x, y) [m] centre of the box footprint.
        size: (length along the box's x, width along its y) of the footprint [m].
        height: [m] of the top face above the ground (at the footprint's centre).
        yaw: [rad] rotation of the box about the vertical (its x axis from the world's).
        slope: [rad] tilt of the top face, rising along the box's x axis (negative:
            falling), within ``±MAX_SLOPE``; the top face's low end may not lie below the
            ground (``height >= size[0] / 2 * tan |slope|``).
    """

    center: tuple[float, float] = (0.0, 0.0)
    size: Annotated[tuple[float, float], Positive] = (0.1, 0.1)
    height: Annotated[float, Positive] = 0.025
    yaw: float = 0.0
    slope: Annotated[float, Range(-MAX_SLOPE, MAX_SLOPE)] = 0.0

    def __post_init__(self) -> None:
        low = self.height - 0.5 * self.size[0] * math.tan(abs(self.slope))
        if low < -1e-9:  # [m] (rounding of a ramp's expansion)
            fail("height", f"the tilted top face's low end lies {-low:.4g} m below the ground")

    def solid(self, ground: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The box as a solid, yawed about z and then tilted by ``slope`` about its own y axis.

        Args:
            ground: [m] height of the ground the box stands on.

        Returns:
            ``(centre, size)``: its centre (3,) [m] and side lengths (3,) [m] along its own
            axes; the top face lies over the footprint, the bottom face reaches the ground
            under the top face's high end (and lies below it elsewhere).
        """
        pc, ps = math.cos(self.slope), math.sin(self.slope)
        highest = self.height + 0.5 * self.size[0] * abs(ps) / pc  # [m] above the ground
        size = np.array([self.size[0] / pc, self.size[1], highest / pc])
        normal = np.array([-ps * math.cos(self.yaw), -ps * math.sin(self.yaw), pc])  # of the top
        top = np.array([self.center[0], self.center[1], ground + self.height])
        return top - 0.5 * size[2] * normal, size


@dataclass(frozen=True)
class RoughConfig(ConfigBase):
    """A seeded field of small blocks (uniform draws, one random stream per seed).

    Attributes:
        seed: Seed of the field (the same seed gives the same blocks).
        count: Number of blocks (0: no field).
        region: (x_min, x_max, y_min, y_max) [m] where the block centres lie.
        size_range: (min, max) [m] of each footprint side.
        height_range: (min, max) [m] of the block heights.
        yaw_range: (min, max) [rad] of the block yaw angles.
    """

    seed: int = 0
    count: Annotated[int, NonNegative] = 0
    region: tuple[float, float, float, float] = (0.2, 1.5, -0.3, 0.3)
    size_range: Annotated[tuple[float, float], Positive] = (0.03, 0.08)
    height_range: Annotated[tuple[float, float], Positive] = (0.01, 0.03)
    yaw_range: tuple[float, float] = (-math.pi, math.pi)

    def _validate(self, path: str) -> None:
        pairs = {
            "region": (self.region[0], self.region[1]),
            "size_range": self.size_range,
            "height_range": self.height_range,
            "yaw_range": self.yaw_range,
        }
        for name, (lo, hi) in pairs.items():
            if lo > hi:
                fail(f"{path}.{name}" if path else name, "needs min <= max")
        if self.region[2] > self.region[3]:
            fail(f"{path}.region" if path else "region", "needs y_min <= y_max")

    def boxes(self) -> tuple[BoxConfig, ...]:
        """The blocks of the field, in draw order."""
        rng = np.random.default_rng(self.seed)
        n = self.count
        x = rng.uniform(self.region[0], self.region[1], n)
        y = rng.uniform(self.region[2], self.region[3], n)
        sides = rng.uniform(*self.size_range, (n, 2))
        heights = rng.uniform(*self.height_range, n)
        yaws = rng.uniform(*self.yaw_range, n)
        return tuple(
            BoxConfig(
                center=(float(x[i]), float(y[i])),
                size=(float(sides[i, 0]), float(sides[i, 1])),
                height=float(heights[i]),
                yaw=float(yaws[i]),
            )
            for i in range(n)
        )


@dataclass(frozen=True)
class RampConfig(ConfigBase):
    """A ramp from the ground up onto a plateau and (``down``) down to the ground again.

    Each sloped part is one tilted box (:class:`BoxConfig` with ``slope``) of horizontal
    length ``rise / tan(slope)``, the plateau a box of height ``rise``, all of width
    ``width`` and heading ``yaw``. The crest (where a slope meets the plateau) and the foot
    (where it meets the ground) are edges of those boxes.

    Attributes:
        start: (x, y) [m] middle of the foot of the ramp (its lower edge on the ground).
        yaw: [rad] direction of ascent, from the world's x axis.
        slope: [rad] of both sloped parts, in ``(0, MAX_SLOPE]``.
        rise: [m] height of the plateau above the ground.
        plateau: [m] length of the plateau along the ramp (0: a ridge).
        width: [m] across the ramp.
        down: A falling slope follows the plateau (else the plateau ends in a step down).
    """

    start: tuple[float, float] = (0.5, 0.0)
    yaw: float = 0.0
    slope: Annotated[float, Range(0.0, MAX_SLOPE, lo_open=True)] = 0.07
    rise: Annotated[float, Positive] = 0.05
    plateau: Annotated[float, NonNegative] = 1.0
    width: Annotated[float, Positive] = 1.0
    down: bool = True

    @property
    def length(self) -> float:
        """[m] horizontal length of one sloped part."""
        return self.rise / math.tan(self.slope)

    def boxes(self) -> tuple[BoxConfig, ...]:
        """The rising slope, the plateau (if any) and the falling slope (if ``down``)."""
        run = self.length
        c, s = math.cos(self.yaw), math.sin(self.yaw)

        def box(mid: float, length: float, height: float, slope: float) -> BoxConfig:
            centre = (self.start[0] + c * mid, self.start[1] + s * mid)
            return BoxConfig(centre, (length, self.width), height, self.yaw, slope)

        out = [box(0.5 * run, run, 0.5 * self.rise, self.slope)]
        if self.plateau > 0.0:
            out.append(box(run + 0.5 * self.plateau, self.plateau, self.rise, 0.0))
        if self.down:
            out.append(box(1.5 * run + self.plateau, run, 0.5 * self.rise, -self.slope))
        return tuple(out)


@dataclass(frozen=True)
class TerrainConfig(ConfigBase):
    """Flat ground and boxes.

    Attributes:
        ground_height: [m] height of the flat ground.
        boxes: Obstacles standing on the ground.
        rough: A seeded field of small blocks added to ``boxes``.
        ramps: Ramps onto plateaus, added to ``boxes`` (after the rough field).
        side_faces: Box side faces push points out sideways (else only top faces act).
    """

    ground_height: float = 0.0
    boxes: tuple[BoxConfig, ...] = ()
    rough: RoughConfig = RoughConfig()
    ramps: tuple[RampConfig, ...] = ()
    side_faces: bool = True

    def all_boxes(self) -> tuple[BoxConfig, ...]:
        """``boxes``, the blocks of the rough field, then the boxes of the ramps."""
        ramps = tuple(b for ramp in self.ramps for b in ramp.boxes())
        return self.boxes + self.rough.boxes() + ramps


class Terrain:
    """Geometric queries on a :class:`TerrainConfig`.

    The penetration law is compiled (``_terrain`` in :mod:`wbcomp.sim._kernels`, run by
    the simulator on all contact points at once); this object holds the boxes.

    Args:
        config: The terrain description.

    Attributes:
        boxes: (9, n_boxes) the boxes (``config.all_boxes()``) as the kernels read them:
            centre x, centre y [m], half length, half width [m] of the footprint, top
            height at the centre [m], cosine and sine of the yaw, cosine and sine of the
            slope.
    """

    def __init__(self, config: TerrainConfig | None = None) -> None:
        self.config = config if config is not None else TerrainConfig()
        boxes = self.config.all_boxes()
        self._ground = float(self.config.ground_height)
        self.boxes = np.zeros((_k.N_BROWS, len(boxes)))
        for j, box in enumerate(boxes):
            top = self._ground + box.height
            self.boxes[:, j] = (
                box.center[0],
                box.center[1],
                0.5 * box.size[0],
                0.5 * box.size[1],
                top,
                math.cos(box.yaw),
                math.sin(box.yaw),
                math.cos(box.slope),
                math.sin(box.slope),
            )

    @property
    def max_height(self) -> float:
        """Highest terrain point [m] (ground or a box top's high end)."""
        hx, top, pc, ps = self.boxes[[_k.B_HX, _k.B_TOP, _k.B_PCOS, _k.B_PSIN]]
        return float(max([self._ground, *(top + hx * np.abs(ps) / pc).tolist()]))

    def height(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Terrain top height [m] under the points ``(x, y)`` (arrays of equal shape)."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        h = np.full(np.broadcast(x, y).shape, self._ground)
        if self.boxes.shape[1]:
            cx, cy, hx, hy, top, c, s, pc, ps = self.boxes
            dx, dy = x[..., None] - cx, y[..., None] - cy
            u, w = c * dx + s * dy, c * dy - s * dx  # the point in the box's frame
            inside = (np.abs(u) < hx) & (np.abs(w) < hy)
            h = np.maximum(h, np.where(inside, top + u * ps / pc, self._ground).max(axis=-1))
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
