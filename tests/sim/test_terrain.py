from __future__ import annotations

import math

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.sim import BoxConfig, RoughConfig, Terrain, TerrainConfig


def _rotate(yaw, xy):
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * xy[0] - s * xy[1], s * xy[0] + c * xy[1]])


def test_a_yawed_box_is_the_axis_aligned_one_rotated():
    yaw, centre = 0.4, np.array([1.0, 0.2])
    plain = Terrain(TerrainConfig(boxes=(BoxConfig(center=(0.0, 0.0), size=(0.4, 0.2)),)))
    box = BoxConfig(center=tuple(centre), size=(0.4, 0.2), height=0.025, yaw=yaw)
    yawed = Terrain(TerrainConfig(boxes=(box,)))
    local = np.array(
        [[0.05, 0.0, 0.02], [0.195, 0.03, 0.015], [0.1, 0.097, 0.02], [0.1, 0.11, 0.0]]
    )
    world = local.copy()
    world[:, :2] = np.array([_rotate(yaw, p[:2]) for p in local]) + centre
    d0, n0 = plain.penetration(local)
    d1, n1 = yawed.penetration(world)
    np.testing.assert_allclose(d1, d0, atol=1e-12)
    np.testing.assert_allclose(n1[:, :2], [_rotate(yaw, n[:2]) for n in n0], atol=1e-12)
    np.testing.assert_allclose(n1[:, 2], n0[:, 2])
    assert n0[1, 0] == 1.0 and n0[2, 1] == 1.0  # the side faces are among the cases
    h = yawed.height(world[:, 0], world[:, 1])
    np.testing.assert_allclose(h, [0.025, 0.025, 0.025, 0.0])


def test_rough_field_is_seeded_and_within_its_ranges():
    rough = RoughConfig(seed=3, count=40, region=(0.0, 1.0, -0.2, 0.2), height_range=(0.01, 0.03))
    boxes = TerrainConfig(rough=rough).all_boxes()
    assert len(boxes) == 40 and boxes == TerrainConfig(rough=rough).all_boxes()
    other = TerrainConfig(rough=RoughConfig(seed=4, count=40)).all_boxes()
    assert boxes != other
    heights = np.array([b.height for b in boxes])
    assert heights.min() >= 0.01 and heights.max() <= 0.03
    sizes = np.array([b.size for b in boxes])
    assert sizes.min() >= rough.size_range[0] and sizes.max() <= rough.size_range[1]
    assert Terrain(TerrainConfig(rough=rough)).boxes.shape[1] == 40


def test_rough_field_ranges_are_validated():
    with pytest.raises(ConfigError, match="height_range"):
        TerrainConfig.from_dict({"rough": {"count": 3, "height_range": [0.03, 0.01]}})
