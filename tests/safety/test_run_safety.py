"""The safety layer inside run_task: metrics.json, log.npz, the robot holding on."""

from __future__ import annotations

import json

import numpy as np
import pytest

from wbcomp.interfaces import Command
from wbcomp.runner import register_controller, run_task
from wbcomp.runner.safety import FAULT_KINDS


class Faulty:
    """Holds the initial posture; from ``at`` [s] on does what ``mode`` says."""

    def __init__(self, robot, dt, config, context):
        self.q = np.array(context.q_init[7:])
        self.mode = config.get("mode", "ok")
        self.at = float(config.get("at", 0.1))
        self.joint = robot.joint_names.index(config.get("joint", "l_elbow_pitch"))
        self.value = float(config.get("value", 0.0))
        self.steps = 0

    def reset(self, obs):
        pass

    def step(self, obs):
        self.steps += 1
        q = self.q.copy()
        if obs.t >= self.at - 1e-9:
            if self.mode == "raise":
                raise RuntimeError("controller bug")
            if self.mode == "nan":
                q[self.joint] = np.nan
            if self.mode == "set":
                q[self.joint] = self.value
        return Command(q=q, info={"offset": np.zeros((2, 3))})

    def metrics(self):
        return {"steps": self.steps}


register_controller("test_faulty", Faulty, replace=True)


def task(mode, duration=0.5, **config):
    return {
        "duration": duration,
        "controller": {"name": "test_faulty", "config": {"mode": mode, **config}},
    }


def test_clean_stand_has_zero_faults_and_safety_logs(tmp_path, bhr6p):
    result = run_task("stand_flat", out_dir=tmp_path / "r", overrides=["duration=0.4"], robot=bhr6p)
    assert result.metrics["faults"] == dict.fromkeys(FAULT_KINDS, 0)
    saved = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert saved["faults"] == dict.fromkeys(FAULT_KINDS, 0)
    assert saved["safety"]["safe_mode"] is False and saved["safety"]["enabled"] is True
    log = result.log
    assert log["safety/events"].shape == (100, len(FAULT_KINDS)) and not log["safety/events"].any()
    np.testing.assert_array_equal(log["safety/q_raw"], log["cmd/q"])
    assert not log["safety/safe_mode"].any()


@pytest.mark.parametrize(
    ("mode", "kind"), [("raise", "controller_exception"), ("nan", "non_finite_command")]
)
def test_controller_failure_holds_the_posture(bhr6p, mode, kind):
    # it keeps failing from t = 0.1 s: asked again for latch_after = 0.2 s, then latched
    result = run_task(task(mode, at=0.1), robot=bhr6p)
    m, log = result.metrics, result.log
    assert m["faults"][kind] == 51 and sum(m["faults"].values()) == 51
    assert m["safety"]["safe_mode"] and m["safety"]["safe_mode_time_s"] == pytest.approx(0.1)
    assert m["safety"]["latched_time_s"] == pytest.approx(0.3)
    assert m["steps"] == 76  # called until it latched, then never again
    assert not m["fallen"]
    k = 25  # t = 0.1 s
    assert log["safety/safe_mode"][:k].sum() == 0 and log["safety/safe_mode"][k:].all()
    assert log["safety/events"][k, FAULT_KINDS.index(kind)] == 1.0
    np.testing.assert_array_equal(
        log["cmd/q"][k:], np.broadcast_to(log["cmd/q"][k - 1], log["cmd/q"][k:].shape)
    )
    assert np.isnan(log["ctrl/offset"][k:]).all()  # no controller info in safe mode
    assert np.isfinite(log["cmd/q"]).all()


def test_command_beyond_joint_limit_is_clamped_on_the_robot(bhr6p):
    j = bhr6p.joint_names.index("l_elbow_pitch")  # range [-2.3, 0] rad
    result = run_task(task("set", at=0.1, value=1.0), robot=bhr6p)
    m, log = result.metrics, result.log
    assert m["faults"]["clamped_position"] == 125 - 25  # every tick from t = 0.1 s on
    assert m["faults"]["clamped_velocity"] == 12  # 0.3 rad to go at 6 rad/s: 12.5 ticks
    assert m["safety"]["clamped_joints"] == {"l_elbow_pitch": 100 + 12}
    cmd = log["cmd/q"][:, j]
    assert cmd.max() == pytest.approx(bhr6p.q_max[j]) and np.all(
        np.diff(cmd) <= bhr6p.v_max[j] * 0.004 + 1e-12
    )
    assert log["gt/q"][:, 7 + j].max() <= bhr6p.q_max[j] + 1e-3
    assert log["safety/q_raw"][-1, j] == 1.0


def test_on_exception_raise_from_the_task_file(tmp_path, bhr6p):
    out = tmp_path / "run"
    with pytest.raises(RuntimeError, match="controller bug"):
        run_task({**task("raise"), "safety": {"on_exception": "raise"}}, out_dir=out, robot=bhr6p)
    assert list(tmp_path.iterdir()) == []
    # monitor only: the limit violation is counted but reaches the robot
    m = run_task(
        {**task("set", duration=0.3, value=1.0), "safety": {"enabled": False}}, robot=bhr6p
    ).metrics
    assert m["faults"]["clamped_position"] > 0 and m["safety"]["enabled"] is False
