"""walk_rough: blind walking over a seeded field of small blocks."""

import pytest

import wbcomp
from wbcomp.runner import run_task
from wbcomp.runner.task import load_task
from wbcomp.walking.controller import WalkingController


def test_walk_rough_is_a_field_of_small_blocks_on_the_path():
    task = load_task("walk_rough").config
    boxes = task.terrain.all_boxes()
    assert len(boxes) == task.terrain.rough.count > 0
    assert all(0.003 <= b.height <= 0.006 for b in boxes)
    assert boxes != load_task("walk_rough", ["terrain.rough.seed=1"]).config.terrain.all_boxes()


@pytest.fixture(scope="module")
def talos():
    return wbcomp.load_robot("talos")


def test_the_posture_feedback_is_scaled_to_the_robot_mass(talos):
    ctrl = WalkingController(talos, 0.004, {"mode": "stand"})
    given = ctrl.config.posture
    applied = ctrl.posture.config
    assert applied.reference_mass == pytest.approx(talos.mass)
    assert applied.kp_roll == pytest.approx(given.kp_roll * talos.mass / given.reference_mass)
    assert applied.torque_limit > given.torque_limit  # Talos (90 kg) is heavier than 50 kg


@pytest.mark.slow
def test_talos_walks_the_rough_field(talos):
    """Talos walks walk_rough on the built-in plant (with BHR-6P's posture gains it falls)."""
    m = run_task("walk_rough", overrides={"robot": "talos"}, robot=talos).metrics
    assert not m["fallen"]
    assert m["max_torso_tilt_deg"] < 8.0


@pytest.mark.slow
def test_talos_walks_the_rough_field_on_mujoco_and_stands_after_it(talos):
    """On MuJoCo too: the sole capacity and the z-difference guard keep it standing."""
    pytest.importorskip("mujoco")
    overrides = ["robot=talos", "sim.backend=mujoco"]
    m = run_task("walk_rough", overrides=overrides, robot=talos).metrics
    assert not m["fallen"]
    assert m["max_torso_tilt_deg"] < 10.0
