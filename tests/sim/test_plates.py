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
from wbcomp.sim.plates import plate_row, sole_corners, sole_penetrations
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


_K_OWN = 1e5  # [N/m] per own point of the test sole: 9 points, 9e5 N/m flat
_SOLE = np.array(
    [[0.135, -0.08, 0.0], [0.135, 0.08, 0.0], [-0.135, 0.08, 0.0], [-0.135, -0.08, 0.0]]
)


_LINE = ContactConfig(plate_line_ratio=1.0, plate_share=False)  # the slots' own law


def _slots(box, rot=None, n_slots=8, config=_LINE):
    """A sole plate's slots against ``box`` (the plate at z = 0, its 9 own points above it)."""
    body = type(
        "B",
        (),
        {"name": "s", "points": np.zeros((9 + n_slots, 3)), "stiffness": 1.0, "damping": 0.0},
    )
    P = ContactModel([body], config).point_array(5e-4)
    P[_k.FEAT] = -1.0
    P[_k.DEPTH, :9] = -1.0  # the own points out of contact
    own = (np.full(9, _K_OWN), np.full(9, 0.01 * _K_OWN))
    PL = plate_row(_SOLE, 0, (9, 9 + n_slots), own, config, 5e-4)[None]
    BX = Terrain(TerrainConfig(boxes=(box,))).boxes
    trans = (np.zeros(3),)
    _k.plate_slots(P, PL, BX, (np.eye(3),), trans)  # the slots take the features, anchors set
    if rot is not None:
        _k.plate_slots(P, PL, BX, (rot,), trans)
    P[_k.VEL : _k.VEL + 3] = 0.0
    _k.point_forces(P, True, 0.01)
    return P, P[_k.DEPTH] > 0.0


def _edge_plate(yaw, config):
    """A sole plate 2 mm into a box whose edge runs under it along x, turned by ``yaw``."""
    box = BoxConfig(center=(0.0, -0.5), size=(1.0, 1.0), height=0.002)  # edge at y = 0
    c, s = np.cos(yaw), np.sin(yaw)
    P, held = _slots(box, np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), config=config)
    f, r = P[_k.FSTAR : _k.FSTAR + 3, held], P[_k.PTS : _k.PTS + 3, held]
    moment = float(np.sum(r[0] * f[1] - r[1] * f[0]))
    limit = float(np.sum(0.8 * P[_k.FN, held] * np.hypot(r[0], r[1])))
    return moment, limit, int(held.sum())


def _slot_stiffness(length):
    """[N/m] of one end of ``length`` [m] of edge under the test sole (module docstring)."""
    return _K_OWN + 9 * _K_OWN / 0.16 * length / 2


@pytest.mark.parametrize(
    ("config", "k"),
    [(ContactConfig(), 9 * _K_OWN / 2), (_LINE, _slot_stiffness(0.27))],
    ids=["shared", "line"],
)
def test_a_sole_on_one_edge_resists_a_yaw_moment_up_to_its_friction_limit(config, k):
    small, limit, n_held = _edge_plate(1e-4, config)
    assert n_held == 2  # where the box edge crosses the sole's front and back edges
    assert small == pytest.approx(-k * 1e-4 * 2 * 0.135**2, rel=0.02)  # the stick springs
    large, limit, _ = _edge_plate(0.03, config)
    assert limit == pytest.approx(0.8 * 2 * k * 0.002 * 0.135, rel=0.02)  # 2 ends at 0.135 m
    assert large == pytest.approx(-limit, rel=1e-3)  # (the slip is a chord of the turn)


def test_an_edge_under_the_sole_is_a_line_foundation_along_it():
    d = 0.002  # [m]
    across = BoxConfig(center=(0.5 + 0.05, 0.0), size=(1.0, 1.0), height=d)  # x > 0.05
    P, held = _slots(across)
    assert held.sum() == 2
    # as stiff as the sole flat on the ground (9e5 N/m), plus one own point at each end
    assert P[_k.FN, held].sum() == pytest.approx((9 * _K_OWN + 2 * _K_OWN) * d)
    np.testing.assert_allclose(P[_k.C_N, held], 0.01 * P[_k.K_N, held])  # the sole's ratio
    block = BoxConfig(center=(0.05, 0.02), size=(0.03, 0.02), height=d)  # inside the sole
    P, held = _slots(block)
    assert held.sum() == 4  # its corners, each with half of its two edges
    expected = 4 * _K_OWN + 9 * _K_OWN / 0.16 * 2 * (0.03 + 0.02)
    assert P[_k.FN, held].sum() == pytest.approx(expected * d)


def test_only_the_part_of_an_edge_through_the_sole_is_lumped():
    tilt = 0.01  # [rad] about x: the plate's +y side higher
    rot = np.array(
        [[1.0, 0.0, 0.0], [0.0, np.cos(tilt), -np.sin(tilt)], [0.0, np.sin(tilt), np.cos(tilt)]]
    )
    box = BoxConfig(center=(0.5 + 0.05, 0.0), size=(1.0, 1.0), height=0.0004)  # x > 0.05
    P, held = _slots(
        box,
        rot,
        config=ContactConfig(plate_line_ratio=1.0, plate_point_ratio=1e-9, plate_share=False),
    )
    assert held.sum() == 1  # the edge's -y end; the +y end is above the box
    # the edge reaches through the plate from its -y end (y = -0.08 m) to y = 0.04 m
    inside = (0.08 + 0.0004 / np.sin(tilt)) * np.cos(tilt)  # [m]
    assert inside == pytest.approx(0.12, rel=1e-3)
    k_l = 9 * _K_OWN / 0.16
    assert P[_k.K_N, held][0] == pytest.approx(k_l * inside / 2, rel=1e-3)  # a triangle
    assert P[_k.DEPTH, held][0] == pytest.approx(0.0004 + 0.08 * np.sin(tilt), rel=1e-3)


def test_a_sliver_of_a_box_beside_the_sole_counts_as_its_side_is_reached():
    box = BoxConfig(center=(0.135 + 0.2 - 0.001, 0.0), size=(0.4, 0.4), height=0.02)
    assert _depth(TerrainConfig(boxes=(box,)), _plate(0.0)) == pytest.approx(0.001)


def _shared(depths, boxes=(), **config):
    """Stiffness and damping of the test sole's 9 own points at ``depths`` [m] and 8 slots."""
    config = ContactConfig(**config)
    body = type(
        "B", (), {"name": "s", "points": np.zeros((17, 3)), "stiffness": _K_OWN, "damping": 1e3}
    )
    P = ContactModel([body], config).point_array(5e-4)
    P[_k.FEAT] = -1.0
    own = (P[_k.K_N, :9].copy(), P[_k.C_N, :9].copy())
    PL = plate_row(_SOLE, 0, (9, 17), own, config, 5e-4)[None]
    P[_k.DEPTH, :9] = depths
    BX = Terrain(TerrainConfig(boxes=boxes)).boxes
    _k.plate_slots(P, PL, BX, (np.eye(3),), (np.zeros(3),))
    held = P[_k.DEPTH, 9:] > 0.0
    return P[_k.K_N, :9], P[_k.C_N, :9], P[_k.K_N, 9:][held], P[_k.C_N, 9:][held]


def test_a_sole_on_one_edge_or_corner_is_as_stiff_as_flat():
    k, c, *_ = _shared(np.full(9, 0.001))
    np.testing.assert_allclose(k, _K_OWN)  # flat: the robot's own per-point value
    np.testing.assert_allclose(c, 1e3)
    edge = np.where(np.arange(9) < 3, 0.001, -0.001)
    k, c, *_ = _shared(edge)
    np.testing.assert_allclose(k[:3], 9 * _K_OWN / 3)  # the 3 points there carry it all
    np.testing.assert_allclose(c[:3], 1e3 * np.sqrt(3))  # a grid point's damping ratio
    k, c, *_ = _shared(np.where(np.arange(9) == 0, 0.001, -0.001))
    assert k[0] == pytest.approx(9 * _K_OWN) and c[0] == pytest.approx(3e3)  # a lone corner
    tilted = np.linspace(0.002, -0.002, 9)
    k, c, *_ = _shared(tilted)
    inside = tilted > 0
    assert k[inside] == pytest.approx(9 * _K_OWN * tilted[inside] / tilted[inside].sum())
    assert c[inside] == pytest.approx(1e3 * np.sqrt(k[inside] / _K_OWN))  # the damping ratio
    k, *_ = _shared(tilted, plate_share_max=3.0)
    assert k[inside][0] == pytest.approx(3 * _K_OWN)  # the deepest point capped
    k, *_ = _shared(edge, plate_share=False)
    np.testing.assert_allclose(k, _K_OWN)


def test_a_sole_partly_on_a_box_is_never_stiffer_than_flat():
    d = 0.002  # [m]
    box = BoxConfig(center=(0.5 + 0.05, 0.0), size=(1.0, 1.0), height=d)  # x > 0.05
    front = np.where(np.arange(9) < 3, d, -0.001)  # the sole's front row on the box top
    k_own, _, k_slots, c_slots = _shared(front, boxes=(box,))
    assert k_slots.size == 2  # the box edge's crossings with the sole's sides
    # the 3 own points and the 2 crossings share the sole's flat stiffness
    assert k_own[:3].sum() + k_slots.sum() == pytest.approx(9 * _K_OWN)
    np.testing.assert_allclose(k_slots, 9 * _K_OWN / 5)
    np.testing.assert_allclose(c_slots, 1e3 * np.sqrt(9 / 5))  # a grid point's damping ratio
    _, _, k_edge, _ = _shared(np.full(9, -0.001), boxes=(box,))  # rolled onto the edge
    np.testing.assert_allclose(k_edge, 9 * _K_OWN / 2)
    _, _, k_line, _ = _shared(front, boxes=(box,), plate_share=False, plate_line_ratio=1.0)
    assert k_own[:3].sum() + k_line.sum() > 1.5 * 9 * _K_OWN  # the line law on top of the points
