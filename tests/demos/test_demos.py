"""The demos run as scripts and as imported ``main()``: short, viewer-free settings."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import meshcat
import numpy as np
import pytest

from wbcomp.control import PRESETS
from wbcomp.runner.task import available_tasks

DEMOS = Path(__file__).resolve().parents[2] / "demos"


def load_demo(name: str):
    spec = importlib.util.spec_from_file_location(f"demo_{name}", DEMOS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


@pytest.fixture()
def no_server(monkeypatch):
    def fail(*args, **kwargs):
        raise AssertionError("--no-viz must not start a Meshcat server")

    monkeypatch.setattr(meshcat, "Visualizer", fail)


def test_every_demo_has_a_main_guard():
    for path in sorted(DEMOS.glob("*.py")):
        text = path.read_text()
        assert 'if __name__ == "__main__":' in text, path.name
        assert "def main(argv" in text, path.name


@pytest.mark.slow
def test_compliance_linear_script(tmp_path):
    proc = subprocess.run(
        [sys.executable, str(DEMOS / "compliance_linear.py"), "--duration", "0.5"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "ankle_z: step of f^d" in proc.stdout and "predicted at rest" in proc.stdout


@pytest.mark.parametrize("preset", ["ankle_z", "arm_joint"])
@pytest.mark.slow
def test_compliance_linear_response(tmp_path, preset):
    demo = load_demo("compliance_linear")
    res = demo.simulate(preset, duration=8.0)
    axis = PRESETS[preset]
    # The sampled loop settles where the spring-like compliance predicts, like the
    # continuous closed loop, with the offset inside its clamp.
    assert res.f[-1] == pytest.approx(res.f_rest, rel=0.02)
    assert res.f[-1] == pytest.approx(res.f_cont[-1], rel=0.02)
    assert 0 < res.f_rest < res.f_des[-1]
    assert np.max(np.abs(res.dp)) < axis.dp_limit
    assert np.all(res.f[res.t < 0.1] == 0.0)  # nothing moves before the step
    assert demo.main(["--preset", preset, "--duration", "1", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "compliance_step.png").stat().st_size > 5_000


@pytest.mark.slow
def test_walking_demo_without_viewer(tmp_path, no_server, capsys):
    demo = load_demo("walking_meshcat")
    task = demo.pick_task(None)
    assert task == next(t for t in demo.PREFERRED if t in available_tasks())
    assert demo.pick_task(None, ("no_such_task",)) is None
    out = tmp_path / "walk"
    assert demo.main(["--no-viz", "--duration", "0.4", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith(f"{task}: 0.4 s simulated") and "replay:" in text
    assert (out / "replay.html").is_file() and (out / "plots" / "feet.png").is_file()


@pytest.mark.slow
def test_falling_demo_without_viewer(tmp_path, no_server, capsys):
    demo = load_demo("falling_meshcat")
    task = demo.pick_task(None)
    out = tmp_path / "fall"
    assert demo.main(["--no-viz", "--duration", "0.4", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert (out / "replay.html").is_file()
    if task is None:
        assert "no falling task shipped" in text
    else:
        assert text.startswith(f"{task}: 0.4 s simulated")
        assert (out / "plots" / "hand_height.png").is_file()


def test_falling_demo_fallback_plays_the_planned_motion(tmp_path, no_server, monkeypatch, capsys):
    demo = load_demo("falling_meshcat")
    monkeypatch.setattr(demo, "pick_task", lambda requested: None)
    assert demo.main(["--no-viz", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "no falling task shipped" in text and "protective motion of bhr6p" in text
    html = (tmp_path / "replay.html").read_text(encoding="utf-8")
    assert len(html) > 10_000
