"""`wbcomp run` and `wbcomp list`: outputs, summary, one-line errors with exit status 2."""

from __future__ import annotations

import json

import pytest

from wbcomp.cli import main


def run_cli(capsys, *args):
    with pytest.raises(SystemExit) as info:
        main(list(args))
        raise SystemExit(0)
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


def test_list_shows_shipped_tasks(capsys):
    code, out, _ = run_cli(capsys, "list")
    assert code == 0
    lines = {line.split()[0]: line for line in out.splitlines()}
    assert "stand_flat" in lines and "drop" in lines
    assert "10 s" in lines["stand_flat"]


@pytest.mark.slow
def test_run_writes_outputs_and_summary(capsys, tmp_path):
    out_dir = tmp_path / "stand"
    code, out, err = run_cli(
        capsys, "run", "stand_flat", "--out", str(out_dir), "--set", "duration=0.2", "--seed", "3"
    )
    assert code == 0, err
    assert "stand_flat" in out and "fallen: no" in out and "real time" in out
    metrics = json.loads((out_dir / "metrics.json").read_text())
    assert metrics["seed"] == 3 and metrics["duration_s"] == pytest.approx(0.2)
    assert (out_dir / "log.npz").stat().st_size > 0
    code, out, _ = run_cli(capsys, "run", "stand_flat", "--set", "duration=0.1", "--quiet")
    assert code == 0 and out == ""


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--set", "duration"], "--set: expected dotted.key=value"),
        (["--set", "duration=abc"], "duration: expected a finite number > 0"),
        (["--set", "sim.servo.bandwith=3"], "sim.servo.bandwith: unknown key"),
        (
            ["--set", "controller.config.posture=sitting"],
            "controller.config.posture: expected one of",
        ),
        (["--set", "controller.name=nope"], "unknown controller 'nope'"),
    ],
)
def test_bad_overrides_one_line_exit_2(capsys, tmp_path, args, words):
    out_dir = tmp_path / "x"
    code, _, err = run_cli(capsys, "run", "stand_flat", "--out", str(out_dir), *args)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("error: ")
    assert words in err
    assert "Traceback" not in err
    assert not out_dir.exists()
    assert list(tmp_path.iterdir()) == []


def test_malformed_task_files_exit_2(capsys, tmp_path):
    cases = {
        "yaml.yaml": "duration: [1, 2\n",
        "key.yaml": "terrain: {boxes: [{center: [0, 0], size: [0.1, 0.1], height: -1}]}\n",
        "type.yaml": "duration: 1.0\nsim: {servo: {model: perfect}}\n",
    }
    expected = {
        "yaml.yaml": "invalid YAML",
        "key.yaml": "terrain.boxes.0.height",
        "type.yaml": "sim.servo.model",
    }
    for name, text in cases.items():
        path = tmp_path / name
        path.write_text(text)
        code, _, err = run_cli(capsys, "run", str(path))
        assert code == 2, name
        assert err.count("\n") == 1 and expected[name] in err and str(path) in err
    code, _, err = run_cli(capsys, "run", "no_such_task")
    assert code == 2 and "unknown task 'no_such_task'" in err and "stand_flat" in err


def test_run_announces_the_first_kernel_compilation(capsys, monkeypatch):
    from wbcomp.cli import run as run_module

    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(run_module, "_kernels_cached", lambda: False)
    code, out, err = run_cli(capsys, "run", "stand_flat", "--set", "duration=0.05")
    assert code == 0 and "compiling the numba kernels" in err and "compiling" not in out
    code, out, err = run_cli(capsys, "run", "stand_flat", "--set", "duration=0.05", "--quiet")
    assert code == 0 and err == "" and out == ""
    monkeypatch.undo()
    pytest.importorskip("numba")
    assert run_module._kernels_cached()  # the stand_flat runs above compiled and cached them
