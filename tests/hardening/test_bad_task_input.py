"""Bad task files, CLI overrides and library arguments: one-line errors naming the field and
the rule, raised before anything is simulated or written."""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError, NameLookupError, ParameterError, WbcompError
from wbcomp.interfaces import Command
from wbcomp.runner import register_controller, run_task
from wbcomp.runner.faults import run_fault_campaign

from .conftest import run_cli

WALK = "walk_flat"

# (task, override, error path, words of the rule)
BAD_OVERRIDES = [
    # unknown keys
    ("stand_flat", "durration=1", "durration", "unknown key; valid keys: description"),
    ("stand_flat", "sim.servo.bandwith=20", "sim.servo.bandwith", "unknown key"),
    (WALK, "controller.config.walking.n_step=3", "controller.config.walking.n_step", "unknown key"),
    # wrong types
    ("stand_flat", "duration=abc", "duration", "expected a finite number > 0, got 'abc'"),
    ("stand_flat", "seed=1.5", "seed", "expected an integer >= 0"),
    (
        "stand_flat",
        "initial.base_offset=[0, 0]",
        "initial.base_offset",
        "a list of 3 finite numbers",
    ),
    ("stand_flat", "safety.enabled=maybe", "safety.enabled", "true or false"),
    (
        WALK,
        "controller.config.walking.step_length=abc",
        "controller.config.walking.step_length",
        "number",
    ),
    (WALK, "controller.config.mode=run", "controller.config.mode", "one of 'walk', 'stand'"),
    # out of range
    ("stand_flat", "duration=0", "duration", "> 0"),
    ("stand_flat", "sim.servo.bandwidth=.nan", "sim.servo.bandwidth", "finite number > 0"),
    ("stand_flat", "sim.command_delay=-1", "sim.command_delay", ">= 0"),
    ("stand_flat", "sim.dt=0.00375", "sim.substep", "must divide dt"),
    ("stand_flat", "metrics.fall_tilt_deg=200", "metrics.fall_tilt_deg", "in (0, 180]"),
    ("stand_flat", "sensors.l_ft.force.noise_std=-1", "sensors.l_ft.force.noise_std", ">= 0"),
    ("stand_flat", "sensors.l_ft.force.spike_axis=3", "sensors.l_ft.force.spike_axis", "[0, 2]"),
    ("stand_flat", "sensors.imu.dropout=[{duration: 0}]", "sensors.imu.dropout.0.duration", "> 0"),
    ("stand_flat", "safety.velocity_limit_scale=2", "safety.velocity_limit_scale", "in (0, 1]"),
    ("stand_flat", "safety.position_margin=1", "safety.position_margin", "leaves no room"),
    (
        "stand_flat",
        "initial.joints.l_knee_pitch=5",
        "initial.joints.l_knee_pitch",
        "outside the joint range [0, 2.4]",
    ),
    (
        "stand_flat",
        "initial.joint_velocities.l_knee_pitch=50",
        "initial.joint_velocities.l_knee_pitch",
        "velocity limit",
    ),
    (
        "stand_flat",
        "terrain.boxes=[{center: [0, 0], size: [-1, 1], height: 0.02}]",
        "terrain.boxes.0.size.0",
        "> 0",
    ),
    (WALK, "controller.config.walking.n_steps=-3", "controller.config.walking.n_steps", ">= 1"),
    # negative stiffness / damping
    ("stand_on_obstacle", "actions.0.stiffness_per_kg=-1", "actions.0.stiffness_per_kg", "> 0"),
    ("stand_on_obstacle", "actions.0.damping_per_kg=-5", "actions.0.damping_per_kg", ">= 0"),
    ("arm_lowering", "actions.0.angular_stiffness=-1", "actions.0.angular_stiffness", ">= 0"),
    ("stand_flat", "sim.contact.friction=-0.5", "sim.contact.friction", ">= 0"),
    (
        WALK,
        "controller.config.ankle_compliance={z: {k1: -1000}}",
        "controller.config.ankle_compliance.z.k1",
        "> 0",
    ),
    (
        WALK,
        "controller.config.ankle_compliance={roll: {b: -1}}",
        "controller.config.ankle_compliance.roll.b",
        "> 0",
    ),
    (
        WALK,
        "controller.config.stabilizer={offset_limit: -0.1}",
        "controller.config.stabilizer.offset_limit",
        "> 0",
    ),
    # overrides that cannot apply
    (WALK, "controller.config.stabilizer.r=1", "controller.config.stabilizer", "not a mapping"),
    ("stand_on_obstacle", "actions.3.force=[0, 0, 1]", "actions.3", "out of range"),
]


@pytest.mark.parametrize(("task", "override", "path", "words"), BAD_OVERRIDES)
def test_bad_field_library(bhr6p, task, override, path, words):
    with pytest.raises(ConfigError) as info:
        run_task(
            task,
            overrides=[override, "duration=0.02"] if "duration" not in override else [override],
            robot=bhr6p,
        )
    assert info.value.path == path
    assert words in info.value.rule
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(("task", "override", "path", "words"), BAD_OVERRIDES[::4])
def test_bad_field_cli_writes_nothing(capsys, tmp_path, task, override, path, words):
    out = tmp_path / "run"
    code, stdout, err = run_cli(capsys, "run", task, "--set", override, "--out", str(out))
    assert code == 2 and stdout == ""
    assert err.startswith("error: ") and err.count("\n") == 1
    assert f"{path}: " in err and words in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--set", "duration"], "--set: expected dotted.key=value"),
        (["--set", "x=[1,"], "x: --set value '[1,' is not valid YAML"),
        (["--seed", "-1"], "seed=-1: must be an integer >= 0"),
        (["--set", "controller.name=nope"], "unknown controller 'nope'; valid: "),
        (["--set", "robot=nope"], "unknown robot 'nope'; valid: bhr6p"),
    ],
)
def test_bad_cli_arguments(capsys, tmp_path, args, words):
    code, _, err = run_cli(capsys, "run", "stand_flat", *args, "--out", str(tmp_path / "o"))
    assert code == 2 and err.count("\n") == 1 and words in err
    assert list(tmp_path.iterdir()) == []
    code, _, err = run_cli(capsys, "faults", "stand_flat", "--quick", *args)
    assert code == 2 and err.count("\n") == 1 and words in err


def test_bad_task_files(tmp_path, bhr6p):
    cases = {
        "unknown.yaml": ("duration: 1\ncontrolers: {}\n", "controlers", "unknown key"),
        "type.yaml": ("duration: [1, 2]\n", "duration", "expected a finite number > 0"),
        "nested.yaml": ("sim: {servo: 3}\n", "sim.servo", "expected a mapping with keys"),
        "stiffness.yaml": (
            "actions: [{type: hoist, stiffness: -10}]\n",
            "actions.0.stiffness",
            "> 0",
        ),
        "list.yaml": ("- 1\n", "<root>", "a task file must be a mapping"),
        "yaml.yaml": ("duration: [1,\n", "<file>", "invalid YAML"),
    }
    for name, (text, path, words) in cases.items():
        file = tmp_path / name
        file.write_text(text)
        with pytest.raises(ConfigError) as info:
            run_task(file, robot=bhr6p)
        assert info.value.path == path and words in info.value.rule, name
        assert str(file) in str(info.value) and "\n" not in str(info.value)
    with pytest.raises(ConfigError, match=r"missing.yaml: <file>: no such task file"):
        run_task(tmp_path / "missing.yaml")
    with pytest.raises(NameLookupError, match=r"valid: .*stand_flat"):
        run_task("no_such_task")


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"task": 123}, "task"),
        ({"overrides": "duration=0.1"}, "overrides"),
        ({"overrides": [3]}, "overrides"),
        ({"seed": True}, "seed"),
        ({"seed": -2}, "seed"),
        ({"robot": "bhr6p"}, "robot"),
        ({"observers": 3}, "observers"),
        ({"writers": [3]}, "writers"),
    ],
)
def test_bad_library_arguments(kwargs, name):
    args = {"task": "stand_flat", **kwargs}
    with pytest.raises(ParameterError) as info:
        run_task(**args)
    assert info.value.name == name and "\n" not in str(info.value)


def test_bad_campaign_arguments(tmp_path):
    with pytest.raises(ParameterError, match="only='latency_1'"):
        run_fault_campaign("stand_flat", tmp_path / "c", quick=True, only="latency_1")
    with pytest.raises(ConfigError, match="fault time"):
        run_fault_campaign("stand_flat", tmp_path / "c", quick=True, fault_time=-1.0)
    assert list(tmp_path.iterdir()) == []


class BreaksLate:
    """Raises in the middle of the run (a controller bug)."""

    def __init__(self, robot, dt, config, context):
        self.q = np.array(context.q_init[7:])

    def reset(self, obs):
        pass

    def step(self, obs):
        if obs.t > 0.1:
            raise ZeroDivisionError("late bug")
        return Command(q=self.q)

    def metrics(self):
        return {}


register_controller("test_breaks_late", BreaksLate, replace=True)


def test_no_partial_output_on_any_failure(tmp_path, bhr6p):
    out = tmp_path / "run"
    out.mkdir()
    (out / "metrics.json").write_text("{}")  # a previous run's output
    raising = {
        "duration": 0.3,
        "controller": {"name": "test_breaks_late"},
        "safety": {"on_exception": "raise"},
    }
    with pytest.raises(ZeroDivisionError):
        run_task(raising, out_dir=out, robot=bhr6p)

    def bad_writer(folder, result):
        (folder / "half.txt").write_text("half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        run_task(
            "stand_flat",
            out_dir=out,
            overrides=["duration=0.05"],
            writers=[bad_writer],
            robot=bhr6p,
        )
    with pytest.raises(WbcompError):  # the simulation diverges: base faster than max_speed
        run_task(
            "stand_flat",
            out_dir=out,
            overrides=["duration=0.3", "sim.max_speed=0.01", "initial.base_offset=[0, 0, 0.1]"],
            robot=bhr6p,
        )
    # the old output is untouched and no temporary folder is left
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json"]
    assert (out / "metrics.json").read_text() == "{}"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    # with the default safety settings the same controller bug is survived and reported
    held = run_task({**raising, "safety": {"latch_after": 0.0}}, out_dir=out, robot=bhr6p)
    assert held.metrics["faults"]["controller_exception"] == 1
    assert "late bug" in held.metrics["safety"]["safe_mode_reason"]
    assert (out / "log.npz").is_file()
