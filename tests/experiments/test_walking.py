"""The walking experiments (ablation, robustness sweep) on short runs."""

import json

import pytest

from experiments import walking as ex
from wbcomp.exceptions import NameLookupError

SHORT = {"duration": 2.0}


@pytest.mark.slow
def test_sweep_runs_each_setting_and_tabulates_them():
    rows = ex.sweep(heights=(0.01,), positions=(0.0,), overrides=SHORT)
    assert [r["setting"] for r in rows] == list(ex.SWEEP_SETTINGS)
    assert [r["compliance"] for r in rows] == [True, False, True, True]
    table = ex.sweep_table(rows)
    header = table.splitlines()[0]
    for name in ex.SWEEP_SETTINGS:
        assert f"+0.00 m, compliance {name} |" in header + " |"
    assert table.splitlines()[2].startswith("| 1.0 cm |")
    summary = ex.sweep_summary(rows)
    assert summary.count("box runs upright") == 4
    # the robot stands for these 2 s in every setting (the box comes later)
    assert "compliance on: 1/1 box runs upright" in summary


def test_sweep_rejects_an_unknown_setting_before_running():
    with pytest.raises(NameLookupError, match="conformation only"):
        ex.sweep(heights=(0.01,), positions=(0.0,), settings=("conformation only",))


def test_sweep_table_reads_rows_without_a_setting_name():
    """Rows written without a setting name carry only ``compliance``."""
    row = {
        "height_m": 0.01,
        "position_m": 0.0,
        "fallen": False,
        "fall_time_s": None,
        "peak_fz_N": 500.0,
        "max_torso_tilt_deg": 1.0,
        "final_com_error_m": 0.01,
    }
    table = ex.sweep_table([{**row, "compliance": True}, {**row, "compliance": False}])
    assert "compliance on" in table and "compliance off" in table


@pytest.mark.slow
def test_ablation_and_command_line_write_their_files(tmp_path):
    rows = ex.ablation(tasks=("walk_flat",), variants={"conformation off": {}}, overrides=SHORT)
    assert rows[0]["variant"] == "conformation off" and not rows[0]["fallen"]
    assert "conformation off" in ex.ABLATION_VARIANTS
    assert ex.ABLATION_VARIANTS["position leveling off"] == {
        "controller.config.leveling.position_gain": 0.0
    }
    ex.main(
        [
            "sweep",
            "--out",
            str(tmp_path),
            "--heights",
            "0.01",
            "--positions",
            "0.0",
            "--settings",
            "off",
            "--quiet",
        ]
    )
    data = json.loads((tmp_path / "sweep.json").read_text())
    assert [r["setting"] for r in data] == ["off"]
    assert "compliance off: " in (tmp_path / "sweep.md").read_text()


@pytest.mark.slow
def test_sweep_with_box_shifts_counts_the_runs_per_cell():
    rows = ex.sweep(
        heights=(0.0, 0.01), positions=(0.0,), settings=("on",), overrides=SHORT,
        shifts=(-0.003, 0.003),
    )  # fmt: skip
    assert [(r["height_m"], r["shift_m"]) for r in rows] == [
        (0.0, 0.0),  # no box: one run
        (0.01, -0.003),
        (0.01, 0.003),
    ]
    table = ex.sweep_table(rows)
    assert "| 1.0 cm | 2/2 up; " in table
    assert "| 0.0 cm | ok; " in table
    assert "compliance on: 2/2 box runs upright" in ex.sweep_summary(rows)
