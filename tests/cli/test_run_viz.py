"""`wbcomp run`: --viz off by default, the --viz path, progress bar, metrics table, outputs."""

from __future__ import annotations

import io
import os
from typing import ClassVar

import meshcat
import pytest

from wbcomp.cli import main
from wbcomp.cli.run import format_table, metric_rows
from wbcomp.runner.run import RunObserver
from wbcomp.viz import live, run_hooks
from wbcomp.viz.progress import ProgressObserver


def run_cli(capsys, *args):
    with pytest.raises(SystemExit) as info:
        main(list(args))
        raise SystemExit(0)
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


class FakeViewer(RunObserver):
    """Stands in for LiveViewObserver: records the hooks, starts no server."""

    instances: ClassVar[list[FakeViewer]] = []

    def __init__(self, announce=None, **kwargs):
        self.announce = announce
        self.events: list[str] = []
        self.ticks = 0
        FakeViewer.instances.append(self)

    def start(self, sim, task):
        self.events.append("start")
        self.announce("Meshcat viewer: http://127.0.0.1:7000/static/")

    def tick(self, k, obs, gt, command):
        self.ticks += 1

    def end(self, result):
        self.events.append("end")

    def close(self):
        self.events.append("close")


class FakeTTY(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture()
def no_server(monkeypatch):
    """Any attempt to start or reach a Meshcat server fails the test."""

    def fail(*args, **kwargs):
        raise AssertionError("a Meshcat server was started")

    monkeypatch.setattr(meshcat, "Visualizer", fail)
    monkeypatch.setattr(meshcat.visualizer, "ViewerWindow", fail)
    monkeypatch.setattr(live.LiveViewer, "__init__", fail)
    monkeypatch.setattr(run_hooks.LiveViewObserver, "__init__", fail)


@pytest.fixture()
def fake_viewer(monkeypatch):
    FakeViewer.instances.clear()
    monkeypatch.setattr(run_hooks, "LiveViewObserver", FakeViewer)
    return FakeViewer.instances


@pytest.mark.slow
def test_viz_is_off_by_default(capsys, tmp_path, no_server):
    code, out, err = run_cli(capsys, "run", "drop", "--set", "duration=0.2", "--out", str(tmp_path))
    assert code == 0, err
    assert "Meshcat" not in out and "Press Enter" not in out
    assert (tmp_path / "replay.html").is_file()  # the offline replay needs no server


def test_viz_streams_the_run_and_closes(capsys, fake_viewer):
    code, out, err = run_cli(capsys, "run", "drop", "--set", "duration=0.2", "--viz")
    assert code == 0, err
    (viewer,) = fake_viewer
    assert viewer.events == ["start", "end", "close"]
    assert viewer.ticks == 50  # every control tick of 0.2 s at 4 ms
    assert out.startswith("Meshcat viewer: http://127.0.0.1:7000/static/\n")
    assert "Press Enter" not in out  # stdin is not a terminal: no prompt, no wait


def test_viz_waits_for_enter_on_a_terminal(capsys, fake_viewer, monkeypatch):
    monkeypatch.setattr("sys.stdin", FakeTTY("\n"))
    code, out, _ = run_cli(capsys, "run", "drop", "--set", "duration=0.1", "--viz", "--quiet")
    assert code == 0
    assert "Press Enter to close the viewer" in out
    assert fake_viewer[0].events[-1] == "close"


def test_viz_closed_when_the_run_fails(capsys, fake_viewer):
    code, _, err = run_cli(capsys, "run", "drop", "--viz", "--set", "sim.servo.bandwith=3")
    assert code == 2 and "bandwith" in err
    assert fake_viewer[0].events == ["close"]


def test_no_progress_bar_when_not_a_terminal(capsys, monkeypatch):
    def fail(*args, **kwargs):
        raise AssertionError("progress bar created although stdout is not a terminal")

    monkeypatch.setattr(ProgressObserver, "__init__", fail)
    code, out, err = run_cli(capsys, "run", "drop", "--set", "duration=0.1")
    assert code == 0 and "\r" not in out + err


@pytest.mark.slow
def test_summary_table_and_written_files(capsys, tmp_path):
    out_dir = tmp_path / "drop"
    code, out, err = run_cli(capsys, "run", "drop", "--set", "duration=0.3", "--out", str(out_dir))
    assert code == 0, err
    lines = out.splitlines()
    assert lines[1] == "  fallen: no"
    table = [line for line in lines if line.startswith("  ") and line.rstrip().endswith(" deg")]
    assert any(line.split()[:3] == ["max", "torso", "tilt"] for line in table)
    # Values right-aligned in one column.
    rows = [line for line in lines if "peak contact force" in line or "min CoM height" in line]
    ends = {len(line.rstrip().rsplit(" ", 1)[0]) for line in rows}
    assert len(rows) >= 3 and len(ends) == 1
    wrote = lines[-1]
    n_png = len(list((out_dir / "plots").glob("*.png")))
    assert n_png >= 2
    assert wrote == (
        f"  wrote {out_dir}/: metrics.json, log.npz, task.yaml, replay.html, plots/ ({n_png} PNG)"
    )
    mask = os.umask(0)
    os.umask(mask)
    assert out_dir.stat().st_mode & 0o777 == 0o777 & ~mask


def test_metric_rows_units_and_nesting():
    metrics = {
        "task": "x",
        "fallen": False,
        "max_torso_tilt_deg": 1.234,
        "min_com_height_m": 0.75,
        "max_penetration_m": 0.0012,
        "peak_contact_force_N": {"l_sole": 512.3, "chest": 0.0},
        "max_arm_offset_rad": 0.1,
        "detection_time_s": None,
        "ik_failures": 3,
        "peak_fz_N": {"left": 500.0, "right": 480.0},
        "max_compliance_offset": {"z_m": 0.004, "roll_rad": 0.0, "pitch_rad": 0.01},
        "faults": {"clamped_position": 0, "non_finite_command": 0},
        "walking/max_dcm_error_m": 0.02,
        "torque_N_m": 2.0,
    }
    rows = {label: (value, unit) for label, value, unit in metric_rows(metrics)}
    assert rows["max torso tilt"] == ("1.234", "deg")
    assert rows["max penetration"] == ("1.200", "mm")
    assert rows["min CoM height"] == ("0.750", "m")
    assert rows["peak contact force l_sole"] == ("512.3", "N")
    assert "peak contact force chest" not in rows  # never touched
    assert rows["max arm offset"] == ("5.730", "deg")
    assert rows["detection time"] == ("-", "")
    assert rows["ik failures"] == ("3", "")
    assert rows["peak fz left"] == ("500.0", "N")
    assert rows["max compliance offset z"] == ("4.000", "mm")
    assert rows["max compliance offset pitch"] == ("0.573", "deg")
    assert "max compliance offset roll" not in rows  # zero entries of a mapping are left out
    assert rows["faults"] == ("none", "")
    assert rows["max dcm error (walking)"] == ("20.0", "mm")
    assert rows["torque"] == ("2.000", "N·m")
    assert "task" not in rows and "fallen" not in rows
    text = format_table(metric_rows(metrics)).splitlines()
    assert len({len(line.split("  ")[0]) for line in text}) == 1  # labels padded alike


def test_progress_bar_appears_after_the_delay_and_erases_itself():
    class Clock:
        now = 0.0

        def __call__(self):
            return self.now

    class Task:
        name = "walk"

        class config:  # stands in for the task config
            n_steps = 100
            duration = 0.4

    class Obs:
        t = 0.0

    clock, stream = Clock(), io.StringIO()
    bar = ProgressObserver(stream, delay=1.0, interval=0.5, width=10, clock=clock)
    bar.start(None, Task)
    for k in range(10):  # 0.9 s of wall time: nothing shown
        clock.now = 0.1 * k
        bar.tick(k, Obs, None, None)
    assert stream.getvalue() == "" and not bar.shown
    clock.now, Obs.t = 2.0, 0.196
    bar.tick(49, Obs, None, None)
    text = stream.getvalue()
    assert text.startswith("\rwalk [#####.....]  50%  0.2/0.4 s  0.1x real time")
    assert "ETA 2 s" in text
    bar.tick(50, Obs, None, None)  # within the redraw interval: not redrawn
    assert stream.getvalue() == text
    bar.end(None)
    assert stream.getvalue().endswith("\r" + " " * (len(text) - 1) + "\r")
    bar.close()  # idempotent
    assert stream.getvalue().count("\r") == 3
