"""The walking requirement tabulated per backend and box height from a study table."""

from __future__ import annotations

import pandas as pd
import pytest

from experiments.robustness_study import HEIGHT, height_table, required_rate, to_markdown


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
