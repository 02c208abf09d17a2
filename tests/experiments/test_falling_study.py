"""The forward-fall targets tabulated from a study table."""

from __future__ import annotations

import pandas as pd
import pytest

from experiments.falling_study import falling_targets, load_results, to_markdown


@pytest.fixture
def table():
    rows = []
    for draw, part in ((0, "tuning"), (1, "held_out")):
        for mode, hand, margin, ok in (
            ("compliant", 600.0 + 100 * draw, 0.5, True),
            ("rigid", 1000.0, 0.3 - 0.2 * draw, draw == 0),
            ("compliant_no_rest", 900.0, 0.0, True),
            ("rigid_no_rest", 1000.0, 0.0, True),
        ):
            rows.append(
                {"sim.backend": "builtin", "draw": draw, "part": part, "mode": mode, "ok": ok,
                 "peak_hand_force_N": hand, "rest_arm_torque_margin": margin}
            )  # fmt: skip
    return pd.DataFrame(rows)


def test_cut_is_paired_with_the_rigid_arms_on_the_same_plant(table):
    out = falling_targets(table).set_index(["part", "mode"])
    assert out.loc[("all", "compliant"), "hand_cut_median"] == pytest.approx(0.35)  # 40, 30 %
    assert out.loc[("tuning", "compliant"), "hand_cut_median"] == pytest.approx(0.4)
    assert out.loc[("held_out", "compliant_no_rest"), "hand_cut_median"] == pytest.approx(0.1)
    assert pd.isna(out.loc[("all", "rigid"), "hand_cut_median"])
    assert out.loc[("all", "rigid"), "chest_off"] == 0.5
    assert out.loc[("all", "rigid"), "margin_ok"] == 0.5  # 0.3 and 0.1 against 20 %
    assert "| builtin | all | compliant | 2 | 100 % | 650 | 35 % | 100 % | 0.50 |" in to_markdown(
        falling_targets(table)
    )


def test_load_results_reads_csv(tmp_path, table):
    table.to_csv(tmp_path / "results.csv", index=False)
    assert len(load_results(tmp_path)) == len(table)
