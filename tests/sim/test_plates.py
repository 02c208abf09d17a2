from __future__ import annotations

import numpy as np
import pytest

from wbcomp.sim import (
    BoxConfig,
    ContactConfig,
    ContactSimulator,
    SimConfig,
    Terrain,
    TerrainConfig,
)
from wbcomp.sim import _kernels as _k
from wbcomp.sim.contact import ContactModel
from wbcomp.sim.plates import sole_corners, sole_penetrations
from wbcomp.sim.terrain import RampConfig

from .plate_terrain import (
    LIFT,
    across_a_crest,
    blocks_between_the_points,
    rough_under_the_feet,
    stand,
)


def _plate(z=0.0):
    return np.array([[0.135, -0.08, z], [0.135, 0.08, z], [-0.135, 0.08, z], [-0.135, -0.08, z]])


def _depth(terrain, corners):
    rot, pos = np.eye(3), np.zeros(3)
    local = {"sole": ("s", corners)}
    return sole_penetrations(Terrain(terrain), local, {"s": (rot, pos)})["sole"]


def test_a_block_between_the_points_reaches_through_the_plate():
    block = BoxConfig(center=(0.06, 0.04), size=(0.03, 0.03), height=0.02, yaw=0.5)
    assert _depth(TerrainConfig(boxes=(block,)), _plate(0.012)) == pytest.approx(0.008)
    assert _depth(TerrainConfig(boxes=(block,)), _plate(0.025)) == 0.0
    edge = BoxConfig(center=(0.3, 0.0), size=(0.4, 0.4), height=0.02, yaw=0.2)  # under the toe
    assert _depth(TerrainConfig(boxes=(edge,)), _plate(0.015)) == pytest.approx(0.005)
    assert _depth(TerrainConfig(ground_height=0.004), _plate(0.0)) == pytest.approx(0.004)


def test_a_tilted_plate_is_deepest_at_a_vertex():
    tilt = 0.05  # [rad] about y: the toe lower
    corners = _plate(0.0)
    corners[:, 2] = 0.02 - np.tan(tilt) * corners[:, 0]
    block = BoxConfig(center=(0.1, 0.0), size=(0.02, 0.02), height=0.02)
    expected = 0.02 - (0.02 - np.tan(tilt) * 0.11)  # its front corners, 0.11 m ahead
    assert _depth(TerrainConfig(boxes=(block,)), corners) == pytest.approx(expected)


def test_a_ramp_crest_reaches_through_a_plate_rocking_on_it():
    slope, rise = 0.08, 0.05
    ramp = RampConfig(start=(0.06 - rise / np.tan(slope), 0.0), slope=slope, rise=rise)
    terrain = TerrainConfig(ramps=(ramp,))  # its crest at x = 0.06, under the plate
    corners = _plate(0.0)
    corners[:, 2] = rise - 0.001 + np.tan(0.5 * slope) * (corners[:, 0] - 0.06)
    assert _depth(terrain, corners) == pytest.approx(0.001)  # the crest, between the corners
    assert (Terrain(terrain).penetration(corners)[0] < 0.0).all()
    on_the_slope = _plate(0.0)  # parallel to the slope, 2 mm into it, its toe past the crest
    on_the_slope[:, 2] = rise - 0.002 + np.tan(slope) * (on_the_slope[:, 0] - 0.06)
    assert _depth(terrain, on_the_slope) == pytest.approx(0.002)


def test_soles_are_the_sole_rectangles(bhr6p):
    corners = sole_corners(bhr6p)
    assert set(corners) == {"l_sole", "r_sole"}
    np.testing.assert_allclose(np.ptp(corners["l_sole"][1], axis=0)[:2], [0.27, 0.16])


def test_builtin_ground_truth_reports_a_block_through_the_sole(bhr6p):
    sole = bhr6p.frame_placement(bhr6p.q_stand, bhr6p.frames.l_sole).translation
    block = BoxConfig(center=(sole[0] + 0.0675, sole[1] + 0.04), size=(0.03, 0.03), height=0.01)
    sim = ContactSimulator(bhr6p, terrain=TerrainConfig(boxes=(block,)))
    sim.reset()
    gt = sim.ground_truth()
    assert gt.penetration_by_body["l_sole"] == pytest.approx(0.01, abs=1e-3)
    assert gt.penetration_by_body["r_sole"] < 1e-3


def _stand(robot, plates, seconds=1.0):
    config = SimConfig(contact=ContactConfig(plates=plates))
    sim = ContactSimulator(robot, config, terrain=blocks_between_the_points(robot))
    return (sim, *stand(sim, robot, LIFT + 0.002, seconds))


def test_blocks_between_the_contact_points_carry_the_standing_robot(bhr6p):
    sim, gt, deepest = _stand(bhr6p, plates=True)
    for sole in ("l_sole", "r_sole"):
        assert gt.frames[sole][2] > LIFT - 0.002
    total = gt.contact_forces["l_sole"] + gt.contact_forces["r_sole"]
    assert total[2] == pytest.approx(bhr6p.mass * 9.81, rel=0.02)
    assert deepest < 0.002
    points, forces, _ = sim.contact_state()
    assert points.shape == (sum(len(b.points) for b in bhr6p.contact_bodies), 3)
    assert forces[:, 2].sum() == pytest.approx(total[2], rel=0.02)
    _, gt_points, deepest_points = _stand(bhr6p, plates=False)
    assert gt_points.frames["l_sole"][2] < 0.005  # the blocks pass between the points
    assert deepest_points > LIFT - 0.003


@pytest.mark.parametrize("plates", [True, False])
def test_a_ramp_crest_never_passes_through_a_sole_plate(bhr6p, plates):
    terrain, q = across_a_crest(bhr6p, np.radians(5.0))
    sim = ContactSimulator(bhr6p, SimConfig(contact=ContactConfig(plates=plates)), terrain=terrain)
    _, deepest = stand(sim, bhr6p, 0.0, seconds=0.6, q=q)
    if plates:
        assert deepest < 0.0015
    else:  # the crest passes between the centre and front points until they catch it
        assert deepest > 0.003


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_rough_field_never_reaches_through_a_sole_plate(bhr6p, seed):
    sim = ContactSimulator(bhr6p, terrain=rough_under_the_feet(seed))
    _, deepest = stand(sim, bhr6p, 0.035, seconds=0.6)
    assert deepest <= 0.002


def _edge_plate(yaw):
    """A sole plate 2 mm into a box whose edge runs under it along x, turned by ``yaw``."""
    sole = np.array(
        [[0.135, -0.08, 0.0], [0.135, 0.08, 0.0], [-0.135, 0.08, 0.0], [-0.135, -0.08, 0.0]]
    )
    n_slots = 8
    body = type(
        "B", (), {"name": "s", "points": np.zeros((n_slots, 3)), "stiffness": 1e5, "damping": 0.0}
    )
    P = ContactModel([body], ContactConfig(friction=0.8)).point_array(5e-4)
    P[_k.FEAT] = -1.0
    PL = np.zeros((1, _k.N_PLCOLS))
    PL[0, _k.PL_LO], PL[0, _k.PL_HI] = 0, n_slots
    PL[0, _k.PL_CORNERS : _k.PL_CORNERS + 12] = sole.ravel()
    PL[0, _k.PL_DMAX], PL[0, _k.PL_DRIFT] = 0.01, 0.005
    box = BoxConfig(center=(0.0, -0.5), size=(1.0, 1.0), height=0.002)  # edge at y = 0
    BX = Terrain(TerrainConfig(boxes=(box,))).boxes
    trans = (np.zeros(3),)
    _k.plate_slots(P, PL, BX, (np.eye(3),), trans)  # the slots take the edge, anchors set
    c, s = np.cos(yaw), np.sin(yaw)
    _k.plate_slots(P, PL, BX, (np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]),), trans)
    P[_k.VEL : _k.VEL + 3] = 0.0
    _k.point_forces(P, True, 0.01)
    held = P[_k.DEPTH] > 0.0
    f, r = P[_k.FSTAR : _k.FSTAR + 3, held], P[_k.PTS : _k.PTS + 3, held]
    moment = float(np.sum(r[0] * f[1] - r[1] * f[0]))
    limit = float(np.sum(0.8 * P[_k.FN, held] * np.hypot(r[0], r[1])))
    return moment, limit, int(held.sum())


def test_a_sole_on_one_edge_resists_a_yaw_moment_up_to_its_friction_limit():
    small, limit, n_held = _edge_plate(1e-4)
    assert n_held == 2  # where the box edge crosses the sole's front and back edges
    assert small == pytest.approx(-1e5 * 1e-4 * 2 * 0.135**2, rel=0.02)  # the stick springs
    large, limit, _ = _edge_plate(0.03)
    assert limit == pytest.approx(0.8 * 2 * 200.0 * 0.135, rel=0.02)  # 2 × 200 N at 0.135 m
    assert large == pytest.approx(-limit, rel=1e-3)  # (the slip is a chord of the turn)
