"""The report's verdicts, its rendering and the README block it rewrites (no simulation)."""

from types import SimpleNamespace

import pytest

from wbcomp.exceptions import ConfigError, ParameterError
from wbcomp.runner.report import (
    BEGIN,
    END,
    EXPERIMENTS,
    available_plants,
    plant_overrides,
    render_results,
    replace_block,
    run_entry,
)

_BY_TASK = {e.task: e for e in EXPERIMENTS}


def _result(metrics, boxes=(), walking=None):
    task = SimpleNamespace(
        terrain=SimpleNamespace(boxes=[SimpleNamespace(height=h) for h in boxes]),
        controller=SimpleNamespace(config={"walking": walking} if walking else {}),
    )
    return SimpleNamespace(metrics=metrics, task=task)


def test_the_paper_experiments_are_covered():
    figures = {e.figure for e in EXPERIMENTS}
    assert {"Fig. 7a", "Fig. 7b", "Fig. 8a", "Fig. 8b"} <= figures
    for e in EXPERIMENTS:
        assert e.source.startswith("paper" if e.figure else ("paper", "not an experiment"))


def test_every_shipped_task_is_in_the_report():
    from wbcomp.runner.task import available_tasks

    assert {e.task for e in EXPERIMENTS} == set(available_tasks())


def test_walking_verdict_follows_the_fall_and_reads_the_conditions():
    exp = _BY_TASK["walk_uneven"]
    up = run_entry(
        exp,
        _result(
            {"fallen": False, "max_torso_tilt_deg": 4.5, "max_dcm_error_m": 0.25},
            boxes=[0.025],
            walking={"step_length": 0.3, "step_time": 0.8},
        ),
    )
    assert up["verdict"] == "pass"
    assert up["conditions"]["obstacle_height_m"] == pytest.approx(0.025)
    assert up["conditions"]["speed_kmh"] == pytest.approx(1.35)
    down = run_entry(exp, _result({"fallen": True, "fall_time_s": 5.0}))
    assert down["verdict"] == "fail" and down["fall_time_s"] == 5.0
    assert down["metrics"]["max_torso_tilt_deg"] is None


def test_fall_verdict_needs_the_chest_off_the_ground_and_the_robot_at_rest():
    exp = _BY_TASK["fall_forward"]
    good = {"fallen": True, "peak_chest_force_N": 0.0, "came_to_rest": True}
    assert run_entry(exp, _result(good))["verdict"] == "pass"
    chest = run_entry(exp, _result({**good, "peak_chest_force_N": 1745.0}))
    assert (chest["verdict"], chest["verdict_text"]) == ("fail", "chest hits the ground")
    moving = run_entry(exp, _result({**good, "came_to_rest": False}))
    assert moving["verdict_text"] == "chest off the ground, not at rest"


def test_arm_lowering_verdict_needs_the_hands_off_the_ground():
    exp = _BY_TASK["arm_lowering"]
    good = {"fallen": False, "peak_hand_force_N": 0.0, "peak_chest_force_N": 0.0}
    assert run_entry(exp, _result(good))["verdict"] == "pass"
    touched = run_entry(exp, _result({**good, "peak_hand_force_N": 961.0, "fallen": True}))
    assert (touched["verdict"], touched["verdict_text"]) == ("fail", "hands on the ground")


def _results():
    exp = _BY_TASK["stand_on_obstacle"]
    entry = run_entry(exp, _result({"fallen": False, "max_torso_tilt_deg": 1.213}, boxes=[0.025]))
    return {
        "plants": ["builtin"],
        "unavailable_plants": {"mujoco": "sim.backend: unknown key"},
        "experiments": [
            {
                "task": exp.task,
                "figure": exp.figure,
                "paper": {"text": exp.paper, "source": exp.source, "values": dict(exp.values)},
                "headlines": [h.__dict__ for h in exp.headlines],
                "runs": {"builtin": entry},
            }
        ],
        "example": {"command": "wbcomp run stand_on_obstacle", "output": "stand_on_obstacle: ..."},
    }


def test_render_results_tabulates_every_run_and_the_example():
    text = render_results(_results())
    assert "| task | the paper | built-in |" in text
    assert "| Fig. 7a `stand_on_obstacle`, box 2.5 cm |" in text
    assert "(box 2.5 cm; paper, Sec. V-B)" in text
    assert "| ✓ stands: max torso tilt 1.21°, foot offset recovery – |" in text
    assert "Plants not available to this run of `wbcomp report`: MuJoCo." in text
    assert "$ wbcomp run stand_on_obstacle\nstand_on_obstacle: ..." in text


def test_replace_block_keeps_the_text_around_the_markers():
    text = f"head\n{BEGIN}\nold\n{END}\ntail\n"
    assert replace_block(text, "new") == f"head\n{BEGIN}\nnew\n{END}\ntail\n"
    with pytest.raises(ConfigError, match="markers"):
        replace_block("no markers", "new")


def test_plants_are_detected_from_the_task_files():
    status = available_plants()
    assert status["builtin"] is None
    assert set(status) == {"builtin", "mujoco"}
    assert plant_overrides("mujoco") == ("sim.backend=mujoco",)
    with pytest.raises(ParameterError, match="plant"):
        plant_overrides("gazebo")
