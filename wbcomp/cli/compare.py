"""``wbcomp compare``: a task on the built-in simulator and on MuJoCo, side by side."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import click

#: Headline metric -> (label, unit) of the table rows.
_ROWS = {
    "fallen": ("verdict", ""),
    "max_torso_tilt_deg": ("max torso tilt", "deg"),
    "peak_l_sole_N": ("peak force l_sole", "N"),
    "peak_r_sole_N": ("peak force r_sole", "N"),
    "peak_l_hand_N": ("peak force l_hand", "N"),
    "peak_r_hand_N": ("peak force r_hand", "N"),
    "peak_chest_N": ("peak force chest", "N"),
    "peak_l_sole_20ms_N": ("20 ms peak force l_sole", "N"),
    "peak_r_sole_20ms_N": ("20 ms peak force r_sole", "N"),
    "peak_l_hand_20ms_N": ("20 ms peak force l_hand", "N"),
    "peak_r_hand_20ms_N": ("20 ms peak force r_hand", "N"),
    "peak_chest_20ms_N": ("20 ms peak force chest", "N"),
    "max_dcm_error_m": ("max DCM error", "m"),
    "final_base_position_m": ("final base position", "m"),
    "realtime_factor": ("real-time factor", "x"),
}


def _cell(key: str, plant: dict[str, Any]) -> str:
    """Text of one headline metric of one plant."""
    value = plant[key]
    if key == "fallen":
        return f"falls at {plant['fall_time_s']:.2f} s" if value else "holds"
    if value is None:
        return "-"
    if isinstance(value, list):
        return "[" + ", ".join(f"{x:.3f}" for x in value) + "]"
    if key.endswith("_N"):
        return f"{value:.0f}"
    return f"{value:.3f}" if key.endswith("_m") else f"{value:.2f}"


def comparison_table(result: dict[str, Any]) -> str:
    """The side-by-side text table of :func:`wbcomp.runner.compare.compare_plants`'s result."""
    plants = list(result["plants"])
    rows = [("", *plants)]
    for key, (label, unit) in _ROWS.items():
        cells = [_cell(key, result["plants"][p]) for p in plants]
        rows.append((f"{label} [{unit}]" if unit else label, *cells))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = [
        f"{result['task']}" + (f" ({' '.join(result['overrides'])})" if result["overrides"] else "")
    ]
    for r in rows:
        cells = [
            f"{r[0]:<{widths[0]}}",
            *(f"{c:>{w}}" for c, w in zip(r[1:], widths[1:], strict=True)),
        ]
        lines.append("  " + "  ".join(cells).rstrip())
    return "\n".join(lines)


#: Columns of the Markdown table: one row per task and plant.
MARKDOWN_HEADER = (
    "| task | plant | verdict | max tilt [°] | peak sole l / r [N] | peak hand l / r, chest [N] "
    "| 20 ms peak sole l / r [N] | 20 ms peak hand l / r, chest [N] "
    "| max DCM error [m] | final base position [m] |\n|---|---|---|---|---|---|---|---|---|---|"
)


def markdown_rows(result: dict[str, Any]) -> list[str]:
    """Markdown rows (one per plant) of one task's result, or its error."""
    task = f"`{result['task']}`"
    if "error" in result:
        return [f"| {task} | both | cannot run: {result['error'][:80]} | | | | | | | |"]
    rows = []
    for name, plant in result["plants"].items():
        c = {key: _cell(key, plant) for key in _ROWS}
        rows.append(
            f"| {task} | {name} | {c['fallen']} | {c['max_torso_tilt_deg']} "
            f"| {c['peak_l_sole_N']} / {c['peak_r_sole_N']} "
            f"| {c['peak_l_hand_N']} / {c['peak_r_hand_N']} / {c['peak_chest_N']} "
            f"| {c['peak_l_sole_20ms_N']} / {c['peak_r_sole_20ms_N']} "
            f"| {c['peak_l_hand_20ms_N']} / {c['peak_r_hand_20ms_N']} / {c['peak_chest_20ms_N']} "
            f"| {c['max_dcm_error_m']} | {c['final_base_position_m']} |"
        )
    return rows


@click.command()
@click.argument("tasks", nargs=-1, required=True)
@click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="Override a task field on both plants, e.g. --set duration=2 --set robot=talos.",
)
@click.option("--seed", type=int, default=None, help="Replace the task seed.")
@click.option(
    "--json",
    "json_path",
    type=click.Path(path_type=Path),
    default=None,
    help="Also write the headline metrics of every task and plant to this JSON file.",
)
@click.option(
    "--markdown", is_flag=True, help="Print one Markdown table, a row per task and plant."
)
def compare(
    tasks: tuple[str, ...],
    overrides: tuple[str, ...],
    seed: int | None,
    json_path: Path | None,
    markdown: bool,
) -> None:
    """Run each TASK on the built-in simulator and on MuJoCo; print the headline metrics.

    Verdict, max torso tilt, peak sole, hand and chest forces (per tick and over 20 ms),
    max DCM error, final base position and real-time factor, one column per plant. A task
    that cannot run (an invalid task or override) is reported and the others still run;
    the exit status is then non-zero.
    """
    from ..exceptions import WbcompError
    from ..runner.compare import compare_plants

    results: list[dict[str, Any]] = []
    failed = []
    for task in tasks:
        try:
            result = compare_plants(task, overrides, seed)
        except WbcompError as exc:  # the next tasks still run
            failed.append(task)
            results.append({"task": task, "overrides": list(overrides), "error": str(exc)})
            if not markdown:
                click.echo(f"{task}: error: {exc}")
            continue
        results.append(result)
        if not markdown:
            click.echo(comparison_table(result))
    if markdown:
        click.echo(MARKDOWN_HEADER)
        for result in results:
            click.echo("\n".join(markdown_rows(result)))
    if json_path is not None:
        json_path.write_text(json.dumps(results, indent=2) + "\n")
    if failed:
        raise click.ClickException(f"could not run: {', '.join(failed)}")
