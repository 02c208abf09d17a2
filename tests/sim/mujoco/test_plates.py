from __future__ import annotations

import numpy as np
import pytest

from wbcomp.sim import BoxConfig, SimConfig, TerrainConfig

pytest.importorskip("mujoco")

from wbcomp.sim.mujoco import MujocoBackend, MujocoConfig

from ..plate_terrain import (
    LIFT,
    across_a_crest,
    blocks_between_the_points,
    rough_under_the_feet,
    stand,
)


def _stand(robot, sole, terrain, lift, seconds=1.0, q=None):
    sim = MujocoBackend(robot, SimConfig(mujoco=MujocoConfig(sole=sole)), terrain=terrain)
    return (sim, *stand(sim, robot, lift, seconds, q))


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


@pytest.mark.parametrize("sole", ["plate", "points"])
def test_a_ramp_crest_never_passes_through_a_sole_plate(bhr6p, sole):
    terrain, q = across_a_crest(bhr6p, np.radians(5.0))
    _, _, deepest = _stand(bhr6p, sole, terrain, 0.0, seconds=0.6, q=q)
    if sole == "plate":
        assert deepest < 0.0015
    else:  # the crest passes between the centre and front spheres until they catch it
        assert deepest > 0.003


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_rough_field_never_reaches_through_a_sole_plate(bhr6p, seed):
    _, _, deepest = _stand(bhr6p, "plate", rough_under_the_feet(seed), 0.035, seconds=0.6)
    assert deepest <= 0.002


def _sole_across_an_edge(robot, config, roll, depth=0.001, pitch=-0.02, ahead=0.05):
    """The right sole's centre of pressure, the sole resting across a box edge.

    The sole is rolled by ``roll`` [rad] and pitched toes up by ``-pitch`` [rad] about the
    box's back edge, which lies ``ahead`` [m] in front of the sole's centre (the toes of
    ``walk_uneven``'s first step onto its box), the sole's face ``depth`` [m] into the box
    top at the edge. The rest of the robot touches nothing.
    """
    import pinocchio as pin

    height, p_sole = 0.025, robot.frame_placement(robot.q_stand, robot.frames.r_sole)
    edge = p_sole.translation[0] + ahead
    box = BoxConfig(center=(edge + 0.2, p_sole.translation[1]), size=(0.4, 0.2), height=height)
    sim = MujocoBackend(robot, SimConfig(mujoco=config), terrain=TerrainConfig(boxes=(box,)))
    rot = pin.rpy.rpyToMatrix(roll, pitch, 0.0)
    corner = rot @ np.array([ahead, 0.0, 0.0])
    pos = np.array([*p_sole.translation[:2], height - depth - corner[2]])
    T_base = pin.SE3(rot, pos) * p_sole.inverse() * pin.XYZQUATToSE3(robot.q_stand[:7])
    q = robot.q_stand.copy()
    q[:3], q[3:7] = T_base.translation, pin.Quaternion(T_base.rotation).coeffs()
    sim.reset(q)
    gt = sim.ground_truth()
    return gt.contact_cops["r_sole"] - pos, gt.contact_forces["r_sole"]


def test_a_box_edge_under_a_sole_is_held_along_it_as_the_sole_rolls(bhr6p):
    rolls = np.radians(np.linspace(-0.3, 0.3, 13))
    lateral = []
    for roll in rolls:
        cop, force = _sole_across_an_edge(bhr6p, MujocoConfig(), roll)
        assert force[2] > 0.0
        lateral.append(cop[1])
    lateral = np.array(lateral)
    # a rigid plate on a straight edge: the centre of pressure follows the roll smoothly
    # (the bare box plate puts it at one end of the edge or the other, 16 cm apart)
    assert np.abs(np.diff(lateral)).max() < 0.02
    assert abs(lateral[len(rolls) // 2]) < 0.01
