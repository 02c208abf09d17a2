"""run_task: controllers by name, outputs, metrics, determinism."""

from __future__ import annotations

import json

import numpy as np
import pytest

from wbcomp.exceptions import ConfigError, ControlError, NameLookupError
from wbcomp.interfaces import Command
from wbcomp.runner import ControllerContext, RunObserver, register_controller, run_task
from wbcomp.runner.controller import available_controllers, make_controller

SHORT = ["duration=0.2"]
#: Files every run with an output folder writes (the viewer's writers are added by the CLI).
OUTPUTS = {"log.npz", "metrics.json", "task.yaml"}


class Lean:
    """Composite test controller: a `hold` inside, plus a logged offset."""

    def __init__(self, robot, dt, config, context: ControllerContext):
        self.inner = context.make_controller("hold", config.get("inner", {}))
        self.joint = robot.joint_names.index("waist_pitch")
        self.offset = float(config.get("offset", 0.1))
        self.steps = 0

    def reset(self, obs):
        self.inner.reset(obs)

    def step(self, obs):
        cmd = self.inner.step(obs)
        q = np.array(cmd.q)
        q[self.joint] += self.offset
        self.steps += 1
        return Command(q=q, info={"offset": self.offset, "fz": np.array([obs.ft["l_ft"].force[2]])})

    def metrics(self):
        return {"steps": self.steps, "fallen": "controller's own view"}


register_controller("test_lean", Lean, replace=True)


def test_registry_names_and_errors(bhr6p):
    assert {"hold", "test_lean"} <= set(available_controllers())
    with pytest.raises(NameLookupError, match="hold"):
        make_controller("nope", bhr6p, 0.004)
    with pytest.raises(ConfigError, match="cannot import"):
        make_controller("no.such.module:Thing", bhr6p, 0.004)
    with pytest.raises(ConfigError, match="already registered"):
        register_controller("test_lean", lambda *a: None)
    ctrl = make_controller("wbcomp.runner.hold:HoldController", bhr6p, 0.004)
    assert ctrl.metrics() == {}


def test_composite_controller_info_metrics_and_outputs(tmp_path, bhr6p):
    out = tmp_path / "run"
    result = run_task(
        {"duration": 0.4, "controller": {"name": "test_lean", "config": {"offset": 0.05}}},
        out_dir=out,
        robot=bhr6p,
    )
    m = result.metrics
    assert m["steps"] == 100
    assert m["fallen"] is False and m["controller/fallen"] == "controller's own view"
    log = result.log
    np.testing.assert_allclose(log["ctrl/offset"], 0.05)
    assert log["ctrl/fz"].shape == (100, 1) and np.all(log["ctrl/fz"][10:] > 100.0)
    waist = bhr6p.joint_names.index("waist_pitch")
    assert log["cmd/q"][-1, waist] == pytest.approx(bhr6p.q_stand[7 + waist] + 0.05)
    assert log["gt/q"][-1, 7 + waist] == pytest.approx(bhr6p.q_stand[7 + waist] + 0.05, abs=1e-3)
    for key in (
        "fallen",
        "duration_s",
        "max_torso_tilt_deg",
        "peak_contact_force_N",
        "max_penetration_m",
        "wall_time_s",
        "realtime_factor",
    ):
        assert key in m
    assert set(m["peak_contact_force_N"]) == set(log["meta/body_names"])
    files = {p.name for p in out.iterdir()}
    assert files == OUTPUTS
    saved = json.loads((out / "metrics.json").read_text())
    assert saved["steps"] == 100
    npz = np.load(out / "log.npz")
    np.testing.assert_array_equal(npz["gt/com"], log["gt/com"])
    assert list(npz["meta/joint_names"]) == list(bhr6p.joint_names)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no temp folders left


class Exploding:
    def __init__(self, robot, dt, config, context):
        self.n = robot.n_joints

    def reset(self, obs):
        pass

    def step(self, obs):
        if obs.t > 0.05:
            return Command(q=np.full(self.n, np.nan))
        return Command(q=np.zeros(self.n))

    def metrics(self):
        return {}


def test_failed_run_leaves_no_output(tmp_path, bhr6p):
    register_controller("test_exploding", Exploding, replace=True)
    out = tmp_path / "run"
    task = {
        "duration": 0.2,
        "controller": {"name": "test_exploding"},
        "safety": {"on_exception": "raise"},
    }
    with pytest.raises(ControlError, match="non-finite"):
        run_task(task, out_dir=out, robot=bhr6p)
    assert list(tmp_path.iterdir()) == []
    # an existing output folder is replaced only by a complete run
    out.mkdir()
    (out / "old.txt").write_text("old")
    with pytest.raises(ControlError):
        run_task(task, out_dir=out, robot=bhr6p)
    assert (out / "old.txt").exists()
    run_task("stand_flat", out_dir=out, overrides=SHORT, robot=bhr6p)
    files = {p.name for p in out.iterdir()}
    assert OUTPUTS <= files and "old.txt" not in files
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_same_seed_bit_identical_log(tmp_path, bhr6p):
    noisy = [
        *SHORT,
        "sensors.l_ft.force.noise_std=5.0",
        "sensors.imu.angular_velocity.noise_std=0.01",
        "sensors.encoders.position.noise_std=0.001",
    ]
    paths = []
    for i, seed in enumerate((7, 7, 8)):
        out = tmp_path / f"r{i}"
        run_task("drop", out_dir=out, overrides=noisy, seed=seed, robot=bhr6p)
        paths.append((out / "log.npz").read_bytes())
    assert paths[0] == paths[1]
    assert paths[0] != paths[2]


def test_stand_metrics_and_observer(bhr6p):
    seen = []

    class Count(RunObserver):
        def tick(self, k, obs, gt, command):
            seen.append(k)

    result = run_task("stand_flat", overrides=["duration=1.0"], observers=[Count()], robot=bhr6p)
    m = result.metrics
    assert seen == list(range(250))
    assert not m["fallen"] and m["fall_time_s"] is None
    assert m["max_torso_tilt_deg"] < 0.5
    weight = bhr6p.mass * 9.81
    assert 0.5 * weight < m["peak_contact_force_N"]["l_sole"] < weight
    assert 0.0 < m["max_penetration_m"] < 1e-3
    assert m["realtime_factor"] > 0


@pytest.mark.slow
def test_fall_detected(bhr6p):
    push = ["actions=[{type: push, start: 0.1, duration: 0.3, force: [250, 0, 0]}]", "duration=2.0"]
    m = run_task("stand_flat", overrides=push, robot=bhr6p).metrics
    assert m["fallen"] and 0.1 < m["fall_time_s"] < 2.0
    assert m["max_torso_tilt_deg"] > 30.0
