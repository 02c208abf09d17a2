"""Terrain the sole-plate tests of both plants share."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from wbcomp.sim import BoxConfig, RoughConfig, TerrainConfig
from wbcomp.sim.terrain import RampConfig

LIFT = 0.015  # [m] block height


def blocks_between_the_points(robot: Any) -> TerrainConfig:
    """Two 4 cm blocks under each sole, diagonal, midway between its 3 × 3 contact points."""
    boxes = []
    for frame in (robot.frames.l_sole, robot.frames.r_sole):
        p = robot.frame_placement(robot.q_stand, frame).translation
        for dx, dy in ((0.0675, 0.04), (-0.0675, -0.04)):
            boxes.append(BoxConfig(center=(p[0] + dx, p[1] + dy), size=(0.04, 0.04), height=LIFT))
    return TerrainConfig(boxes=tuple(boxes))


def _pitched(robot: Any, pitch: float, pivot: float, lift: float) -> np.ndarray:
    """``q_stand`` turned nose up by ``pitch`` [rad] about the ground line ``x = pivot`` [m],
    then raised by ``lift`` [m]."""
    import pinocchio as pin

    turn = pin.SE3(pin.rpy.rpyToMatrix(0.0, -pitch, 0.0), np.array([pivot, 0.0, lift]))
    T_base = turn * pin.SE3(np.eye(3), np.array([-pivot, 0.0, 0.0]))
    T_base = T_base * pin.XYZQUATToSE3(robot.q_stand[:7])
    q = robot.q_stand.copy()
    q[:3], q[3:7] = T_base.translation, pin.Quaternion(T_base.rotation).coeffs()
    return q


def on_a_slope(robot: Any, slope: float) -> tuple[TerrainConfig, np.ndarray]:
    """A 1 m tilted box rising along x by ``slope`` [rad], the robot standing on it.

    Returns ``(terrain, q)``: ``q_stand`` turned nose up by the slope, the soles on the
    top face (the robot leans with the slope; its joints are ``q_stand``'s).
    """
    x = robot.frame_placement(robot.q_stand, robot.frames.l_sole).translation[0]
    height = 0.5 * math.tan(slope) + 0.005  # [m] at the centre, the low end 5 mm up
    box = BoxConfig(center=(x, 0.0), size=(1.0, 1.0), height=height, slope=slope)
    return TerrainConfig(boxes=(box,)), _pitched(robot, slope, x, height)


def across_a_crest(
    robot: Any, slope: float, lift: float = 0.002
) -> tuple[TerrainConfig, np.ndarray]:
    """A ramp's crest under both soles, midway between their centre and front points.

    The ramp rises along x by ``slope`` [rad] to a 5 cm plateau; the robot is turned nose up
    by half the slope about the crest, so only the crest reaches its soles (the heels above
    the slope, the toes above the plateau), and raised ``lift`` [m] above it.

    Returns ``(terrain, q)``.
    """
    crest, rise = 0.0675, 0.05  # [m] crest ahead of the sole centres (BHR-6P's 3 x 3 points)
    start = (crest - rise / math.tan(slope), 0.0)
    ramp = RampConfig(start=start, slope=slope, rise=rise, plateau=0.5, width=1.0)
    return TerrainConfig(ramps=(ramp,)), _pitched(robot, 0.5 * slope, crest, rise + lift)


def stand(
    sim: Any, robot: Any, lift: float, seconds: float = 1.0, q: np.ndarray | None = None
) -> tuple[Any, float]:
    """Drop ``robot`` from ``lift`` [m] above ``q`` (``q_stand``) and hold ``q_stand``'s joints.

    Returns:
        ``(ground truth at the end, deepest terrain through a sole plate [m] seen)``.
    """
    q = (robot.q_stand if q is None else q).copy()
    q[2] += lift
    sim.reset(q)
    deepest = 0.0
    for _ in range(round(seconds / sim.dt)):
        sim.step(robot.q_stand[7:])
        gt = sim.ground_truth()
        deepest = max(deepest, gt.penetration_by_body["l_sole"], gt.penetration_by_body["r_sole"])
    return gt, deepest


def rough_under_the_feet(seed: int) -> TerrainConfig:
    """40 blocks of 2-6 cm footprints, 1-3 cm high, random yaw, under the standing feet."""
    rough = RoughConfig(
        seed=seed,
        count=40,
        region=(-0.2, 0.2, -0.25, 0.25),
        size_range=(0.02, 0.06),
        height_range=(0.01, 0.03),
    )
    return TerrainConfig(rough=rough)
