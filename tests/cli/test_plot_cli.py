"""`wbcomp plot DIR`: redraws DIR/plots from DIR/log.npz; one-line errors with exit status 2."""

from __future__ import annotations

import shutil

import pytest

from wbcomp.cli import main
from wbcomp.runner.run import run_task
from wbcomp.viz.plots import PLOTS, write_run_plots


def run_cli(capsys, *args):
    with pytest.raises(SystemExit) as info:
        main(list(args))
        raise SystemExit(0)
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "drop"
    run_task("drop", out_dir=out, overrides=["duration=0.3"], writers=[write_run_plots])
    return out


@pytest.mark.slow
def test_plot_regenerates_the_run_plots(capsys, run_dir):
    before = sorted(p.name for p in (run_dir / "plots").glob("*.png"))
    shutil.rmtree(run_dir / "plots")
    code, out, err = run_cli(capsys, "plot", str(run_dir))
    assert code == 0, err
    after = sorted(p.name for p in (run_dir / "plots").glob("*.png"))
    assert after == before and len(after) >= 2
    assert all((run_dir / "plots" / n).stat().st_size > 5_000 for n in after)
    wrote = [line for line in out.splitlines() if line.startswith("wrote ")]
    assert len(wrote) == len(after)
    skipped = [line for line in out.splitlines() if line.startswith("skipped ")]
    assert len(skipped) == len(PLOTS) - len(after)  # the hold controller logs no arm state
    assert any(line.startswith("skipped hand_height: no arm compliance") for line in skipped)


@pytest.mark.slow
def test_plot_only_and_out(capsys, run_dir, tmp_path):
    code, out, err = run_cli(
        capsys, "plot", str(run_dir / "log.npz"), "--only", "torso_tilt", "-o", str(tmp_path), "-q"
    )
    assert code == 0 and out == "", err
    assert [p.name for p in tmp_path.iterdir()] == ["torso_tilt.png"]


def test_plot_list(capsys):
    code, out, _ = run_cli(capsys, "plot", "--list", ".")
    assert code == 0
    assert [line.split()[0] for line in out.splitlines()] == list(PLOTS)


@pytest.mark.slow
def test_plot_errors_exit_2(capsys, tmp_path, run_dir):
    code, _, err = run_cli(capsys, "plot", str(tmp_path))
    assert code == 2 and err.startswith("error: ") and "log.npz" in err and err.count("\n") == 1
    code, _, err = run_cli(capsys, "plot", str(run_dir), "--only", "nope")
    assert code == 2 and "unknown plot" in err and "feet" in err
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "log.npz").write_text("not a zip")
    code, _, err = run_cli(capsys, "plot", str(bad))
    assert code == 2 and "unreadable log" in err


@pytest.mark.slow
def test_failed_figure_exit_1(capsys, run_dir, tmp_path, monkeypatch):
    def broken(lg, style, title):
        raise RuntimeError("boom")

    monkeypatch.setitem(PLOTS, "contact_forces", (broken, "broken"))
    code, _, err = run_cli(capsys, "plot", str(run_dir), "-o", str(tmp_path))
    assert code == 1
    assert "error: plot 'contact_forces' failed: RuntimeError: boom" in err
    assert (tmp_path / "torso_tilt.png").is_file()
