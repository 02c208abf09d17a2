from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from tests.utils import random_rotation
from wbcomp.exceptions import ParameterError
from wbcomp.viz import (
    Footstep,
    RobotVisual,
    SceneStyle,
    SoleOutline,
    TerrainBox,
    as_footstep,
    as_terrain_box,
)
from wbcomp.viz.replay import _quaternions_xyzw
from wbcomp.viz.scene import force_transforms, marker_style


def test_robot_visual_frames_follow_the_robot_kinematics(bhr6p):
    visual = RobotVisual.from_robot(bhr6p)
    assert len(visual.frame_names) >= 15  # every link of a 21-DoF humanoid carries a visual
    rng = np.random.default_rng(0)
    q = bhr6p.q_stand.copy()
    q[:3] += rng.normal(scale=0.2, size=3)
    q[3:7] = pin.Quaternion(random_rotation(rng)).coeffs()
    q[7:] += rng.uniform(-0.3, 0.3, size=bhr6p.n_joints)
    Ts = visual.frame_transforms(q)
    for frame, T in zip(visual.frame_names, Ts, strict=True):
        np.testing.assert_allclose(T, bhr6p.frame_placement(q, frame).homogeneous, atol=1e-12)


def test_robot_visual_uses_urdf_primitives_and_colours(bhr6p):
    cmds = RobotVisual.from_robot(bhr6p).object_commands()
    objects = [c["object"] for c in cmds if c["type"] == "set_object"]
    kinds = {o["geometries"][0]["type"] for o in objects}
    assert {"BoxGeometry", "CylinderGeometry", "SphereGeometry"} <= kinds
    colours = {o["materials"][0]["color"] for o in objects}
    assert len(colours) >= 3


def test_robot_visual_rejects_wrong_configuration(bhr6p):
    visual = RobotVisual.from_robot(bhr6p)
    with pytest.raises(ParameterError, match="q"):
        visual.frame_transforms(np.zeros(bhr6p.nq + 1))


@pytest.mark.parametrize("seed", range(5))
def test_force_arrow_points_along_the_force_with_scaled_length(seed):
    rng = np.random.default_rng(seed)
    style = SceneStyle(force_scale=2e-3, min_force=5.0)
    points = rng.normal(size=(6, 3))
    forces = rng.normal(scale=300.0, size=(6, 3))
    forces[0] = [0.0, 0.0, 400.0]
    forces[1] = [-1e-3, 0.0, -250.0]
    forces[2] = [0.0, 0.0, 1.0]  # below min_force: hidden
    Ts = force_transforms(points, forces, style)
    for p, f, T in zip(points, forces, Ts, strict=True):
        mag = np.linalg.norm(f)
        if mag < style.min_force:
            assert np.linalg.norm(T[:3, 2]) < 1e-5 and T[2, 3] < -10
            continue
        np.testing.assert_allclose(T[:3, 3], p)
        np.testing.assert_allclose(T[:3, 2], style.force_scale * f, atol=1e-12)
        R = T[:3, :3] / np.linalg.norm(T[:3, :3], axis=0)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) > 0


def test_quaternions_match_pinocchio_and_are_sign_continuous():
    rng = np.random.default_rng(1)
    Rs = np.stack([random_rotation(rng) for _ in range(50)])
    quat = _quaternions_xyzw(Rs)
    for R, qv in zip(Rs, quat, strict=True):
        np.testing.assert_allclose(pin.Quaternion(qv[3], *qv[:3]).toRotationMatrix(), R, atol=1e-12)
    # A slow rotation by 2 pi: the quaternion path must not jump.
    angles = np.linspace(0.0, 2 * np.pi, 200)
    Rz = np.stack([pin.exp3(np.array([0.0, 0.0, a])) for a in angles])
    q = _quaternions_xyzw(Rz)
    assert np.max(np.linalg.norm(np.diff(q, axis=0), axis=1)) < 0.05


def test_terrain_and_footstep_coercion():
    box = as_terrain_box({"center": [1, 0, 0.0125], "size": [0.3, 1.0, 0.025]})
    assert isinstance(box, TerrainBox) and box.size[2] == pytest.approx(0.025)
    assert as_terrain_box([0, 0, 0, 1, 2, 3]).size.tolist() == [1, 2, 3]
    with pytest.raises(ParameterError, match="size"):
        as_terrain_box({"center": [0, 0, 0], "size": [1, -1, 1]})
    with pytest.raises(ParameterError):
        as_terrain_box([1, 2, 3])
    step = as_footstep({"position": [0.2, 0.1, 0.0], "yaw": 0.1, "side": "left"})
    assert step == Footstep(step.position, 0.1, "left")
    assert as_footstep([0.2, -0.1, 0.3]).yaw == pytest.approx(0.3)
    with pytest.raises(ParameterError, match="side"):
        as_footstep({"position": [0, 0, 0], "side": "middle"})


def test_marker_styles():
    assert marker_style("com").opacity == 1.0
    assert marker_style("dcm_des").color == marker_style("dcm").color
    assert marker_style("dcm_des").opacity < 1.0
    assert marker_style("vrp_meas").color == marker_style("vrp").color
    assert marker_style("vrp_meas").radius < marker_style("vrp").radius
    assert marker_style("anything").radius > 0
    with pytest.raises(ParameterError, match="force_scale"):
        SceneStyle(force_scale=0.0)


def test_simulator_terrain_config_is_drawn_on_its_ground():
    from wbcomp.sim.terrain import BoxConfig, TerrainConfig
    from wbcomp.viz.scene import terrain_commands, terrain_parts

    config = TerrainConfig(
        ground_height=0.1, boxes=(BoxConfig(center=(1.0, 0.2), size=(0.3, 0.5), height=0.025),)
    )
    boxes, ground = terrain_parts(config)
    assert ground == pytest.approx(0.1)
    box = as_terrain_box(boxes[0], ground_height=ground)
    np.testing.assert_allclose(box.center, [1.0, 0.2, 0.1125])
    np.testing.assert_allclose(box.size, [0.3, 0.5, 0.025])
    cmds = terrain_commands(config, SceneStyle())
    objects = [c for c in cmds if c["type"] == "set_object"]
    geometry = objects[0]["object"]["geometries"][0]
    assert [geometry["width"], geometry["height"], geometry["depth"]] == pytest.approx(
        [0.3, 0.5, 0.025]
    )
    with pytest.raises(ParameterError, match="height"):
        as_terrain_box({"center": [0.0, 0.0], "size": [0.1, 0.1]})


def test_a_ramp_is_drawn_as_its_tilted_boxes_and_plateau():
    from wbcomp.sim.terrain import RampConfig, TerrainConfig
    from wbcomp.viz.scene import terrain_commands, terrain_parts

    ramp = RampConfig(start=(0.5, 0.0), yaw=0.3, slope=0.08, rise=0.05, plateau=0.4)
    config = TerrainConfig(ground_height=0.02, ramps=(ramp,))
    boxes, ground = terrain_parts(config)
    assert len(boxes) == 3
    rising = as_terrain_box(boxes[0], ground_height=ground)
    T = rising.transform()
    top_centre = T @ np.array([0.0, 0.0, 0.5 * rising.size[2], 1.0])
    np.testing.assert_allclose(top_centre[:3], [*boxes[0].center, 0.02 + 0.025], atol=1e-12)
    np.testing.assert_allclose(
        T[:3, 0], [np.cos(0.08) * np.cos(0.3), np.cos(0.08) * np.sin(0.3), np.sin(0.08)]
    )
    poses = [
        c["matrix"] for c in terrain_commands(config, SceneStyle()) if c["type"] == "set_transform"
    ]
    assert len(poses) == 3


def test_walking_footstep_plan_is_drawn_step_by_step():
    from wbcomp.viz.scene import footstep_commands
    from wbcomp.walking import straight_walk

    plan = straight_walk(4, 0.2, 0.2)
    cmds = footstep_commands(plan, SceneStyle(), SoleOutline(0.1, 0.1, 0.05, 0.05))
    poses = [np.reshape(c["matrix"], (4, 4)).T for c in cmds if c["type"] == "set_transform"]
    steps = [plan.left_start, plan.right_start, *plan.steps]
    assert len(poses) == len(steps)
    for T, step in zip(poses, steps, strict=True):
        np.testing.assert_allclose(T[:2, 3], step.position[:2], atol=1e-12)
