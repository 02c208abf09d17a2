"""``wbcomp report``: the paper's experiments on every plant, results.json and the README block."""

from __future__ import annotations

import json
from pathlib import Path

import click


@click.command("report")
@click.option(
    "--out",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Results file to write (default: docs/results.json).",
)
@click.option(
    "--plant",
    "plants",
    multiple=True,
    help="Only this plant (repeatable: builtin, mujoco); default: every available one.",
)
@click.option(
    "--from",
    "source",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    default=None,
    help="Render an existing results file instead of running the experiments.",
)
@click.option(
    "--write-readme",
    is_flag=True,
    help="Rewrite the results block of README.md from the results.",
)
@click.option(
    "--readme",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    default=None,
    help="README to rewrite (default: README.md).",
)
def report(
    out: Path | None,
    plants: tuple[str, ...],
    source: Path | None,
    write_readme: bool,
    readme: Path | None,
) -> None:
    """Run Fig. 7a, 7b, 8a, 8b and the other shipped tasks on every plant; write results.json.

    Prints the Markdown block (results table and example output) the README carries
    between its results markers; --write-readme puts it there.
    """
    from ..runner.report import render_results, replace_block, run_report
    from .run import _summary

    if source is not None:
        results = json.loads(source.read_text(encoding="utf-8"))
    else:
        results = run_report(
            plants or None,
            console=_summary,
            progress=lambda what: click.echo(f"running {what}", err=True),
        )
        target = out or Path("docs/results.json")
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps(results, indent=2, ensure_ascii=False) + "\n", "utf-8")
        click.echo(f"wrote {target}", err=True)
    block = render_results(results)
    click.echo(block)
    if write_readme:
        path = readme or Path("README.md")
        path.write_text(replace_block(path.read_text(encoding="utf-8"), block), "utf-8")
        click.echo(f"rewrote the results block of {path}", err=True)
