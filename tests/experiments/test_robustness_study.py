"""The walking requirement tabulated per backend and box height from a study table."""

from __future__ import annotations

import pandas as pd
import pytest

from experiments.robustness_study import (
    HEIGHT,
    draw_table,
    draws_to_markdown,
    height_table,
    required_rate,
    to_markdown,
)


def _table(ok_of):
    rows = []
    cell = 0
    for height in (0.025, 0.04):
        for backend in ("builtin", "mujoco"):
            for draw, part in ((0, "tuning"), (1, "held_out")):
                rows.append(
                    {"cell": cell, HEIGHT: height, "sim.backend": backend, "draw": draw,
                     "part": part, "ok": ok_of(height, backend, draw)}
                )  # fmt: skip
                cell += 1
    return pd.DataFrame(rows)


def test_required_rate_is_99_up_to_2_5_cm_and_95_above():
    assert required_rate(0.005) == required_rate(0.025) == 0.99
    assert required_rate(0.03) == required_rate(0.04) == 0.95


def test_rates_per_backend_height_and_part():
    after = _table(lambda h, b, d: not (h == 0.04 and b == "builtin" and d == 1))
    out = height_table(after).set_index(["backend", "part", "height_m"])
    assert out.loc[("builtin", "all", 0.04), "ok"] == 0.5
    assert out.loc[("builtin", "tuning", 0.04), "ok"] == 1.0
    assert out.loc[("all", "held_out", 0.04), "ok"] == 0.5
    assert out.loc[("mujoco", "all", 0.025), "ok"] == 1.0
    assert pd.isna(out["ok_before"]).all()
    text = to_markdown(height_table(after))
    assert "| builtin | all | 2/2 | **1/2** |" in text


def test_a_baseline_pairs_cells_and_counts_only_those_both_hold():
    after = _table(lambda h, b, d: True)
    before = _table(lambda h, b, d: b == "mujoco").iloc[:4]  # the 2.5 cm cells only
    out = height_table(after, before).set_index(["backend", "part", "height_m"])
    assert out.loc[("all", "all", 0.025), "cells"] == 4
    assert out.loc[("builtin", "all", 0.025), "ok_before"] == 0.0
    assert out.loc[("mujoco", "all", 0.025), "ok_before"] == pytest.approx(1.0)
    assert 0.04 not in out.index.get_level_values("height_m")
    assert "| builtin | all | 0/2 → 2/2 |" in to_markdown(height_table(after, before))


def test_draw_table_counts_lost_cells_per_backend_and_draw_beside_its_plant():
    table = _table(lambda h, b, d: not (b == "builtin" and d == 1))
    table["sim.servo.bandwidth"] = table["draw"].map({0: 20.0, 1: 35.0})
    stiff = table["draw"].map({0: 1e5, 1: 4e5})
    table["sole_stiffness"] = stiff.where(table["sim.backend"] == "builtin")
    out = draw_table(table).set_index(["sim.backend", "draw"])
    assert out.loc[("builtin", 1), "lost"] == 2 and out.loc[("builtin", 0), "lost"] == 0
    assert out.loc[("mujoco", 1), "cells"] == 2
    assert out.loc[("builtin", 1), "sim.servo.bandwidth"] == 35.0
    assert out.loc[("builtin", 1), "sole_stiffness"] == 4e5
    assert HEIGHT not in out.columns and "part" not in out.columns  # vary within a draw
    text = draws_to_markdown(draw_table(table))
    first = text.splitlines()[2]
    assert first == "| builtin | 1 | 2 | 2 | 35 | 4e+05 |"
    assert "| mujoco | 0 | 2 | 0 | 20 | - |" in text
