"""``wbcomp run`` (simulate a task) and ``wbcomp list`` (the shipped tasks)."""

from __future__ import annotations

import contextlib
import math
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import click

#: Unit suffix of a metric name -> (unit shown, scale).
_UNITS: dict[str, tuple[str, float]] = {
    "s": ("s", 1.0),
    "m": ("m", 1.0),
    "deg": ("deg", 1.0),
    "rad": ("deg", 180.0 / math.pi),
    "N": ("N", 1.0),
    "Nm": ("N·m", 1.0),
    "J": ("J", 1.0),
    "mps": ("m/s", 1.0),
    "hz": ("Hz", 1.0),
}

#: Runner metrics shown in the table, in this order: key -> label.
_RUN_ROWS = {
    "max_torso_tilt_deg": "max torso tilt",
    "min_com_height_m": "min CoM height",
    "max_penetration_m": "max penetration",
    "final_base_position_m": "final base position",
}

#: Runner metrics not shown as rows (in the header, the verdict line or below).
_HIDDEN = {
    "task",
    "controller",
    "seed",
    "fallen",
    "fall_time_s",
    "duration_s",
    "wall_time_s",
    "realtime_factor",
    "peak_contact_force_N",
    "saturated_joints",
}


def _split_unit(key: str) -> tuple[str, str, float]:
    """``"max_dcm_error_m"`` -> ``("max dcm error", "m", 1.0)``."""
    if key.endswith("_N_m"):
        return key[: -len("_N_m")].replace("_", " "), "N·m", 1.0
    head, _, suffix = key.rpartition("_")
    if head and suffix in _UNITS:
        unit, scale = _UNITS[suffix]
        return head.replace("_", " "), unit, scale
    return key.replace("_", " "), "", 1.0


def _number(x: float) -> str:
    if not math.isfinite(x):
        return str(x)
    a = abs(x)
    if a >= 1000:
        return f"{x:.0f}"
    if a >= 10:
        return f"{x:.1f}"
    if a >= 0.01 or a == 0:
        return f"{x:.3f}"
    return f"{x:.2e}"


def _value(v: Any, unit: str, scale: float) -> tuple[str, str]:
    """Text of a metric value and its unit (small lengths in mm)."""
    if v is None:
        return "-", ""
    if isinstance(v, bool):
        return ("yes" if v else "no"), ""
    if isinstance(v, int) and scale == 1.0:
        return str(v), unit
    if isinstance(v, int | float):
        x = float(v) * scale
        if unit == "m" and 0 < abs(x) < 0.1:
            return _number(1e3 * x), "mm"
        return _number(x), unit
    if isinstance(v, list | tuple):
        if all(isinstance(e, int | float) and not isinstance(e, bool) for e in v) and len(v) <= 4:
            return "[" + ", ".join(f"{float(e) * scale:.3f}" for e in v) + "]", unit
        if all(isinstance(e, str) for e in v):
            return (", ".join(v) if v else "none"), ""
        return f"({len(v)} values)", unit
    return str(v), unit


def _blank(v: Any) -> bool:
    """No information: None, False, zero, empty, or a mapping of only such values."""
    if v is None or v is False:
        return True
    if isinstance(v, int | float):
        return v == 0
    if isinstance(v, Mapping):
        return all(_blank(e) for e in v.values())
    if isinstance(v, list | tuple | str):
        return len(v) == 0
    return False


def _rows(
    key: str, value: Any, suffix: str = "", parent: tuple[str, float] = ("", 1.0)
) -> Iterator[tuple[str, str, str]]:
    """Table rows ``(label, value, unit)`` of one metric.

    A mapping gives one row per informative entry (see :func:`_blank`), or a single
    ``none`` row if it has none; entries without a unit suffix take the mapping's unit.
    """
    label, unit, scale = _split_unit(key)
    if not unit:
        unit, scale = parent
    if isinstance(value, Mapping):
        entries = [(str(k), v) for k, v in value.items() if not _blank(v)]
        if not entries:
            yield f"{label}{suffix}", "none", ""
            return
        for sub, v in entries:
            for sub_label, text, shown in _rows(sub, v, "", (unit, scale)):
                yield f"{label} {sub_label}{suffix}", text, shown
        return
    text, shown = _value(value, unit, scale)
    yield f"{label}{suffix}", text, shown


def metric_rows(metrics: Mapping[str, Any]) -> list[tuple[str, str, str]]:
    """Rows ``(label, value, unit)`` of the metrics table of ``wbcomp run``.

    The runner's main metrics first (torso tilt, CoM height, penetration, final base
    position, peak contact forces of the bodies that touched something), then every
    controller metric, with the unit taken from the name's suffix (``_m``, ``_s``,
    ``_deg``, ``_N``; ``_rad`` shown in degrees, lengths under 0.1 m in millimetres).

    Args:
        metrics: The run's ``metrics.json`` content.
    """
    rows: list[tuple[str, str, str]] = []
    for key, label in _RUN_ROWS.items():
        if key in metrics:
            _, unit, scale = _split_unit(key)
            text, shown = _value(metrics[key], unit, scale)
            rows.append((label, text, shown))
    peaks = metrics.get("peak_contact_force_N") or {}
    if isinstance(peaks, Mapping):
        for body, f in peaks.items():
            if isinstance(f, int | float) and f > 0:
                rows.append((f"peak contact force {body}", _number(float(f)), "N"))
    for key, value in metrics.items():
        if key in _HIDDEN or key in _RUN_ROWS:
            continue
        prefix, _, name = key.rpartition("/")
        rows.extend(_rows(name, value, f" ({prefix})" if prefix else ""))
    return rows


def format_table(rows: list[tuple[str, str, str]], indent: str = "  ") -> str:
    """Aligned text table: labels left, values right, units left."""
    if not rows:
        return ""
    w_label = max(len(r[0]) for r in rows)
    w_value = max(len(r[1]) for r in rows)
    return "\n".join(
        f"{indent}{label:<{w_label}}  {value:>{w_value}} {unit}".rstrip()
        for label, value, unit in rows
    )


def artefact_writers() -> tuple[Any, ...]:
    """The writers of ``replay.html`` and ``plots/`` the command adds to every output folder.

    Imported here, not by the runner, so that running a task from a library imports no
    viewer and no matplotlib.
    """
    from ..viz.plots import write_run_plots
    from ..viz.run_hooks import write_run_replay

    return (write_run_replay, write_run_plots)


def _written(out_dir: Path) -> str:
    """``metrics.json, log.npz, task.yaml, replay.html, plots/ (4 PNG)``: what the run wrote."""
    order = ["metrics.json", "log.npz", "task.yaml", "replay.html"]
    names = sorted(p.name for p in out_dir.iterdir())
    parts = [n for n in order if n in names]
    parts += [n for n in names if n not in order and not (out_dir / n).is_dir()]
    for n in names:
        if (out_dir / n).is_dir():
            count = len(list((out_dir / n).glob("*.png")))
            parts.append(f"{n}/ ({count} PNG)" if count else f"{n}/")
    return ", ".join(parts)


def _summary(result: Any) -> str:
    m = result.metrics
    fallen = f"yes at t={m['fall_time_s']:.3f} s" if m["fallen"] else "no"
    lines = [
        f"{result.name}: {m['duration_s']:.2f} s simulated in {m['wall_time_s']:.2f} s "
        f"({m['realtime_factor']:.1f}x real time), controller {m['controller']!r}, "
        f"seed {m['seed']}",
        f"  fallen: {fallen}",
        format_table(metric_rows(m)),
    ]
    if m.get("saturated_joints"):
        lines.append(f"  torque-saturated joints: {', '.join(m['saturated_joints'])}")
    if result.out_dir is not None:
        lines.append(f"  wrote {result.out_dir}/: {_written(Path(result.out_dir))}")
    return "\n".join(line for line in lines if line)


def _is_terminal(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def _kernels_cached() -> bool:
    """Whether the simulator's numba kernels have an on-disk cache (or none is needed)."""
    import os

    if os.environ.get("NUMBA_CACHE_DIR") or os.environ.get("NUMBA_DISABLE_JIT") == "1":
        return True  # a cache elsewhere, or no compilation: nothing to announce
    try:
        import numba  # noqa: F401
    except ImportError:
        return True  # the numpy fallback compiles nothing
    from .. import sim

    return any((Path(sim.__file__).parent / "__pycache__").glob("_kernels.*.nbi"))


@click.command()
@click.argument("task")
@click.option(
    "--out",
    "-o",
    "out",
    type=click.Path(path_type=Path),
    default=None,
    help="Folder for metrics.json, log.npz, task.yaml, replay.html and plots/ "
    "(default: write nothing).",
)
@click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="Override a task field, e.g. --set duration=2 --set sim.servo.model=ideal "
    "(value parsed as YAML; repeatable).",
)
@click.option("--seed", type=int, default=None, help="Replace the task seed.")
@click.option(
    "--backend",
    type=click.Choice(["builtin", "mujoco"]),
    default=None,
    help="The plant: the built-in simulator or MuJoCo (default: the task's sim.backend).",
)
@click.option(
    "--viz",
    is_flag=True,
    help="Watch the run live in a local Meshcat viewer (prints its URL; nothing opens without).",
)
@click.option("--quiet", "-q", is_flag=True, help="Print nothing on success (no progress bar).")
def run(
    task: str,
    out: Path | None,
    overrides: tuple[str, ...],
    seed: int | None,
    backend: str | None,
    viz: bool,
    quiet: bool,
) -> None:
    """Simulate TASK (a task file or a shipped task name, see `wbcomp list`).

    Prints a metrics table at the end; a progress bar is drawn on runs longer than a
    second when the output is a terminal.
    """
    from ..runner.run import run_task

    if backend is not None:
        overrides = (*overrides, f"sim.backend={backend}")
    observers: list[Any] = []
    if viz:
        from ..viz import LiveViewObserver

        observers.append(LiveViewObserver(announce=click.echo))
    progress = None
    if not quiet and _is_terminal(sys.stdout) and _is_terminal(sys.stderr):
        from ..viz.progress import ProgressObserver

        progress = ProgressObserver(sys.stderr)
        observers.append(progress)
    if not quiet and not _kernels_cached():
        click.echo(
            "compiling the numba kernels (first run on this machine, 10-20 s; cached after)",
            err=True,
        )
    try:
        result = run_task(
            task,
            out_dir=out,
            overrides=overrides,
            seed=seed,
            observers=observers,
            writers=artefact_writers(),
        )
        if progress is not None:
            progress.close()
        if not quiet:
            click.echo(_summary(result))
        if viz and _is_terminal(sys.stdin):
            with contextlib.suppress(EOFError, KeyboardInterrupt):
                click.echo("Press Enter to close the viewer", nl=False)
                input()
    finally:
        for observer in observers:
            close = getattr(observer, "close", None)
            if close is not None:
                close()


def _task_rows() -> list[tuple[str, str, str, str]]:
    """``(name, duration, controller, description)`` of every shipped task."""
    from ..exceptions import WbcompError
    from ..runner.task import available_tasks, load_task

    rows = []
    for name, description in available_tasks().items():
        try:
            cfg = load_task(name).config
            duration, controller = f"{cfg.duration:g} s", cfg.controller.name
        except WbcompError:
            duration, controller = "?", "(invalid task file)"
        rows.append((name, duration, controller, description))
    return rows


@click.command("list")
@click.option("--markdown", is_flag=True, help="Print a Markdown table (for documentation).")
def list_tasks(markdown: bool) -> None:
    """List the shipped tasks: name, duration, controller and description."""
    rows = _task_rows()
    if markdown:
        click.echo("| task | description | controller | duration |")
        click.echo("|---|---|---|---|")
        for name, duration, controller, description in rows:
            text = description.replace("|", "\\|")
            click.echo(f"| `{name}` | {text} | `{controller}` | {duration} |")
        return
    if not rows:
        return
    w = [max(len(r[i]) for r in rows) for i in range(3)]
    for name, duration, controller, description in rows:
        click.echo(f"{name:<{w[0]}}  {duration:>{w[1]}}  {controller:<{w[2]}}  {description}")
