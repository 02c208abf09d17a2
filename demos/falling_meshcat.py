"""Falling with Meshcat: protective fall forwards with compliant arms (paper Fig. 8).

Runs the shipped ``fall_forward`` task (a push on the back, fall detection, protective
motion, arm compliance on the virtual impact estimate of Eq. (32)), or ``arm_lowering``
(the robot on its knees lowered onto its hands, Fig. 8(a)) if that is the one shipped,
streaming it to a local Meshcat viewer; ``--out`` also writes ``replay.html`` and the
plots (hand heights, impact force, arm joint offsets and torques)::

    python demos/falling_meshcat.py
    python demos/falling_meshcat.py --no-viz --out runs/fall_demo

Without any falling task it says so and plays the planned protective motion itself
(:func:`wbcomp.falling.load_protective_motion`, kinematics only: the base follows the
reduced model), live or into ``--out/replay.html``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from wbcomp.runner import run_task
from wbcomp.runner.task import available_tasks
from wbcomp.viz.plots import write_run_plots
from wbcomp.viz.run_hooks import write_run_replay

PREFERRED = ("fall_forward", "arm_lowering")


def pick_task(requested: str | None, preferred: tuple[str, ...] = PREFERRED) -> str | None:
    """The requested task, or the first shipped one of ``preferred`` (None if none is)."""
    if requested is not None:
        return requested
    shipped = available_tasks()
    return next((name for name in preferred if name in shipped), None)


def planned_motion(fps: float = 100.0) -> tuple[Any, np.ndarray, np.ndarray]:
    """The robot, sample times (n,) [s] and configurations (n, nq) of the protective motion."""
    from wbcomp.falling import load_protective_motion
    from wbcomp.robot import load_robot

    robot = load_robot("bhr6p")
    motion = load_protective_motion(robot)
    times = np.arange(0.0, motion.duration + 0.5, 1.0 / fps)
    qs = np.array([motion.configuration(float(t)) for t in times])
    return robot, times, qs


def play_planned_motion(out: Path | None, viz: bool) -> int:
    """Show the committed protective motion (no simulation)."""
    robot, times, qs = planned_motion()
    print(f"protective motion of {robot.name}: {times[-1]:.2f} s, {len(times)} frames")
    if out is not None:
        from wbcomp.viz import write_replay_html

        path = write_replay_html(out / "replay.html", robot, times, qs, title="protective motion")
        print(f"replay: {path}")
    if viz:
        from wbcomp.viz import LiveViewer

        with LiveViewer(robot, realtime=True) as viewer:
            print(f"Meshcat viewer: {viewer.url}")
            for t, q in zip(times, qs, strict=True):
                viewer.update(float(t), q)
            if sys.stdin.isatty():
                input("Press Enter to close the viewer")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default=None, help="task name or file (default fall_forward)")
    parser.add_argument("--duration", type=float, default=None, help="[s] shorten the task")
    parser.add_argument("--out", type=Path, default=None, help="write outputs, replay, plots")
    parser.add_argument("--no-viz", action="store_true", help="no live Meshcat viewer")
    parser.add_argument("--fast", action="store_true", help="do not slow down to real time")
    args = parser.parse_args(argv)

    task = pick_task(args.task)
    if task is None:
        print(
            f"no falling task shipped (tried {', '.join(PREFERRED)}; see `wbcomp list`): "
            "playing the planned protective motion instead (kinematics, no simulation)"
        )
        return play_planned_motion(args.out, not args.no_viz)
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
        print(f"{task}: {m['duration_s']:.1f} s simulated ({m['realtime_factor']:.1f}x real time)")
        detected = m.get("detection_time_s")
        print("fall detected at " + (f"t = {detected:.3f} s" if detected is not None else "-"))
        peaks = {k: v for k, v in m["peak_contact_force_N"].items() if v > 0}
        print("peak contact force [N]: " + ", ".join(f"{k} {v:.0f}" for k, v in peaks.items()))
        if "peak_estimated_hand_force_N" in m:
            print(f"peak estimated hand force {m['peak_estimated_hand_force_N']:.0f} N")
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
