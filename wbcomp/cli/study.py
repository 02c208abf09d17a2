"""``wbcomp study FILE``: run a study's cells on Dask and summarise them."""

from __future__ import annotations

import dataclasses
import shutil
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import click


class CellProgress:
    """A one-line bar of finished cells on a terminal (nothing elsewhere)."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.start = time.perf_counter()
        self.failed = 0
        self._len = 0

    def __call__(self, done: int, total: int, record: Mapping[str, Any]) -> None:
        """Redraw after a finished cell."""
        metrics = record.get("metrics") or {}
        self.failed += bool(record.get("error")) or bool(metrics.get("fallen"))
        if not self.enabled:
            return
        width = 24
        filled = round(width * done / total)
        elapsed = time.perf_counter() - self.start
        eta = elapsed * (total - done) / done
        text = (
            f"cells [{'#' * filled}{'.' * (width - filled)}] {done}/{total}"
            f"  not ok {self.failed}  {elapsed:.0f} s  ETA {eta:.0f} s"
        )
        text = text[: max(shutil.get_terminal_size((80, 24)).columns - 1, 10)]
        sys.stderr.write("\r" + text + " " * max(self._len - len(text), 0))
        sys.stderr.flush()
        self._len = len(text)

    def close(self) -> None:
        """Erase the bar."""
        if self._len:
            sys.stderr.write("\r" + " " * self._len + "\r")
            sys.stderr.flush()
            self._len = 0


def _where(items: tuple[str, ...]) -> dict[str, Any]:
    from ..runner.task import parse_override

    return dict(parse_override(text) for text in items)


def _with_overrides(loaded: Any, items: tuple[str, ...]) -> Any:
    """The study with ``--set KEY=VALUE`` added to its ``overrides`` (every cell)."""
    if not items:
        return loaded
    overrides = {**loaded.config.overrides, **_where(items)}
    config = dataclasses.replace(loaded.config, overrides=overrides)
    return dataclasses.replace(loaded, config=config)


def _write_comparison(outcome: Any, loaded: Any, baseline: Path, folder: Path, quiet: bool) -> None:
    """Write ``folder/comparison.md``: the baseline's success rates beside ``outcome``'s."""
    from ..study.compare import compare_markdown
    from ..study.summary import read_table

    text = compare_markdown(read_table(baseline), outcome.table, loaded.config)
    (folder / "comparison.md").write_text(text + "\n")
    if not quiet:
        click.echo(text)


def _write_tasks(loaded: Any, filters: Mapping[str, Any], folder: Path) -> None:
    """Write ``folder/cell-NNNN.yaml``, the resolved task of every selected cell."""
    import yaml

    from ..study.cache import ResultCache
    from ..study.plan import plan_study

    plan = plan_study(loaded, ResultCache(folder / "cache"), filters)
    folder.mkdir(parents=True, exist_ok=True)
    for cell, task in zip(plan.cells, plan.tasks, strict=True):
        labels = ", ".join(f"{k}={v}" for k, v in cell.labels.items())
        head = f"# {loaded.name} cell {cell.index} ({cell.part or 'no split'}): {labels}\n"
        text = yaml.safe_dump(task.to_dict(), sort_keys=False)
        (folder / f"cell-{cell.index:04d}.yaml").write_text(head + text)
    click.echo(f"wrote {len(plan.cells)} task files to {folder}/")


@click.command()
@click.argument("file", type=click.Path(path_type=Path))
@click.option(
    "--out",
    "-o",
    "out",
    type=click.Path(path_type=Path),
    default=None,
    help="Output folder: cache, table, summary, plots (default: runs/study/<study name>).",
)
@click.option(
    "--workers",
    "-w",
    type=click.IntRange(min=1),
    default=None,
    help="Worker processes of the local cluster (default: this machine's cores).",
)
@click.option(
    "--scheduler",
    default=None,
    metavar="ADDRESS",
    help="Use the Dask scheduler at ADDRESS (tcp://host:8786) instead of a local cluster.",
)
@click.option(
    "--where",
    "where",
    multiple=True,
    metavar="AXIS=VALUE",
    help="Only the cells where AXIS has VALUE (repeatable), e.g. sim.backend=builtin.",
)
@click.option(
    "--set",
    "sets",
    multiple=True,
    metavar="KEY=VALUE",
    help="Override a task field in every cell (repeatable; value parsed as YAML), e.g. "
    "--set controller.config.step_adjustment.enabled=true.",
)
@click.option(
    "--baseline",
    type=click.Path(path_type=Path, file_okay=False),
    default=None,
    metavar="DIR",
    help="Also write comparison.md: these cells' success beside the same study's run in DIR.",
)
@click.option(
    "--dry-run", is_flag=True, help="Print the cell count and the estimated wall time; run nothing."
)
@click.option(
    "--tasks",
    "tasks_dir",
    type=click.Path(path_type=Path, file_okay=False),
    default=None,
    metavar="DIR",
    help="Write the resolved task file of every selected cell to DIR (cell-NNNN.yaml, for "
    "`wbcomp run DIR/cell-NNNN.yaml -o OUT` with its full log); run nothing.",
)
@click.option("--quiet", "-q", is_flag=True, help="No progress bar and no summary on stdout.")
def study(
    file: Path,
    out: Path | None,
    workers: int | None,
    scheduler: str | None,
    where: tuple[str, ...],
    sets: tuple[str, ...],
    baseline: Path | None,
    dry_run: bool,
    tasks_dir: Path | None,
    quiet: bool,
) -> None:
    """Run the study FILE: every cell (task x grid x plant) on Dask, resumable.

    Cells already stored in the output folder's cache are not run again (``--set`` changes
    the cells' tasks, hence their cache keys); a failing cell is recorded with its error.
    Writes results.parquet (or .csv), summary.md, heatmap.png; with ``--baseline DIR``
    also comparison.md (:mod:`wbcomp.study.compare`; DIR's table as that run wrote it).
    ``--tasks DIR`` writes the selected cells' task files instead, to rerun one cell alone.
    """
    from ..study import load_study, run_study
    from ..study.cache import ResultCache

    loaded = _with_overrides(load_study(file), sets)
    folder = out if out is not None else Path("runs") / "study" / loaded.name
    filters = _where(where)
    if tasks_dir is not None:
        _write_tasks(loaded, filters, tasks_dir)
        return
    if dry_run:
        from ..study.estimate import estimate_plan
        from ..study.plan import plan_study

        cache = ResultCache(folder / "cache")
        plan = plan_study(loaded, cache, filters)
        click.echo(estimate_plan(plan, cache, scheduler, workers).text())
        return
    bar = CellProgress(enabled=not quiet and sys.stderr.isatty())
    try:
        outcome = run_study(
            loaded, folder, workers=workers, scheduler=scheduler, where=filters, progress=bar
        )
    finally:
        bar.close()
    if not quiet:
        click.echo(outcome.summary)
    if baseline is not None:
        _write_comparison(outcome, loaded, baseline, folder, quiet)
    ran = outcome.submitted
    wall = outcome.timing["total_s"]
    click.echo(f"ran {ran} of {len(outcome.plan.cells)} cells in {wall:.1f} s; wrote {folder}/")
