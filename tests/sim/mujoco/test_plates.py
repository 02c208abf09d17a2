from __future__ import annotations

import pytest

from wbcomp.sim import BoxConfig, RoughConfig, SimConfig, TerrainConfig

pytest.importorskip("mujoco")

from wbcomp.sim.mujoco import MujocoBackend, MujocoConfig

LIFT = 0.015  # [m] block height


def _blocks_between_the_points(robot):
    """Two 4 cm blocks under each sole, diagonal, midway between its 3 × 3 contact points."""
    boxes = []
    for frame in (robot.frames.l_sole, robot.frames.r_sole):
        p = robot.frame_placement(robot.q_stand, frame).translation
        for dx, dy in ((0.0675, 0.04), (-0.0675, -0.04)):
            boxes.append(BoxConfig(center=(p[0] + dx, p[1] + dy), size=(0.04, 0.04), height=LIFT))
    return TerrainConfig(boxes=tuple(boxes))


def _stand(robot, sole, terrain, lift, seconds=1.0):
    sim = MujocoBackend(robot, SimConfig(mujoco=MujocoConfig(sole=sole)), terrain=terrain)
    q = robot.q_stand.copy()
    q[2] += lift
    sim.reset(q)
    deepest = 0.0
    for _ in range(round(seconds / sim.dt)):
        sim.step(robot.q_stand[7:])
        gt = sim.ground_truth()
        deepest = max(deepest, gt.penetration_by_body["l_sole"], gt.penetration_by_body["r_sole"])
    return sim, gt, deepest


def test_blocks_between_the_contact_points_carry_the_standing_robot(bhr6p):
    terrain = _blocks_between_the_points(bhr6p)
    _, gt, deepest = _stand(bhr6p, "plate", terrain, LIFT + 0.002)
    for sole in ("l_sole", "r_sole"):
        assert gt.frames[sole][2] > LIFT - 0.002
    total = gt.contact_forces["l_sole"] + gt.contact_forces["r_sole"]
    assert total[2] == pytest.approx(bhr6p.mass * 9.81, rel=0.05)
    assert deepest < 0.002
    _, points_gt, points_deepest = _stand(bhr6p, "points", terrain, LIFT + 0.002)
    assert points_gt.frames["l_sole"][2] < 0.005  # the blocks pass between the spheres
    assert points_deepest > LIFT - 0.003


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_rough_field_never_reaches_through_a_sole_plate(bhr6p, seed):
    rough = RoughConfig(
        seed=seed,
        count=40,
        region=(-0.2, 0.2, -0.25, 0.25),
        size_range=(0.02, 0.06),
        height_range=(0.01, 0.03),
    )
    _, _, deepest = _stand(bhr6p, "plate", TerrainConfig(rough=rough), 0.035, seconds=0.6)
    assert deepest <= 0.002
