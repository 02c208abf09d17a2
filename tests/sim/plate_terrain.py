"""Terrain the sole-plate tests of both plants share."""

from __future__ import annotations

from typing import Any

from wbcomp.sim import BoxConfig, RoughConfig, TerrainConfig

LIFT = 0.015  # [m] block height


def blocks_between_the_points(robot: Any) -> TerrainConfig:
    """Two 4 cm blocks under each sole, diagonal, midway between its 3 × 3 contact points."""
    boxes = []
    for frame in (robot.frames.l_sole, robot.frames.r_sole):
        p = robot.frame_placement(robot.q_stand, frame).translation
        for dx, dy in ((0.0675, 0.04), (-0.0675, -0.04)):
            boxes.append(BoxConfig(center=(p[0] + dx, p[1] + dy), size=(0.04, 0.04), height=LIFT))
    return TerrainConfig(boxes=tuple(boxes))


def stand(sim: Any, robot: Any, lift: float, seconds: float = 1.0) -> tuple[Any, float]:
    """Drop ``robot`` from ``lift`` [m] above ``q_stand`` and hold it.

    Returns:
        ``(ground truth at the end, deepest terrain through a sole plate [m] seen)``.
    """
    q = robot.q_stand.copy()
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
