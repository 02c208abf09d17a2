from __future__ import annotations

import math

import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.study.cells import HELD_OUT, TUNING, base_tasks, draw_values, expand, resolve
from wbcomp.study.config import load_study


def _cells(data: dict):
    study = load_study(data)
    bases = base_tasks(study)
    return expand(study, bases), bases


ENSEMBLE = {
    "sim.servo.bandwidth": {"uniform": [10.0, 40.0]},
    "stiffness": {
        "keys": ["sim.contact.bodies.l_sole.stiffness", "sim.contact.bodies.r_sole.stiffness"],
        "log_uniform": [2.75e4, 4.4e5],
    },
    "sim.command_delay": {"integers": [0, 2]},
    "sim.substep": {"choice": [0.00025, 0.0005, 0.001]},
}


def test_grid_times_draws_in_order():
    cells, _ = _cells(
        {
            "tasks": ["walk_flat", "stand_flat"],
            "grid": {"duration": [1.0, 2.0, 3.0]},
            "plants": {
                "sim.backend_free": {"values": ["a", "b"], "keys": ["description"]},
                **ENSEMBLE,
            },
            "draws": 4,
        }
    )
    assert len(cells) == 2 * 3 * 2 * 4
    assert [c.index for c in cells] == list(range(len(cells)))
    first = cells[0]
    assert first.task == "walk_flat" and first.labels["duration"] == 1.0
    assert first.labels["draw"] == 0 and cells[1].labels["draw"] == 1
    assert first.overrides["description"] == "a"
    left, right = (first.overrides[f"sim.contact.bodies.{s}_sole.stiffness"] for s in "lr")
    assert left == right == first.labels["stiffness"]
    assert 2.75e4 <= left <= 4.4e5
    assert {c.labels["sim.substep"] for c in cells} <= {0.00025, 0.0005, 0.001}
    delays = {c.labels["sim.command_delay"] for c in cells}
    assert delays <= {0, 1, 2} and all(isinstance(d, int) for d in delays)
    # the same draws in every combination of the list axes
    bw = [c.labels["sim.servo.bandwidth"] for c in cells]
    assert bw[:4] == bw[4:8] == bw[-4:]


def test_draws_are_deterministic_per_seed_and_stable_when_grown():
    axis = load_study({"tasks": ["a"], "plants": ENSEMBLE, "draws": 1}).config.plants
    bw = axis["sim.servo.bandwidth"]
    a = draw_values(bw, "sim.servo.bandwidth", 20, seed=3)
    assert a == draw_values(bw, "sim.servo.bandwidth", 20, seed=3)
    assert a != draw_values(bw, "sim.servo.bandwidth", 20, seed=4)
    assert a[:5] == draw_values(bw, "sim.servo.bandwidth", 5, seed=3)  # a grown study keeps them
    assert a != draw_values(bw, "other.name", 20, seed=3)  # each axis its own stream
    assert all(10.0 <= x <= 40.0 for x in a)
    logs = draw_values(axis["stiffness"], "stiffness", 200, seed=0)
    below = sum(x < math.sqrt(2.75e4 * 4.4e5) for x in logs)
    assert 70 < below < 130  # log-uniform: half below the geometric mean


def test_adding_an_axis_keeps_the_other_draws():
    one, _ = _cells(
        {
            "tasks": ["walk_flat"],
            "plants": {"sim.servo.bandwidth": ENSEMBLE["sim.servo.bandwidth"]},
            "draws": 5,
        }
    )
    two, _ = _cells({"tasks": ["walk_flat"], "plants": ENSEMBLE, "draws": 5})
    key = "sim.servo.bandwidth"
    assert [c.labels[key] for c in one] == [c.labels[key] for c in two]


def test_offset_scale_cases_and_when():
    cells, bases = _cells(
        {
            "tasks": ["walk_uneven"],
            "grid": {
                "terrain.boxes.0.center.0": {"offset": [-0.1, 0.1]},
                "terrain.boxes.0.height": {"scale": [2.0]},
                "fault": {"cases": {"none": {}, "late": {"sim.command_delay": 2}}},
            },
            "plants": {"sim.substep": {"values": [0.0005], "when": {"fault": "late"}}},
        }
    )
    assert len(cells) == 4
    x0 = bases["walk_uneven"]["terrain"]["boxes"][0]["center"][0]
    assert cells[0].overrides["terrain.boxes.0.center.0"] == pytest.approx(x0 - 0.1)
    assert cells[2].overrides["terrain.boxes.0.center.0"] == pytest.approx(x0 + 0.1)
    assert cells[0].overrides["terrain.boxes.0.height"] == pytest.approx(0.05)
    assert cells[0].labels["fault"] == "none" and "sim.command_delay" not in cells[0].overrides
    assert cells[1].overrides["sim.command_delay"] == 2
    # ``when``: the substep only in the 'late' cells
    assert cells[0].labels["sim.substep"] is None and "sim.substep" not in cells[0].overrides
    assert cells[1].overrides["sim.substep"] == 0.0005
    task = resolve(cells[3], bases)
    assert task.terrain.boxes[0].center[0] == pytest.approx(x0 + 0.1)
    assert task.sim.command_delay == 2 and task.sim.substep == 0.0005


def test_offset_needs_a_number_in_the_task():
    with pytest.raises(ConfigError, match=r"terrain\.boxes\.0\.center\.0"):
        _cells({"tasks": ["walk_flat"], "grid": {"terrain.boxes.0.center.0": {"offset": [0.1]}}})


def test_split_parts():
    cells, _ = _cells(
        {
            "tasks": ["walk_flat"],
            "grid": {"duration": [1.0, 2.0]},
            "plants": {"sim.servo.bandwidth": {"uniform": [10, 40]}},
            "draws": 4,
            "split": {"tuning": {"duration": [1.0], "draw": [0, 2]}},
        }
    )
    parts = [c.part for c in cells]
    assert parts == [TUNING, HELD_OUT, TUNING, HELD_OUT] + [HELD_OUT] * 4


def test_resolve_names_the_cell_and_field():
    cells, bases = _cells({"tasks": ["walk_flat"], "grid": {"sim.servo.bandwidth": [20.0, -1.0]}})
    resolve(cells[0], bases)
    with pytest.raises(
        ConfigError, match=r"cell 1 .*sim.servo.bandwidth: expected a finite number > 0"
    ):
        resolve(cells[1], bases)


def test_push_force_and_seed_axes():
    cells, bases = _cells(
        {"tasks": ["fall_forward"], "grid": {"actions.0.force.0": [200.0, 250.0], "seed": [0, 3]}}
    )
    tasks = [resolve(c, bases) for c in cells]
    assert [t.actions[0].force[0] for t in tasks] == [200.0, 200.0, 250.0, 250.0]
    assert [t.seed for t in tasks] == [0, 3, 0, 3]
    assert tasks[0].actions[0].force[1:] == (0.0, 0.0)
