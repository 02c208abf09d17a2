"""Paper-style plots: every figure a log supports is written, the others are skipped, none crash."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.runner.run import run_task
from wbcomp.runner.task import available_tasks
from wbcomp.viz import plots
from wbcomp.viz.plots import (
    PLOTS,
    PlotStyle,
    RunLogView,
    plot_run,
    plot_run_dir,
    write_run_plots,
)

ALWAYS = {"contact_forces", "torso_tilt"}
WALKING = ALWAYS | {"feet", "com_dcm_vrp"}
FALLING = ALWAYS | {"hand_height", "arm_impact", "arm_joints"}
FALL_KEYS = ("arm/hand_height", "arm/force", "arm/offsets", "arm/torque", "fall/detected")


def png_size(path):
    from PIL import Image

    with Image.open(path) as img:
        img.verify()
    with Image.open(path) as img:
        return img.size


def assert_pngs(folder, names):
    files = {p.stem: p for p in folder.glob("*.png")}
    assert set(files) == set(names)
    for name, path in files.items():
        assert path.stat().st_size > 5_000, name
        w, h = png_size(path)
        assert w >= 600 and h >= 300, name


def synthetic_log(n: int = 200, dt: float = 0.004, prefix: str = "") -> dict[str, np.ndarray]:
    """A log with every key the plots read (walking and falling controller keys)."""
    t = np.arange(n) * dt
    s = np.sin(2 * np.pi * t)
    ones = np.ones(n)
    log: dict[str, np.ndarray] = {
        "t": t,
        "meta/body_names": np.array(["l_sole", "r_sole", "l_hand", "r_hand"]),
        "gt/torso_orientation": np.tile(np.eye(3), (n, 1, 1)),
        "gt/com": np.column_stack([0.3 * t, 0.05 * s, 0.8 * ones]),
        "gt/frames/l_hand": np.column_stack([0 * t, 0.3 * ones, 0.5 - 0.4 * t]),
        "gt/frames/r_hand": np.column_stack([0 * t, -0.3 * ones, 0.5 - 0.4 * t]),
        "gt/frames/l_knee": np.column_stack([0 * t, 0.1 * ones, 0.05 * ones]),
        "gt/frames/r_knee": np.column_stack([0 * t, -0.1 * ones, 0.05 * ones]),
    }
    for body, fz in (("l_sole", 250 + 200 * s), ("r_sole", 250 - 200 * s)):
        log[f"gt/contact/{body}/force"] = np.column_stack([0 * t, 0 * t, fz])
        log[f"gt/contact/{body}/cop"] = np.zeros((n, 3))
    for body in ("l_hand", "r_hand"):
        log[f"gt/contact/{body}/force"] = np.column_stack([0 * t, 0 * t, 100 * (t > 0.5)])
    c = f"ctrl/{prefix}"
    log.update(
        {
            f"{c}fz_des": np.column_stack([250 + 200 * s, 250 - 200 * s]),
            f"{c}fz_meas": np.column_stack([255 + 200 * s, 245 - 200 * s]),
            f"{c}tau_des": np.zeros((n, 2, 2)),
            f"{c}tau_meas": 0.5 * np.ones((n, 2, 2)),
            f"{c}offset": 1e-3 * np.stack([np.column_stack([s, s, s])] * 2, axis=1),
            f"{c}com_des": log["gt/com"],
            f"{c}com_cmd": log["gt/com"] + 0.001,
            f"{c}com_meas": log["gt/com"] - 0.001,
            f"{c}dcm_des": log["gt/com"] * [1, 1, 0],
            f"{c}dcm_meas": log["gt/com"] * [1, 1, 0] + 0.002,
            f"{c}vrp_des": log["gt/com"] * [1, 1, 0],
            f"{c}vrp_meas": log["gt/com"] * [1, 1, 0] - 0.002,
            f"{c}zmp_meas": log["gt/com"] * [1, 1, 0],
            f"{c}torso_tilt": np.zeros((n, 2)),
            "ctrl/fall/detected": (t > 0.4).astype(float),
            "ctrl/fall/tilt": 0.5 * t,
            "ctrl/arm/hand_height": np.column_stack([0.45 - 0.4 * t] * 2),
            "ctrl/arm/hand_rate": np.full((n, 2), -0.4),
            "ctrl/arm/force": np.column_stack([np.maximum(0.06 - (0.45 - 0.4 * t), 0) * 2e5] * 2),
            "ctrl/arm/offsets": np.outer(t, np.linspace(-0.1, 0.1, 6)),
            "ctrl/arm/torque": np.outer(t, np.linspace(-5, 5, 6)),
        }
    )
    return log


@pytest.mark.slow
def test_every_plot_from_a_full_log(tmp_path):
    report = plot_run(synthetic_log(), tmp_path, title="synthetic", strict=True)
    assert set(report.written) == set(PLOTS)
    assert report.skipped == {} and report.failed == {}
    assert_pngs(tmp_path, PLOTS)


@pytest.mark.slow
def test_keys_of_a_wrapped_controller(tmp_path):
    """``ctrl/walking/fz_des`` (inner controller of a fall controller) feeds the same figures."""
    only = ["feet", "com_dcm_vrp"]
    report = plot_run(synthetic_log(prefix="walking/"), tmp_path, only=only, strict=True)
    assert set(report.written) == set(only)


def test_missing_and_misshapen_keys_are_skipped_not_fatal(tmp_path):
    log = synthetic_log()
    for key in [k for k in log if k.startswith("ctrl/")]:
        del log[key]
    log["gt/contact/l_sole/force"] = log["gt/contact/l_sole/force"][:-3]  # wrong length
    log["gt/torso_orientation"] = np.zeros((log["t"].size, 3))  # wrong shape
    report = plot_run(log, tmp_path, strict=True)
    # Without controller keys or F/T readings, and with a broken orientation, only the
    # contact forces (of the well-formed bodies) remain.
    assert set(report.written) == {"contact_forces"}
    assert set(report.skipped) == set(PLOTS) - {"contact_forces"}
    assert "ctrl/arm/hand_height" in report.skipped["hand_height"]
    fig = plots._contact_forces(RunLogView(log), PlotStyle(), "")
    assert not isinstance(fig, str)
    labels = {line.get_label() for line in fig.axes[0].get_lines()}
    assert "r_sole" in labels and "l_sole" not in labels
    # A log with only a time vector still gives no error, just skips.
    only_t = plot_run({"t": np.arange(5.0)}, tmp_path / "empty", strict=True)
    assert only_t.written == {} and set(only_t.skipped) == set(PLOTS)


def test_log_view_finds_prefixed_controller_keys():
    n = 4
    lg = RunLogView(
        {
            "t": np.arange(n),
            "ctrl/walking/dcm_des": np.zeros((n, 3)),
            "ctrl/dcm_des": np.ones((n, 3)),
            "ctrl/walking/fz_des": np.zeros((n, 2)),
            "ctrl/arm/force": np.zeros((n, 5)),
        }
    )
    assert lg.ctrl_key("dcm_des") == "ctrl/dcm_des"  # the unprefixed key wins
    assert lg.ctrl_key("fz_des") == "ctrl/walking/fz_des"
    assert lg.ctrl("arm/force", (2,)) is None  # wrong shape: left out
    assert lg.ctrl("nope") is None
    assert RunLogView({"t": np.arange(3.0)}, events={"fallen": 1.5, "x": None}).events() == {
        "fallen": 1.5
    }


def test_bad_arguments(tmp_path):
    with pytest.raises(ParameterError, match="'t'"):
        plot_run({"gt/com": np.zeros((3, 3))}, tmp_path)
    with pytest.raises(ParameterError, match="only"):
        plot_run(synthetic_log(), tmp_path, only=["feet", "nope"])
    with pytest.raises(ParameterError, match="dpi"):
        PlotStyle(dpi=0)
    with pytest.raises(ParameterError, match=r"log\.npz"):
        plot_run_dir(tmp_path)


@pytest.mark.slow
def test_a_failing_figure_does_not_lose_the_run(tmp_path, monkeypatch):
    def broken(lg, style, title):
        raise RuntimeError("boom")

    monkeypatch.setitem(PLOTS, "torso_tilt", (broken, "broken"))
    with pytest.raises(RuntimeError, match="boom"):
        plot_run(synthetic_log(), tmp_path / "strict", strict=True)
    report = plot_run(synthetic_log(), tmp_path / "lenient")
    assert report.failed == {"torso_tilt": "RuntimeError: boom"}
    assert "contact_forces" in report.written
    out = tmp_path / "run"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run_task("drop", out_dir=out, overrides=["duration=0.1"], writers=[write_run_plots])
    assert any("torso_tilt" in str(w.message) and "boom" in str(w.message) for w in caught)
    assert (out / "log.npz").is_file() and (out / "plots" / "contact_forces.png").is_file()
    assert not (out / "plots" / "torso_tilt.png").exists()


def _task_or_fallback(name: str, fallback: str) -> tuple[str, bool]:
    return (name, True) if name in available_tasks() else (fallback, False)


@pytest.mark.parametrize(
    ("task", "fallback", "duration", "expected"),
    [
        ("walk_uneven", "stand_flat", 1.0, WALKING),
        ("fall_forward", "drop", 0.6, FALLING),
    ],
)
@pytest.mark.slow
def test_plots_of_a_short_run(tmp_path, bhr6p, task, fallback, duration, expected):
    """Every plot of the task's figures written and non-empty (fallback task when missing)."""
    name, shipped = _task_or_fallback(task, fallback)
    out = tmp_path / name
    result = run_task(
        name,
        out_dir=out,
        overrides=[f"duration={duration}"],
        robot=bhr6p,
        writers=[write_run_plots],
    )
    written = {p.stem for p in (out / "plots").glob("*.png")}
    if shipped:
        assert expected <= written, f"{task}: missing {expected - written}"
    else:  # hold controller: ground truth and the F/T sensor readings only
        assert written == ALWAYS | {"feet"}
    assert_pngs(out / "plots", written)
    # `plot_run_dir` redraws the same set from the saved log.
    report = plot_run_dir(out, tmp_path / "again", strict=True)
    assert set(report.written) == written
    assert result.out_dir == out


def test_plot_time_axis_covers_the_run(tmp_path):
    """The figure's x range is the run's time span (checked on the Agg figure itself)."""
    log = synthetic_log(n=300)
    lg = RunLogView(log)
    fig = plots._contact_forces(lg, PlotStyle(), "")
    assert not isinstance(fig, str)
    ax = fig.axes[0]
    assert ax.get_xlim() == pytest.approx((0.0, log["t"][-1]))
    labels = [line.get_label() for line in ax.get_lines()]
    assert {"l_sole", "r_sole", "l_hand", "r_hand", "total", "fall detected"} <= set(labels)
