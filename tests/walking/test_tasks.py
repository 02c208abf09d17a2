"""Short forms of the walking tasks through the runner library API (each a few seconds)."""

import math

import numpy as np
import pytest

import wbcomp
from wbcomp.runner import run_task
from wbcomp.runner.task import load_task

TASKS = ("walk_flat", "stand_on_obstacle", "walk_uneven", "walk_ramp")


@pytest.fixture(scope="module")
def robot():
    return wbcomp.load_robot("bhr6p")


@pytest.mark.parametrize("name", TASKS)
def test_shipped_tasks_validate(name):
    task = load_task(name).config
    assert task.controller.name == "walking"
    assert task.duration > 0


@pytest.mark.slow
def test_walk_flat_short(robot):
    """Three steps on flat ground: no fall, torso within 3 deg, DCM error below 2 cm."""
    r = run_task(
        "walk_flat",
        overrides={"duration": 5.2, "controller.config.walking.n_steps": 3},
        robot=robot,
    )
    m = r.metrics
    assert not m["fallen"]
    assert m["max_torso_tilt_deg"] < 3.0
    assert m["max_dcm_error_m"] < 0.02
    assert m["max_zmp_margin_violation_m"] < 0.02
    com = r.log["gt/com"]
    assert com[-1, 0] - com[0, 0] > 0.5  # the plan covers 0.6 m
    assert not r.log["ctrl/conformation"].any()  # flat ground: the conformation stays out
    assert r.log["ctrl/offset"].shape == (len(r.log["t"]), 2, 3)


@pytest.mark.slow
def test_stand_on_obstacle_adapts_stands_and_recovers(robot):
    """Fig. 7(a): one foot on the unknown box, the robot stands on its own, offsets recover."""
    r = run_task("stand_on_obstacle", robot=robot)
    m, log = r.metrics, r.log
    assert not m["fallen"]
    t = log["t"]
    standing = (t > 2.0) & (t < 5.5)
    np.testing.assert_allclose(log["gt/action/hoist/force"][standing], 0.0)  # rope slack
    k = int(np.searchsorted(t, 5.0))
    dz = log["ctrl/offset"][k, :, 0]
    assert dz[0] > 0.005 and dz[1] < -0.005  # the box foot yields, the other reaches down
    assert dz[0] - dz[1] > 0.02  # most of the 2.5 cm is absorbed by the ankles
    assert m["max_torso_tilt_deg"] < 5.0
    assert m["liftoff_time_s"] is not None
    assert m["recovery_time_s"] is not None and m["recovery_time_s"] < 2.0
    assert np.abs(log["ctrl/offset"][-1, :, 0]).max() <= 0.001
    assert not log["ctrl/conformation"].any()  # flat box top: the conformation stays out


@pytest.mark.slow
def test_stand_on_obstacle_tips_over_without_compliance(robot):
    r = run_task(
        "stand_on_obstacle",
        overrides={"duration": 3.0, "controller.config.ankle_compliance": False},
        robot=robot,
    )
    assert r.metrics["fallen"]  # tips onto the rope: tilt beyond the task's 15 deg


@pytest.mark.slow
def test_walk_uneven_early_contact_is_treated_as_landed(robot):
    """The first 4 s of Fig. 7(b): the right toes meet the unknown box early; the foot is
    held at the height it touched and its desired force follows the measured one (up to
    ``landed_force_limit``) until the planned touch-down."""
    r = run_task("walk_uneven", overrides={"duration": 4.0}, robot=robot)
    log = r.log
    t = log["t"]
    before = t < 3.2  # before the right foot reaches the box
    after = (t > 3.3) & (t < 3.44)  # after the touch, before the planned touch-down
    h = log["ctrl/landing_offset"][:, 1]
    assert np.abs(h[before]).max() < 0.002
    assert h[(t > 3.44) & (t < 3.6)].min() > 0.015  # held about the box height (2.5 cm)
    fz = log["ctrl/fz_meas"][:, 1]
    fz_des = log["ctrl/fz_des"][:, 1]
    assert fz[(t > 3.25) & (t < 3.44)].max() > 100.0  # it touched before its touch-down
    from wbcomp.walking.ankle import AnkleComplianceConfig

    limit = AnkleComplianceConfig().landed_force_limit  # the impact above it is absorbed
    expected = np.minimum(fz[after], limit)
    assert np.abs(expected - fz_des[after]).max() < 1.0  # ... the load is not pushed away
    # The robot did not bounce: both soles together keep carrying at least 40 % of its
    # weight (the dip converges to ~48 % as the substep shrinks: 240 N at 0.5 ms, 234 N at
    # 0.25 ms; a bounce would unload the soles completely).
    weight = 9.81 * sum(i.mass for i in robot.model.inertias)
    assert log["ctrl/fz_meas"][after].sum(axis=1).min() > 0.4 * weight
    assert not r.metrics["fallen"]


@pytest.mark.slow
def test_walk_uneven_walks_over_the_box(robot):
    """Fig. 7(b) in full: 10 steps over the unknown 2.5 cm box, no fall, the whole plan."""
    r = run_task("walk_uneven", robot=robot)
    m, log = r.metrics, r.log
    assert not m["fallen"]
    com, com_des = log["gt/com"], log["ctrl/com_des"]
    assert com[-1, 0] - com[0, 0] > 2.5  # the robot itself went over the box
    assert abs(com[-1, 0] - com_des[-1, 0]) < 0.05  # ... to the end of the plan
    # the stance sole on the box edge turns in yaw at its Coulomb limit under the swing (a
    # rigid sole plate, sim.contact.plate_share): the end lies 0.12 m from the plan, within
    # the 0.15 m of experiments.walking_paper's verdict (0.2 m with fixed point springs)
    assert np.linalg.norm(com[-1, :2] - com_des[-1, :2]) < 0.15
    assert m["max_torso_tilt_deg"] < 5.0
    assert m["max_compliance_offset"]["pitch_rad"] > 0.02  # the feet did conform


@pytest.mark.slow
def test_walk_uneven_point_soles_conform_toe_up_on_the_box_edge(robot):
    """On point soles (3 x 3 points, ``sim.contact.plates: false``) the right sole lands with
    its toe row on the box edge and comes down on its heel (3.9-4.2 s): the compliance turns
    it toe-up and the sole conformation takes the IK's sole target the rest of the way
    (-4.7 deg in all; the compliance alone: -1.5 deg). A plate sole rests on the box edge
    itself and turns less (-1.5 deg)."""
    r = run_task("walk_uneven", overrides={"sim.contact.plates": False}, robot=robot)
    log = r.log
    assert not r.metrics["fallen"]
    t = log["t"]
    heel = (t > 3.9) & (t < 4.2)
    total = log["ctrl/offset"][heel, 1, 2] + log["ctrl/conformation"][heel, 1, 1]
    assert total.max() < math.radians(-3.0)
    assert log["ctrl/conformation"][heel, 1, 1].max() < math.radians(-2.0)


@pytest.mark.slow
def test_walk_uneven_dcm_cop_term_keeps_the_toe_up_offset(robot):
    """Without the sole conformation: the CoP at the heel that catches the lagging DCM is
    the desired one (``dcm_cop_gain`` [1, 0]), so the compliance keeps its toe-up offset on
    the heel (3.9-4.2 s); with the pattern's torque reference alone (gain [0, 0]) it went
    back to 0 (-0.1 deg) and the robot leaned back 5.8 deg."""
    r = run_task(
        "walk_uneven",
        overrides={"duration": 4.5, "controller.config.conformation": False},
        robot=robot,
    )
    t = r.log["t"]
    heel = (t > 3.9) & (t < 4.2)
    assert r.log["ctrl/offset"][heel, 1, 2].max() < math.radians(-1.0)


def _box(height, dx=0.0):
    box = load_task("walk_uneven").config.terrain.boxes[0]
    center = [box.center[0] + dx, box.center[1]]
    return {"terrain.boxes": [{"center": center, "size": list(box.size), "height": height}]}


@pytest.mark.slow
def test_walk_uneven_over_a_4cm_box_needs_the_sole_conformation(robot):
    """The 4 cm box, on the hardest placement of the sweep (the right sole lands
    with its front 8.5 cm on the box: bridging edge and ground takes 12 deg of toe-up pitch,
    the compliance's clamp 5): with the sole conformation the IK's sole follows the sole
    down and the robot walks on; without it the body turns back with the sole and falls
    (at 7.3 s with the swing position leveling on). On fixed point springs
    (``sim.contact.plate_share: false``): on rigid sole plates, as on MuJoCo, the toes'
    first touch on the box holds and is taken for a landing at 3.6 cm, and the walk falls
    with the conformation too (docs/simulation.md)."""
    points = {**_box(0.04), "sim.contact.plate_share": False}
    r = run_task("walk_uneven", overrides=points, robot=robot)
    m, log = r.metrics, r.log
    assert not m["fallen"]
    assert m["max_torso_tilt_deg"] < 8.0
    pitch = log["ctrl/offset"][:, 1, 2] + log["ctrl/conformation"][:, 1, 1]
    assert pitch.min() < math.radians(-8.0)  # beyond the compliance's own 5 deg
    off = run_task(
        "walk_uneven",
        overrides={**points, "controller.config.conformation": False, "duration": 8.0},
        robot=robot,
    )
    assert off.metrics["fallen"]


@pytest.mark.slow
def test_conformation_leaves_the_compliance_output_alone(robot):
    """With the swing leveling off the IK's offsets start as the compliance's own array: the
    correction goes into a copy (the logged compliance offset stays within its 5 deg clamp
    while the correction turns the IK's sole further)."""
    r = run_task(
        "walk_uneven",
        overrides={**_box(0.04), "duration": 4.4, "controller.config.leveling": False},
        robot=robot,
    )
    log = r.log
    assert np.abs(log["ctrl/offset"][:, :, 1:]).max() <= math.radians(5.0) + 1e-12
    assert log["ctrl/conformation"][:, 1, 1].min() < math.radians(-4.0)


def test_sweep_setting_without_conformation_switches_it_off():
    from experiments.walking import SWEEP_SETTINGS
    from wbcomp.walking.controller import WalkingControllerConfig

    assert SWEEP_SETTINGS["on, no conformation"]["controller.config.conformation"] is False
    cfg = WalkingControllerConfig.from_dict({"conformation": False})
    assert not cfg.conformation.enabled
    assert WalkingControllerConfig.from_dict({}).conformation.enabled


@pytest.mark.slow
@pytest.mark.parametrize("plant", ["builtin", "mujoco"])
def test_walk_ramp_climbs_onto_the_plateau_and_comes_down(robot, plant):
    """Blind, up the 4 deg ramp, 3 steps on the 5 cm plateau, down again: no fall."""
    if plant == "mujoco":
        pytest.importorskip("mujoco")
    r = run_task("walk_ramp", overrides=[f"sim.backend={plant}"], robot=robot)
    assert not r.metrics["fallen"], r.metrics["fall_time_s"]
    assert r.metrics["max_torso_tilt_deg"] < 10.0
    soles = np.stack([r.log["gt/frames/l_sole"], r.log["gt/frames/r_sole"]])
    loaded = np.stack([r.log["gt/contact/l_sole/force"], r.log["gt/contact/r_sole/force"]])
    on_plateau = (loaded[..., 2] > 200.0) & (soles[..., 0] > 1.45) & (soles[..., 0] < 2.05)
    assert on_plateau.any()
    np.testing.assert_allclose(soles[..., 2][on_plateau], 0.05, atol=0.005)
    assert soles[:, -1, 0].min() > 3.5 and np.abs(soles[:, -1, 2]).max() < 0.003
