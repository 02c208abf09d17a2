"""The interfaces a real robot can use import no simulator; controllers build on them."""

import subprocess
import sys

import numpy as np
import pytest

from wbcomp.interfaces import Backend, Command, Controller, frozen_array


def imported_after_each(modules: list[str], prefixes: tuple[str, ...]) -> list[list[str]]:
    """For each of ``modules`` imported in turn (one fresh process): the modules loaded so
    far whose names start with one of ``prefixes``."""
    code = "\n".join(
        [
            "import importlib, sys",
            f"for name in {modules!r}:",
            "    importlib.import_module(name)",
            f"    print(' '.join(sorted(m for m in sys.modules if m.startswith({prefixes!r}))))",
        ]
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return [line.split() for line in result.stdout.splitlines()]


SIMULATORS = ("wbcomp.sim", "mujoco")


def test_interfaces_import_neither_simulator_nor_numba():
    modules = ["wbcomp.interfaces", "wbcomp.config", "wbcomp.runner.controller"]
    loaded = imported_after_each(modules, (*SIMULATORS, "numba", "pinocchio"))
    assert loaded == [[]] * len(modules)


def test_controllers_import_no_simulator_and_the_runner_no_viewer():
    modules = ["wbcomp.walking.controller", "wbcomp.falling.controllers", "wbcomp.runner.run"]
    loaded = imported_after_each(modules, (*SIMULATORS, "wbcomp.viz", "matplotlib", "meshcat"))
    walking, falling, runner = loaded
    assert walking == [] and falling == []
    assert [m for m in runner if not m.startswith("wbcomp.sim")] == []  # the runner drives it


def test_frozen_array_is_a_read_only_copy():
    x = np.arange(3)
    y = frozen_array(x)
    x[0] = 5
    assert y.dtype == float and y[0] == 0.0
    with pytest.raises(ValueError):
        y[0] = 1.0


def test_an_object_with_the_three_methods_is_a_controller():
    class Still:
        def reset(self, obs):
            pass

        def step(self, obs):
            return Command(np.zeros(2))

        def metrics(self):
            return {}

    assert isinstance(Still(), Controller)
    assert not isinstance(object(), Controller)


def test_a_backend_must_implement_the_whole_interface():
    class Half(Backend):
        def reset(self, q, v=None):
            raise NotImplementedError

    with pytest.raises(TypeError, match="abstract"):
        Half()  # type: ignore[abstract]
