"""Walking with Meshcat: the walking controller over an unknown 2.5 cm box (paper Fig. 7(b)).

Runs the shipped ``walk_uneven`` task (``walk_flat`` if it is missing) through the runner,
streaming the simulation to a local Meshcat viewer (open the printed URL), and with
``--out`` also writes the standalone ``replay.html`` and the plots of the run::

    python demos/walking_meshcat.py                       # live view, real time
    python demos/walking_meshcat.py --no-viz --out runs/walk_demo
    python demos/walking_meshcat.py --task walk_flat --duration 4

What it does, in library calls: ``run_task(task, observers=[LiveViewObserver()])`` (see
:mod:`wbcomp.runner` and :mod:`wbcomp.viz`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from wbcomp.runner import run_task
from wbcomp.runner.task import available_tasks
from wbcomp.viz.plots import write_run_plots
from wbcomp.viz.run_hooks import write_run_replay

PREFERRED = ("walk_uneven", "walk_flat")


def pick_task(requested: str | None, preferred: tuple[str, ...] = PREFERRED) -> str | None:
    """The requested task, or the first shipped one of ``preferred`` (None if none is)."""
    if requested is not None:
        return requested
    shipped = available_tasks()
    return next((name for name in preferred if name in shipped), None)


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default=None, help="task name or file (default walk_uneven)")
    parser.add_argument("--duration", type=float, default=None, help="[s] shorten the task")
    parser.add_argument("--out", type=Path, default=None, help="write outputs, replay, plots")
    parser.add_argument("--no-viz", action="store_true", help="no live Meshcat viewer")
    parser.add_argument("--fast", action="store_true", help="do not slow down to real time")
    args = parser.parse_args(argv)

    task = pick_task(args.task)
    if task is None:
        print(f"no walking task shipped (tried {', '.join(PREFERRED)}); see `wbcomp list`")
        return 1
    overrides = [f"duration={args.duration}"] if args.duration is not None else []
    observers = []
    if not args.no_viz:
        from wbcomp.viz import LiveViewObserver

        observers.append(LiveViewObserver(announce=print, realtime=not args.fast))
    try:
        writers = [write_run_replay, write_run_plots]
        result = run_task(
            task, out_dir=args.out, overrides=overrides, observers=observers, writers=writers
        )
        m = result.metrics
        x0 = float(result.log["gt/com"][0, 0])
        x1 = float(result.log["gt/com"][-1, 0])
        fallen = f"fell at t = {m['fall_time_s']:.2f} s" if m["fallen"] else "stayed up"
        print(
            f"{task}: {m['duration_s']:.1f} s simulated ({m['realtime_factor']:.1f}x real time), "
            f"{fallen}; CoM moved {x1 - x0:.2f} m forward, max torso tilt "
            f"{m['max_torso_tilt_deg']:.1f} deg"
        )
        if "max_dcm_error_m" in m:
            print(f"max DCM error {1e3 * m['max_dcm_error_m']:.1f} mm")
        if result.out_dir is not None:
            print(f"replay: {result.out_dir / 'replay.html'}  plots: {result.out_dir / 'plots'}/")
        if observers and sys.stdin.isatty():
            input("Press Enter to close the viewer")
    finally:
        for observer in observers:
            observer.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
