"""`wbcomp identify` on a recorded series (the plant's experiments: tests/runner)."""

from __future__ import annotations

import re

import numpy as np
from click.testing import CliRunner

from wbcomp.cli import cli
from wbcomp.control import PRESETS, ViscoelasticModel, lqr_gains
from wbcomp.control.identification import Record, save_record, simulate_force
from wbcomp.runner.gains_file import load_gains_file

MODEL = ViscoelasticModel(20000.0, 27000.0, 270.0)


def test_from_log_fits_prints_and_writes_a_gains_file(tmp_path) -> None:
    t = np.arange(0.0, 8.0, 0.004)
    p = 0.002 * np.sin(2 * np.pi * (0.2 + 1.0 * t) * t)
    log = tmp_path / "pitch.csv"
    save_record(log, Record(t, p, simulate_force(MODEL, t, p) - 12.0))
    out = tmp_path / "out"
    result = CliRunner().invoke(
        cli, ["identify", "--from-log", str(log), "--axis", "pitch", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    k1 = float(re.search(r"identified\s+k1 = (\S+),", result.output).group(1))  # type: ignore[union-attr]
    assert abs(k1 - MODEL.k1) < 1e-3 * MODEL.k1
    assert "[the public BHR code base]" in result.output and "R = 20: Table I" in result.output
    assert "identified gains on identified" in result.output
    for name in ("gains.yaml", "pitch.png", "pitch.csv"):
        assert (out / name).is_file()
    axis = load_gains_file(out / "gains.yaml").axis_config("ankle_pitch")
    expected = lqr_gains(MODEL, PRESETS["ankle_pitch"].Q, PRESETS["ankle_pitch"].R).kappa
    np.testing.assert_allclose(axis.gains().kappa, expected, rtol=1e-3)


def test_from_log_needs_one_axis(tmp_path) -> None:
    log = tmp_path / "log.csv"
    log.write_text("t,p,f\n0,0,0\n")
    result = CliRunner().invoke(cli, ["identify", "--from-log", str(log)])
    assert result.exit_code != 0 and "exactly one --axis" in result.output


def test_a_bad_log_gets_a_one_line_error(tmp_path) -> None:
    log = tmp_path / "log.csv"
    log.write_text("t,p,f\n" + "\n".join(f"{i % 7},{i},{i}" for i in range(30)))
    result = CliRunner().invoke(cli, ["identify", "--from-log", str(log), "--axis", "z"])
    assert result.exit_code != 0
    assert "t=" in str(result.exception) and "increase strictly" in str(result.exception)


def test_an_unknown_setting_is_named() -> None:
    result = CliRunner().invoke(cli, ["identify", "--axis", "z", "--set", "bogus=1"])
    assert result.exit_code != 0
    assert str(result.exception).startswith("--set: bogus: unknown key")


def test_backend_selects_the_plant_of_the_excitation(tmp_path, monkeypatch) -> None:
    import wbcomp.runner.excitation as excitation

    seen = []
    t = np.arange(0.0, 4.0, 0.004)
    p = 1e-3 * np.sin(2 * np.pi * (0.2 + 1.0 * t) * t)

    def fake(robot, cfg):
        seen.append(cfg)
        return Record(t, p, simulate_force(MODEL, t, p))

    monkeypatch.setattr(excitation, "run_excitation", fake)
    args = ["identify", "-a", "pitch", "--backend", "mujoco", "--set", "f_end=10"]
    result = CliRunner().invoke(cli, [*args, "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert seen[0].sim.backend == "mujoco" and seen[0].f_end == 10.0
    gains = load_gains_file(tmp_path / "gains.yaml")
    assert gains.plant == "mujoco" and "mujoco plant" in gains.axes["ankle_pitch"].source
