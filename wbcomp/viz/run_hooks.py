"""Viewers plugged into the runner: a live-view observer and the ``replay.html`` writer.

``wbcomp run TASK --viz`` adds a :class:`LiveViewObserver` to the run (nothing is started
without it); every `wbcomp run --out` folder gets ``replay.html`` from
:func:`write_run_replay` (the command line passes it to ``run_task(writers=...)``). Both
draw the ground truth (configuration, CoM, one force arrow per contact body at its centre
of pressure), the terrain of the task, and every 3-vector the controller reports under a
marker-like name (``com_des``, ``dcm``, ``vrp_ref``, ...; see :func:`marker_key`).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import ParameterError
from ..runner.run import RunObserver
from .live import LiveViewer
from .replay import write_replay_html
from .scene import SceneStyle

_MARKER_NAME = re.compile(
    r"^(com|dcm|vrp|zmp|cmp|cop)"
    r"(_(des|ref|desired|target|plan|planned|cmd|meas|measured|est|estimated))?$"
)


def marker_key(key: str) -> str | None:
    """Marker name of a controller info key, or None if it is not a point to draw.

    Keys whose last ``/``-separated part is com, dcm, vrp, zmp, cmp or cop, optionally
    with a desired/measured suffix (``_des``, ``_ref``, ``_target``, ``_plan``, ``_cmd``,
    ``_meas``, ``_est``...), are points: ``"dcm_des"`` -> ``"dcm_des"``,
    ``"walking/vrp"`` -> ``"vrp"``; offsets, errors or rates (``"com_offset"``) are not.
    A controller's own ``"com"`` becomes ``"com_ctrl"`` (the true CoM is drawn as
    ``"com"``).

    Args:
        key: ``Command.info`` key (without the ``ctrl/`` prefix of the log).

    Returns:
        The marker name, or None.
    """
    name = key.rsplit("/", 1)[-1].lower()
    if not _MARKER_NAME.match(name):
        return None
    return "com_ctrl" if name == "com" else name


def info_markers(info: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """The marker-like 3-vectors of one ``Command.info``."""
    out: dict[str, np.ndarray] = {}
    for key, value in info.items():
        name = marker_key(key)
        if name is None:
            continue
        arr = np.asarray(value, dtype=float)
        if arr.shape == (3,):
            out[name] = arr
    return out


def replay_inputs(
    log: Mapping[str, np.ndarray],
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], dict[str, tuple[np.ndarray, np.ndarray]]]:
    """Times, true configurations, markers and contact forces of a run log (``log.npz``).

    Args:
        log: The runner's log (see :mod:`wbcomp.runner.log` for the keys).

    Returns:
        ``(t (N,), q (N, nq), markers name -> (N, 3), forces body -> (cop (N, 3), force (N, 3)))``.
    """
    for key in ("t", "gt/q"):
        if key not in log:
            raise ParameterError("log", sorted(log)[:8], f"has no {key!r} entry (not a run log?)")
    t = np.asarray(log["t"], dtype=float)
    q = np.asarray(log["gt/q"], dtype=float)
    markers: dict[str, np.ndarray] = {}
    if "gt/com" in log:
        markers["com"] = np.asarray(log["gt/com"], dtype=float)
    for key in log:
        if not key.startswith("ctrl/"):
            continue
        name = marker_key(key[len("ctrl/") :])
        arr = np.asarray(log[key])
        if name is not None and arr.shape == (t.size, 3):
            markers[name] = arr.astype(float)
    forces: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    bodies = sorted({k.split("/")[2] for k in log if k.startswith("gt/contact/")})
    for body in bodies:
        force, cop = log.get(f"gt/contact/{body}/force"), log.get(f"gt/contact/{body}/cop")
        if force is not None and cop is not None:
            forces[body] = (np.asarray(cop, dtype=float), np.asarray(force, dtype=float))
    return t, q, markers, forces


def write_replay_from_log(
    path: str | Path,
    robot: Any,
    log: Mapping[str, np.ndarray],
    *,
    terrain: Any = None,
    footsteps: Any = (),
    fps: float = 30.0,
    style: SceneStyle | None = None,
    title: str | None = None,
) -> Path:
    """Write ``replay.html`` of a run log (the runner's ``log.npz``, loaded or in memory).

    Args:
        path: Output file.
        robot: The robot of the run.
        log: The log arrays.
        terrain: The task's ``TerrainConfig`` (or boxes), drawn as in the simulation.
        footsteps: Planned footholds to draw, if known.
        fps: Replay frame rate [1/s].
        style: Colours and scales.
        title: Page title.

    Returns:
        The path written.
    """
    t, q, markers, forces = replay_inputs(log)
    return write_replay_html(
        path,
        robot,
        t,
        q,
        terrain_boxes=terrain if terrain is not None else (),
        markers=markers,
        forces=forces,
        footsteps=footsteps,
        fps=fps,
        style=style,
        title=title,
    )


def write_run_replay(folder: Path, result: Any) -> None:
    """Runner output writer: ``folder/replay.html`` of a finished run.

    Pass it to ``run_task(writers=...)`` (``wbcomp run --out`` does).

    Args:
        folder: The run's (temporary) output folder.
        result: The ``wbcomp.runner.RunResult``.
    """
    from ..robot import load_robot

    robot = load_robot(result.task.robot)
    write_replay_from_log(
        Path(folder) / "replay.html",
        robot,
        result.log,
        terrain=result.task.terrain,
        title=f"wbcomp {result.name} ({robot.name})",
    )


class LiveViewObserver(RunObserver):
    """Run observer streaming the run to a Meshcat server (``wbcomp run --viz``).

    Implements the ``wbcomp.runner.RunObserver`` hooks. The server starts in
    :meth:`start` (not before) and stops in :meth:`close`; :meth:`end` only shows the
    last frame, so the caller decides how long the view stays up.

    Args:
        fps: Frames per second of simulated time [1/s].
        realtime: Do not run ahead of the wall clock (watchable speed).
        zmq_url: Use a running Meshcat server instead of starting one.
        open_browser: Open the viewer page in the default browser.
        footsteps: Planned footholds to draw, if known.
        announce: Called with the viewer URL once the server is up (e.g. ``click.echo``).
        style: Colours and scales.
    """

    def __init__(
        self,
        *,
        fps: float = 30.0,
        realtime: bool = True,
        zmq_url: str | None = None,
        open_browser: bool = False,
        footsteps: Any = (),
        announce: Callable[[str], None] | None = None,
        style: SceneStyle | None = None,
    ) -> None:
        self.fps = fps
        self.realtime = realtime
        self.zmq_url = zmq_url
        self.open_browser = open_browser
        self.footsteps = footsteps
        self.announce = announce
        self.style = style
        self.viewer: LiveViewer | None = None
        self._last: tuple[Any, Mapping[str, Any]] | None = None

    @property
    def url(self) -> str | None:
        """Viewer page address, once started."""
        return self.viewer.url if self.viewer is not None else None

    def start(self, sim: Any, task: Any) -> None:
        """Start (or reuse) the server and draw the robot and the task's terrain."""
        if self.viewer is None:
            self.viewer = LiveViewer(
                sim.robot,
                terrain_boxes=task.config.terrain,
                footsteps=self.footsteps,
                fps=self.fps,
                realtime=self.realtime,
                zmq_url=self.zmq_url,
                open_browser=self.open_browser,
                style=self.style,
            )
            if self.announce is not None:
                self.announce(f"Meshcat viewer: {self.viewer.url}")
        else:
            self.viewer.set_terrain(task.config.terrain)
            self.viewer.set_footsteps(self.footsteps)

    def tick(self, k: int, obs: Any, gt: Any, command: Any) -> None:
        """Show the ground truth and the controller's markers (throttled to ``fps``)."""
        if self.viewer is None:
            return
        info = getattr(command, "info", None) or {}
        self._last = (gt, info)
        self.viewer.show(gt, markers=info_markers(info))

    def end(self, result: Any) -> None:
        """Show the final state (the viewer stays up until :meth:`close`)."""
        if self.viewer is not None and self._last is not None:
            gt, info = self._last
            self.viewer.show(gt, markers=info_markers(info), force=True)

    def close(self) -> None:
        """Stop the Meshcat server."""
        if self.viewer is not None:
            self.viewer.close()
            self.viewer = None

    def __enter__(self) -> LiveViewObserver:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
