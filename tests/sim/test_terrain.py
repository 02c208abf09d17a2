from __future__ import annotations

import math

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.sim import BoxConfig, RoughConfig, Terrain, TerrainConfig
from wbcomp.sim.terrain import RampConfig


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


def _ramp_frame(yaw, slope):
    """(along the ascent, across it, top-face normal) of a ramp, world axes (rows)."""
    c, s = math.cos(yaw), math.sin(yaw)
    up = np.array([c * math.cos(slope), s * math.cos(slope), math.sin(slope)])
    across = np.array([-s, c, 0.0])
    return np.array([up, across, np.cross(up, across)])


def test_a_point_on_a_tilted_box_gets_the_depth_and_normal_of_its_top_face():
    yaw, slope, centre, height = 0.3, 0.08, np.array([1.0, 0.2]), 0.06
    box = BoxConfig(center=tuple(centre), size=(0.6, 0.4), height=height, yaw=yaw, slope=slope)
    terrain = Terrain(TerrainConfig(boxes=(box,)))
    axes = _ramp_frame(yaw, slope)
    top_centre = np.array([*centre, height])
    # 4 mm under the top face, 0.2 m up the slope and 0.1 m across it
    surface = top_centre + 0.2 * axes[0] + 0.1 * axes[1]
    point = surface - 0.004 * axes[2]
    depth, normal = terrain.penetration(point[None])
    assert depth[0] == pytest.approx(0.004, abs=1e-12)
    np.testing.assert_allclose(normal[0], axes[2], atol=1e-12)
    assert normal[0][2] == pytest.approx(math.cos(slope))
    assert surface[2] == pytest.approx(height + 0.2 * math.sin(slope))
    np.testing.assert_allclose(terrain.height(surface[:1], surface[1:2]), surface[2], atol=1e-12)
    # 1 mm inside the high end face, 1 cm under the top: pushed out along the leaning face
    end = top_centre + (0.3 / math.cos(slope) - 0.001) * axes[0] - 0.01 * axes[2]
    depth, normal = terrain.penetration(end[None])
    assert depth[0] == pytest.approx(0.001, abs=1e-12)
    np.testing.assert_allclose(normal[0], axes[0], atol=1e-12)
    assert terrain.max_height == pytest.approx(height + 0.3 * math.tan(slope))


def test_a_ramp_rises_from_the_ground_to_its_plateau_and_back():
    ramp = RampConfig(start=(0.5, 0.1), yaw=0.2, slope=0.07, rise=0.05, plateau=0.6, width=0.8)
    terrain = Terrain(TerrainConfig(ramps=(ramp,)))
    assert [b.slope for b in TerrainConfig(ramps=(ramp,)).all_boxes()] == [0.07, 0.0, -0.07]
    run = ramp.length
    assert run == pytest.approx(0.05 / math.tan(0.07))
    s = np.linspace(-0.1, 2 * run + 0.7, 2001)  # [m] along the ramp's middle line
    x, y = 0.5 + s * math.cos(0.2), 0.1 + s * math.sin(0.2)
    h = terrain.height(x, y)
    expected = np.clip(np.minimum(s, 2 * run + 0.6 - s) * math.tan(0.07), 0.0, 0.05)
    np.testing.assert_allclose(h, expected, atol=1e-9)  # no step at the foot or the crest
    assert terrain.max_height == pytest.approx(0.05)
    ends = TerrainConfig(ramps=(RampConfig(plateau=0.0, down=False),)).all_boxes()
    assert len(ends) == 1


def test_slopes_are_validated():
    with pytest.raises(ConfigError, match=r"terrain\.ramps\.0\.slope"):
        TerrainConfig.from_dict({"ramps": [{"slope": 0.5}]}, path="terrain")
    with pytest.raises(ConfigError, match=r"terrain\.ramps\.0\.slope"):
        TerrainConfig.from_dict({"ramps": [{"slope": 0.0}]}, path="terrain")
    sunk = {"boxes": [{"size": [1.0, 1.0], "height": 0.01, "slope": 0.1}]}
    with pytest.raises(ConfigError, match=r"terrain\.boxes\.0\.height: .*below the ground"):
        TerrainConfig.from_dict(sunk, path="terrain")
    with pytest.raises(ConfigError, match=r"terrain\.boxes\.0\.slope"):
        TerrainConfig.from_dict({"boxes": [{"height": 0.2, "slope": -0.4}]}, path="terrain")
