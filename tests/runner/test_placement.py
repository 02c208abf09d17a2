"""Task geometry relative to the robot (wbcomp.runner.placement) and robot postures in tasks."""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.robot import load_robot
from wbcomp.runner import placement
from wbcomp.runner.task import InitialState, initial_state, load_task


@pytest.fixture(scope="module")
def talos():
    return load_robot("talos")


def _hoist(task):
    return next(a for a in task.actions if a.type == "hoist")


def test_sole_box_of_bhr6p_is_midway_between_the_soles(bhr6p):
    """BHR-6P's box: its inner edge at y = 0, 15 mm from each sole's inner edge."""
    task = load_task("stand_on_obstacle").config
    (box,) = task.terrain.boxes
    np.testing.assert_allclose(box.center, [0.0, 0.105], atol=1e-9)
    np.testing.assert_allclose(box.size, [0.36, 0.21], atol=1e-9)
    assert box.height == 0.025


def test_hoist_over_com_and_per_kg_of_bhr6p_are_the_numbers_of_before(bhr6p):
    hoist = _hoist(load_task("stand_on_obstacle").config)
    np.testing.assert_allclose(hoist.offset, [0.0432, 0.0, 0.3], atol=1e-5)
    np.testing.assert_allclose([hoist.stiffness, hoist.damping], [5.0e4, 3.0e3], rtol=1e-12)
    hoist = _hoist(load_task("arm_lowering").config)
    gains = [hoist.stiffness, hoist.damping, hoist.angular_damping, hoist.lateral_damping]
    np.testing.assert_allclose(gains, [5.0e4, 3.0e3, 50.0, 200.0], rtol=1e-12)


def test_kneeling_posture_of_bhr6p_is_the_initial_state_of_before(bhr6p):
    before = InitialState(
        base_rpy=(0.0, 0.6035, 0.0),
        clearance=0.0,
        joints={"l_hip_pitch": -0.8794, "r_hip_pitch": -0.8794, "l_knee_pitch": 2.2040,
                "r_knee_pitch": 2.2040, "waist_pitch": 0.3292, "l_shoulder_pitch": -1.3729,
                "r_shoulder_pitch": -1.3729},
    )  # fmt: skip
    after = load_task("arm_lowering").config.initial
    q_before, _ = initial_state(bhr6p, before)
    q_after, _ = initial_state(bhr6p, after)
    np.testing.assert_allclose(q_after, q_before, atol=1e-12)


def test_sole_box_on_talos_covers_its_sole_with_the_margins(talos):
    task = load_task("stand_on_obstacle", ["robot=talos"]).config
    (box,) = task.terrain.boxes
    p = talos.frame_position(talos.q_stand, talos.frames.l_sole)
    sole = talos.sole  # left sole: inside is -y
    lo = np.array(box.center) - 0.5 * np.array(box.size)
    hi = np.array(box.center) + 0.5 * np.array(box.size)
    np.testing.assert_allclose(lo, [p[0] - sole.back - 0.045, p[1] - sole.inside - 0.015])
    np.testing.assert_allclose(hi, [p[0] + sole.front + 0.045, p[1] + sole.outside + 0.035])
    # the box stays clear of the right sole
    r = talos.frame_position(talos.q_stand, talos.frames.r_sole)
    assert lo[1] > r[1] + sole.inside


def test_hoist_on_talos_hangs_over_its_com_with_gains_per_kg(talos):
    hoist = _hoist(load_task("stand_on_obstacle", ["robot=talos"]).config)
    T = talos.frame_placement(talos.q_stand, talos.frames.torso)
    hook = T.rotation @ np.array(hoist.offset) + T.translation
    com = talos.com(talos.q_stand)
    np.testing.assert_allclose(hook[:2], com[:2], atol=1e-12)
    np.testing.assert_allclose(hook[2] - T.translation[2], 0.3, atol=1e-12)
    np.testing.assert_allclose(hoist.stiffness / talos.mass, 1000.0)
    np.testing.assert_allclose(hoist.damping / talos.mass, 60.0)


def test_right_sole_box_reaches_inwards_towards_plus_y(bhr6p):
    box = placement.SoleBoxConfig.from_dict({"under": "r_sole", "margin": {"inside": 0.02}})
    out = placement.sole_box(bhr6p, box)
    p = bhr6p.frame_position(bhr6p.q_stand, bhr6p.frames.r_sole)
    top = out["center"][1] + 0.5 * out["size"][1]
    np.testing.assert_allclose(top, p[1] + bhr6p.sole.inside + 0.02)


def _task(box=None, hoist=None):
    data = {"robot": "bhr6p", "duration": 0.1}
    if box is not None:
        data["terrain"] = {"boxes": [box]}
    if hoist is not None:
        data["actions"] = [{"type": "hoist", **hoist}]
    return data


@pytest.mark.parametrize(
    ("box", "hoist", "path"),
    [
        ({"under": "l_sole", "center": [0, 0]}, None, "terrain.boxes.0.center"),
        ({"under": "l_hand"}, None, "terrain.boxes.0.under"),
        ({"under": "l_sole", "margin": {"front": -0.2, "back": -0.2}}, None,
         "terrain.boxes.0.margin"),
        ({"under": "l_sole", "margin": {"front_": 0.1}}, None, "terrain.boxes.0.margin.front_"),
        (None, {"stiffness": 1.0, "stiffness_per_kg": 1.0}, "actions.0.stiffness_per_kg"),
        (None, {"damping_per_kg": -1.0}, "actions.0.damping_per_kg"),
        (None, {"over_com": "yes"}, "actions.0.over_com"),
        (None, {"over_com": True, "frame": "no_frame"}, "actions.0.frame"),
    ],
)  # fmt: skip
def test_bad_relative_keys_name_their_field(box, hoist, path):
    with pytest.raises(ConfigError) as err:
        load_task(_task(box, hoist))
    assert err.value.path == path
    assert "\n" not in str(err.value)


def test_null_per_kg_key_gives_way_to_the_absolute_gain():
    overrides = ["actions.0.stiffness_per_kg=null", "actions.0.stiffness=20000.0"]
    hoist = _hoist(load_task("stand_on_obstacle", overrides).config)
    assert hoist.stiffness == 2.0e4
    assert hoist.damping == 3.0e3  # still per kg


def test_per_kg_key_on_a_push_is_rejected():
    data = {"actions": [{"type": "push", "stiffness_per_kg": 1.0}]}
    with pytest.raises(ConfigError, match="stiffness_per_kg"):
        load_task(data)


def test_task_without_relative_keys_loads_no_robot(monkeypatch):
    def fail(name):
        raise AssertionError(f"robot {name} loaded")

    monkeypatch.setattr("wbcomp.robot.load_robot", fail)
    assert load_task("walk_flat").config.robot == "bhr6p"


def test_given_robot_is_used_instead_of_the_task_robot(talos):
    task = load_task("stand_on_obstacle", robot=talos).config
    np.testing.assert_allclose(_hoist(task).stiffness, 1000.0 * talos.mass)


def test_resolved_task_reloads_to_the_same_task():
    task = load_task("stand_on_obstacle", ["robot=talos"]).config
    assert load_task(task).config == task


def test_posture_unknown_to_the_robot_is_a_config_error(bhr6p):
    with pytest.raises(ConfigError) as err:
        initial_state(bhr6p, InitialState(posture="sit"))
    assert err.value.path == "initial.posture"


def test_initial_joints_take_roles(talos):
    q, _ = initial_state(talos, InitialState(joints={"l_knee_pitch": 1.0}))
    assert q[talos.joint_q_index("leg_left_4_joint")] == 1.0
