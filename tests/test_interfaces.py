"""The interfaces a real robot can use import no simulator; controllers build on them."""

import subprocess
import sys

import numpy as np
import pytest

from wbcomp.interfaces import Backend, Command, Controller, frozen_array


def imported(module: str, prefixes: tuple[str, ...]) -> list[str]:
    """Modules starting with one of ``prefixes`` that ``import module`` loads (fresh process)."""
    code = (
        f"import sys, {module}; "
        f"print(' '.join(sorted(m for m in sys.modules if m.startswith({prefixes!r}))))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    return result.stdout.split()


SIMULATORS = ("wbcomp.sim", "mujoco")


@pytest.mark.parametrize(
    "module", ["wbcomp.interfaces", "wbcomp.config", "wbcomp.runner.controller"]
)
def test_interfaces_import_neither_simulator_nor_numba(module):
    assert imported(module, (*SIMULATORS, "numba", "pinocchio")) == []


@pytest.mark.parametrize("module", ["wbcomp.walking.controller", "wbcomp.falling.controllers"])
def test_controllers_import_no_simulator(module):
    assert imported(module, SIMULATORS) == []


def test_running_a_task_from_the_library_imports_no_viewer():
    assert imported("wbcomp.runner.run", ("wbcomp.viz", "matplotlib", "meshcat")) == []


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
