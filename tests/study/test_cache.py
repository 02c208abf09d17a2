from __future__ import annotations

from wbcomp.runner.task import load_task
from wbcomp.study.cache import ResultCache, cell_key


def test_same_resolved_task_same_key():
    a = load_task("walk_flat").config
    b = load_task("walk_flat", {"duration": 11.5, "sim.servo.bandwidth": 20}).config  # the defaults
    c = load_task(a.to_dict()).config
    assert cell_key(a) == cell_key(b) == cell_key(c)
    assert len(cell_key(a)) == 64


def test_a_changed_field_is_a_new_key():
    base = load_task("walk_flat").config
    keys = {
        cell_key(base),
        cell_key(load_task("walk_flat", {"duration": 2.0}).config),
        cell_key(load_task("walk_flat", {"sim.servo.bandwidth": 30.0}).config),
        cell_key(load_task("walk_flat", {"controller.config.walking.n_steps": 4}).config),
        cell_key(load_task("walk_uneven").config),
    }
    assert len(keys) == 5


def test_cache_round_trip(tmp_path):
    cache = ResultCache(tmp_path / "cache")
    key = cell_key(load_task("stand_flat").config)
    assert cache.get(key) is None and key not in cache and list(cache.keys()) == []
    record = {"metrics": {"fallen": False}, "error": None, "cell_time_s": 1.5}
    cache.put(key, record)
    assert cache.get(key) == record and key in cache
    assert list(cache.keys()) == [key]
    assert cache.path(key).parent.name == key[:2]
    assert not list(cache.path(key).parent.glob(".*.tmp"))
    cache.path(key).write_text("{not json")
    assert cache.get(key) is None
