from __future__ import annotations

import numpy as np
import pytest

from wbcomp.sim import BoxConfig, ContactSimulator, Terrain, TerrainConfig
from wbcomp.sim.plates import sole_corners, sole_penetrations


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
