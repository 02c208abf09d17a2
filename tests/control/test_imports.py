"""wbcomp.control stands alone: numpy, scipy, the standard library and wbcomp's
configuration base and exceptions (both standard library only) only.

numba (and its llvmlite) optionally compiles the laws of ``wbcomp.control._kernels``: the
package must import and compute without it (the second test blocks it).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import wbcomp.control

PACKAGE = Path(wbcomp.control.__file__).parent
ALLOWED_ROOTS = {"numpy", "scipy", "__future__"} | set(sys.stdlib_module_names)
OPTIONAL_ROOTS = {"numba"}  # only in _kernels.py, inside try/except ImportError
# ..config (the configuration base: stdlib only) and ..exceptions; the rest is in the package
ALLOWED_RELATIVE = {"config", "exceptions"}


def test_only_numpy_scipy_and_stdlib_are_imported() -> None:
    for path in sorted(PACKAGE.glob("*.py")):
        tree = ast.parse(path.read_text(), filename=str(path))
        allowed = ALLOWED_ROOTS | (OPTIONAL_ROOTS if path.name == "_kernels.py" else set())
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                roots = {alias.name.split(".")[0] for alias in node.names}
                assert roots <= allowed, (path.name, roots)
            elif isinstance(node, ast.ImportFrom):
                if node.level == 0:
                    assert node.module is not None
                    assert node.module.split(".")[0] in allowed, (path.name, node.module)
                elif node.level == 2:
                    assert node.module in ALLOWED_RELATIVE, (path.name, node.module)
                else:
                    assert node.level == 1, (path.name, node.module)


def test_imports_without_pinocchio_placo_or_matplotlib() -> None:
    """Import the subpackage with the heavy libraries blocked (parent __init__ bypassed)."""
    code = f"""
import importlib.abc, sys, types
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        blocked = ("pinocchio", "placo", "matplotlib", "meshcat", "mujoco", "numba", "llvmlite",
                   "yaml", "click")
        if name.split(".")[0] in blocked:
            raise ImportError("blocked: " + name)
sys.meta_path.insert(0, Block())
pkg = types.ModuleType("wbcomp")
pkg.__path__ = [{str(PACKAGE.parent)!r}]
sys.modules["wbcomp"] = pkg
import wbcomp.control as c
m = c.ViscoelasticModel(1000.0, 500.0, 100.0)
ctrl = c.ComplianceController.from_axes([c.PRESETS["ankle_z"]], dt=0.004)
print(ctrl.step(300.0, 245.0)[0] > 0)
import numpy as np
z = np.zeros(1)
print(ctrl.step(np.full(1, 300.0), np.full(1, 245.0), z, z)[0] > 0)
axis = c.ComplianceAxisConfig.from_dict(dict(preset="ankle_z", derivative=dict(cutoff=1e309)))
print(axis.derivative.cutoff == float("inf"))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["True", "True", "True"]
