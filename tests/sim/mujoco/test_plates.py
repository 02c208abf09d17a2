from __future__ import annotations

import pytest

from wbcomp.sim import SimConfig

pytest.importorskip("mujoco")

from wbcomp.sim.mujoco import MujocoBackend, MujocoConfig

from ..plate_terrain import LIFT, blocks_between_the_points, rough_under_the_feet, stand


def _stand(robot, sole, terrain, lift, seconds=1.0):
    sim = MujocoBackend(robot, SimConfig(mujoco=MujocoConfig(sole=sole)), terrain=terrain)
    return (sim, *stand(sim, robot, lift, seconds))


def test_blocks_between_the_contact_points_carry_the_standing_robot(bhr6p):
    terrain = blocks_between_the_points(bhr6p)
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
    _, _, deepest = _stand(bhr6p, "plate", rough_under_the_feet(seed), 0.035, seconds=0.6)
    assert deepest <= 0.002
