"""The targets of the forward fall across plants, from the table of ``studies/falling.yaml``.

``wbcomp study studies/falling.yaml -o DIR`` writes ``DIR/results.parquet`` (one row per
cell: the ``mode`` case, the backend, the plant draw, the metrics); this module reads it and
tabulates, per backend and part (tuning, held out) and per arm mode with and without the
resting posture:

* the share of runs with the chest off the ground (target ≥ 95 %);
* the median peak hand force, and the median of the paired cut against the rigid arms on
  the same plant (same backend and draw; target ≥ 40 %);
* the share of runs whose every arm joint keeps ≥ 20 % torque margin at rest, and the
  median margin.

Command line::

    python -m experiments.falling_study DIR
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

__all__ = ["falling_targets", "load_results", "to_markdown"]

#: Compliant mode -> the rigid mode it is paired with.
PAIRS = {
    "compliant": "rigid",
    "compliant_no_rest": "rigid_no_rest",
    "compliant_reextend": "rigid",
    "compliant_no_lead": "rigid",
}
#: Smallest resting torque margin that counts (the requirement's 20 %).
MARGIN = 0.2


def load_results(folder: str | Path) -> pd.DataFrame:
    """The study table (``results.parquet`` or ``results.csv``) in ``folder``."""
    folder = Path(folder)
    parquet = folder / "results.parquet"
    return pd.read_parquet(parquet) if parquet.is_file() else pd.read_csv(folder / "results.csv")


def _cut(table: pd.DataFrame, mode: str) -> pd.Series:
    """Per cell of ``mode``: 1 − its peak hand force / the rigid pair's on the same plant."""
    keys = ["sim.backend", "draw"]
    mine = table[table["mode"] == mode].set_index(keys)["peak_hand_force_N"]
    rigid = table[table["mode"] == PAIRS[mode]].set_index(keys)["peak_hand_force_N"]
    return (1.0 - mine / rigid.reindex(mine.index)).dropna()


def falling_targets(table: pd.DataFrame) -> pd.DataFrame:
    """One row per (backend, part, mode): chest-off share, hand force and cut, rest margin."""
    rows = []
    parts = {"all": table, **{str(p): g for p, g in table.groupby("part")}}
    for part, group in parts.items():
        for (backend, mode), sel in group.groupby(["sim.backend", "mode"], sort=True):
            margin = sel["rest_arm_torque_margin"]
            cut = _cut(group[group["sim.backend"] == backend], mode) if mode in PAIRS else None
            rows.append(
                {
                    "backend": backend,
                    "part": part,
                    "mode": mode,
                    "runs": len(sel),
                    "chest_off": float(sel["ok"].mean()),
                    "hand_median_N": float(sel["peak_hand_force_N"].median()),
                    "hand_cut_median": None if cut is None or cut.empty else float(cut.median()),
                    "margin_ok": float((margin >= MARGIN).mean()),
                    "margin_median": float(margin.median()),
                }
            )
    return pd.DataFrame(rows)


def to_markdown(targets: pd.DataFrame) -> str:
    """The table of :func:`falling_targets` in Markdown."""
    header = (
        "| backend | part | mode | runs | chest off | hand peak, median [N] "
        "| hand cut vs rigid, median | margin ≥ 20 % | margin, median |"
    )
    lines = [header, "|" + "---|" * 9]
    for r in targets.itertuples():
        cut = "–" if pd.isna(r.hand_cut_median) else f"{100 * r.hand_cut_median:.0f} %"
        lines.append(
            f"| {r.backend} | {r.part} | {r.mode} | {r.runs} | {100 * r.chest_off:.0f} % "
            f"| {r.hand_median_N:.0f} | {cut} | {100 * r.margin_ok:.0f} % "
            f"| {r.margin_median:.2f} |"
        )
    return "\n".join(lines)


def main() -> None:  # pragma: no cover - command line
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", help="output folder of wbcomp study studies/falling.yaml")
    args = parser.parse_args()
    print(to_markdown(falling_targets(load_results(args.folder))))


if __name__ == "__main__":  # pragma: no cover
    main()
