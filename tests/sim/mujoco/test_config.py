from __future__ import annotations

import subprocess
import sys

import pytest

from wbcomp.exceptions import ConfigError
from wbcomp.runner.task import load_task


def test_task_file_chooses_the_plant_and_its_options():
    cfg = load_task("stand_flat", ["sim.backend=mujoco", "sim.mujoco.condim=4"]).config.sim
    assert cfg.backend == "mujoco" and cfg.mujoco.condim == 4
    assert load_task("stand_flat").config.sim.backend == "builtin"


@pytest.mark.parametrize(
    ("override", "field"),
    [
        ("sim.backend=bullet", "sim.backend"),
        ("sim.mujoco.condim=5", "sim.mujoco.condim"),
        ("sim.mujoco.timestep=0.002", "sim.mujoco.timestep"),
        ("sim.mujoco.solimp=[1.5,0.5,0.001,0.5,2]", "sim.mujoco.solimp"),
        ("sim.mujoco.solref=[0.01,-1]", "sim.mujoco.solref"),
    ],
)
def test_bad_options_name_their_field(override, field):
    with pytest.raises(ConfigError, match=field.replace(".", r"\.")):
        load_task("stand_flat", [override])


def test_the_config_imports_no_mujoco():
    code = "import sys, wbcomp.sim.mujoco.config; print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
