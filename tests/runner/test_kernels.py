"""The safety layer's compiled limits give the numpy path's commands, events and counts."""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.control import _kernels as control_kernels
from wbcomp.interfaces import Command
from wbcomp.robot import load_robot
from wbcomp.runner import safety as safety_module
from wbcomp.runner.safety import SafetyConfig, SafetyLayer

pytestmark = pytest.mark.skipif(not control_kernels.NUMBA, reason="numba not installed")


class _Scripted:
    """A controller answering a fixed list of commands."""

    def __init__(self, commands: np.ndarray) -> None:
        self.commands, self.k = commands, 0

    def reset(self, obs: object) -> None:
        self.k = 0

    def step(self, obs: object) -> Command:
        q = self.commands[self.k]
        self.k += 1
        return Command(q=q, info={"offset": np.full((2, 3), 0.01 * (self.k % 3))})


class _Obs:
    def __init__(self, t: float) -> None:
        self.t = t


def _run(monkeypatch: pytest.MonkeyPatch, compiled: bool, enabled: bool) -> tuple[bytes, dict]:
    if not compiled:
        monkeypatch.setattr(safety_module, "_limit_kernel", None)
    robot = load_robot("bhr6p")
    q0 = np.asarray(robot.q_stand)[7:]
    rng = np.random.default_rng(8)
    steps = rng.standard_normal((400, q0.size)) * 0.01
    steps[rng.random(steps.shape) < 0.02] *= 50.0  # velocity limit hits
    commands = q0 + np.cumsum(steps, axis=0)
    commands[50:60, 3] = 10.0  # beyond the position limit
    if enabled:  # (monitor only: a non-finite command stops the run)
        commands[120, 5] = np.nan  # non-finite: safe mode for a tick
    layer = SafetyLayer(robot, 0.004, SafetyConfig(enabled=enabled), q0, "scripted")
    ctrl = _Scripted(commands)
    layer.reset(ctrl, _Obs(0.0))
    out = []
    for k in range(400):
        safe = layer.step(ctrl, _Obs(k * 0.004))
        out += [safe.command.q, safe.raw, safe.events.copy(), [safe.safe_mode]]
    monkeypatch.undo()
    return np.concatenate(out).tobytes(), layer.metrics()


@pytest.mark.parametrize("enabled", [True, False])
def test_safety_limit_kernel_is_bit_identical(
    monkeypatch: pytest.MonkeyPatch, enabled: bool
) -> None:
    a, ma = _run(monkeypatch, True, enabled)
    b, mb = _run(monkeypatch, False, enabled)
    assert a == b
    assert ma == mb
    assert ma["faults"]["clamped_velocity"] > 0 and ma["faults"]["clamped_position"] > 0
