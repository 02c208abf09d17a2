"""walk_rough: blind walking over a seeded field of small blocks."""

from wbcomp.runner.task import load_task


def test_walk_rough_is_a_field_of_small_blocks_on_the_path():
    task = load_task("walk_rough").config
    boxes = task.terrain.all_boxes()
    assert len(boxes) == task.terrain.rough.count > 0
    assert all(0.003 <= b.height <= 0.006 for b in boxes)
    assert boxes != load_task("walk_rough", ["terrain.rough.seed=1"]).config.terrain.all_boxes()
