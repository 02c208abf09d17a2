"""`wbcomp gains` command."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
from click.testing import CliRunner

from wbcomp.cli import cli
from wbcomp.control.analysis import admittance_settling_time
from wbcomp.control.config import PRESETS


def _block(output: str, name: str) -> str:
    start = output.index(f"{name}  (Table I")
    end = output.find("\n\n", start)
    return output[start : end if end >= 0 else None]


@pytest.mark.slow
def test_gains_prints_every_table_i_controller() -> None:
    result = CliRunner().invoke(cli, ["gains"])
    assert result.exit_code == 0, result.output
    for name, axis in PRESETS.items():
        block = _block(result.output, name)
        g = axis.gains()
        assert f"R = {axis.R:g}" in block and "Q = diag(1, 1, 4, 1)" in block
        assert f"k1 = {axis.k1:g}" in block and f"b = {axis.b:g}" in block
        printed = [float(v) for v in re.findall(r"(?<!/)κ[1-4] = (\S+)", block)]
        assert len(printed) == 4
        for value, expected in zip(printed, g.kappa, strict=True):
            assert abs(value - expected) <= 1e-6 * abs(expected)
        c = float(re.search(r"-κ1/κ3 = (\S+)", block).group(1))  # type: ignore[union-attr]
        assert abs(c - g.steady_state_compliance) <= 1e-6 * g.steady_state_compliance
        ts = float(re.search(r"admittance \(Δf step → Δp\) (\S+) s", block).group(1))  # type: ignore[union-attr]
        assert abs(ts - admittance_settling_time(g.kappa)) < 1e-3
        assert "poles" in block and "closed loop on the model" in block
    assert "yes" in result.output and "NO" not in result.output


@pytest.mark.slow
def test_gains_single_preset_and_dt() -> None:
    result = CliRunner().invoke(cli, ["gains", "-p", "ankle_roll", "--dt", "0.001"])
    assert result.exit_code == 0, result.output
    assert "ankle_roll" in result.output and "arm_joint" not in result.output
    assert "T = 1 ms" in result.output
    bad = CliRunner().invoke(cli, ["gains", "-p", "knee"])
    assert bad.exit_code != 0


@pytest.mark.slow
def test_gains_plot_writes_a_png(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "gains.png"
    result = CliRunner().invoke(
        cli, ["gains", "-p", "ankle_z", "-p", "arm_joint", "--plot", str(path)]
    )
    assert result.exit_code == 0, result.output
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    assert str(path) in result.output


@pytest.mark.slow
def test_importing_the_command_does_not_import_matplotlib() -> None:
    code = "import sys, wbcomp.cli.gains; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
