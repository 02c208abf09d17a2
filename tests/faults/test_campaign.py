"""Fault campaign: the fault list, the runs, the table, the files and the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from wbcomp.cli import main
from wbcomp.exceptions import ConfigError, NameLookupError
from wbcomp.interfaces import Command
from wbcomp.runner import load_task, register_controller
from wbcomp.runner.faults import (
    FT_FULL_SCALE_FORCE,
    FT_FULL_SCALE_TORQUE,
    run_fault_campaign,
    standard_faults,
)

REQUIRED = {
    "none",
    "ft_noise_1pct",
    "ft_noise_3pct",
    "ft_bias_pos",
    "ft_bias_neg",
    "ft_spikes",
    "l_ft_dropout_nan",
    "l_ft_dropout_stale",
    "imu_noise",
    "imu_bias",
    "latency_1",
    "latency_2",
}


def test_fault_list_covers_the_issue_and_every_case_validates():
    cases = standard_faults(0.4)
    names = [c.name for c in cases]
    assert names[0] == "none" and len(set(names)) == len(names)
    assert REQUIRED <= set(names)
    by_name = {c.name: load_task("stand_flat", dict(c.overrides)).config for c in cases}
    s = by_name["ft_noise_1pct"].sensors
    assert s.l_ft.force.noise_std == 0.01 * FT_FULL_SCALE_FORCE == s.r_ft.force.noise_std
    assert s.r_ft.torque.noise_std == 0.01 * FT_FULL_SCALE_TORQUE
    assert by_name["ft_noise_3pct"].sensors.l_ft.force.noise_std == pytest.approx(30.0)
    assert by_name["ft_bias_neg"].sensors.r_ft.torque.bias == -2.0
    assert by_name["ft_bias_pos"].sensors.l_ft.force.bias == 20.0
    spikes = by_name["ft_spikes"].sensors.l_ft.force
    assert spikes.spike_magnitude == 1000.0 and spikes.spike_times == (0.4,)
    (window,) = by_name["imu_dropout_stale"].sensors.imu.dropout
    assert (window.start, window.duration, window.mode) == (0.4, 0.05, "stale")
    assert by_name["latency_2"].sim.command_delay == 2
    assert by_name["none"] == load_task("stand_flat").config
    with pytest.raises(ConfigError, match="fault_time"):
        standard_faults(float("nan"))


class SensorWatch:
    """Holds the posture and counts what its sensors report (to see the faults)."""

    def __init__(self, robot, dt, config, context):
        self.q = np.array(context.q_init[7:])
        self.nan = dict.fromkeys(("l_ft", "r_ft", "imu", "encoders"), 0)
        self.stale = dict.fromkeys(self.nan, 0)
        self.prev = None
        self.max_fz = 0.0

    def reset(self, obs):
        pass

    def step(self, obs):
        now = {
            "l_ft": obs.ft["l_ft"].force,
            "r_ft": obs.ft["r_ft"].force,
            "imu": obs.imu.angular_velocity,
            "encoders": obs.q_joints,
        }
        for key, x in now.items():
            self.nan[key] += int(np.isnan(x).any())
            if self.prev is not None and np.array_equal(x, self.prev[key]):
                self.stale[key] += 1
        self.prev = {k: np.array(v) for k, v in now.items()}
        f = np.abs(obs.ft["l_ft"].force)
        self.max_fz = max(self.max_fz, float(np.fmax.reduce(f, initial=0.0)))
        return Command(q=self.q)

    def metrics(self):
        return {"nan": self.nan, "stale": self.stale, "max_fz": self.max_fz}


register_controller("test_sensor_watch", SensorWatch, replace=True)


@pytest.mark.slow
def test_quick_campaign_injects_each_fault_and_writes_the_table(tmp_path, bhr6p):
    noise = {"force": {"noise_std": 0.1}}
    task = {
        "description": "watch",
        "duration": 3.0,
        "controller": {"name": "test_sensor_watch"},
        # a little noise everywhere, so that a repeated sample means a stale sensor
        "sensors": {
            "l_ft": noise,
            "r_ft": noise,
            "imu": {"angular_velocity": {"noise_std": 1e-4}},
            "encoders": {"position": {"noise_std": 1e-6}},
        },
    }
    seen = []
    out = tmp_path / "campaign"
    campaign = run_fault_campaign(
        task, out, quick=True, robot=bhr6p, progress=lambda row: seen.append(row.case.name)
    )
    names = [c.name for c in standard_faults(0.4)]
    assert seen == names and [r.case.name for r in campaign.results] == names
    assert campaign.duration == 1.0 and campaign.fault_time == pytest.approx(0.4)
    rows = {r.case.name: r for r in campaign.results}
    assert not any(r.fallen for r in campaign.results) and campaign.failed == ()
    watch = {n: r.metrics for n, r in rows.items()}
    assert watch["none"]["nan"] == dict.fromkeys(("l_ft", "r_ft", "imu", "encoders"), 0)
    for sensor in ("l_ft", "r_ft", "imu", "encoders"):
        counts = watch[f"{sensor}_dropout_nan"]["nan"]
        assert counts[sensor] == 13  # ticks with 0.4 <= t < 0.45
        assert sum(counts.values()) == counts[sensor]  # one sensor only
        assert watch["none"]["stale"][sensor] == 0
        assert watch[f"{sensor}_dropout_stale"]["stale"] == {**watch["none"]["stale"], sensor: 13}
    assert watch["ft_spikes_z"]["max_fz"] > 1000.0 > watch["ft_noise_3pct"]["max_fz"]
    assert rows["none"].com_deviation_m == 0.0
    # the table and the files
    md = (out / "faults.md").read_text()
    assert md == campaign.to_markdown()
    assert md.count("\n| ") == len(names) + 1 and "survived 20/20" in md
    saved = json.loads((out / "faults.json").read_text())
    assert saved["total"] == len(names) and saved["ft_full_scale"]["force_N"] == 1000.0
    assert saved["results"][0]["fault"] == "none" and "metrics" in saved["results"][0]
    assert sorted(p.name for p in out.iterdir()) == ["faults.json", "faults.md"]


def test_bad_campaign_input_fails_before_any_run(tmp_path):
    out = tmp_path / "c"
    with pytest.raises(NameLookupError, match="ft_noise_1pct"):
        run_fault_campaign("stand_flat", out, quick=True, only=["ft_noise_2pct"])
    with pytest.raises(ConfigError, match=r"--at: fault time must be a number in \[0, 1\) s"):
        run_fault_campaign("stand_flat", out, quick=True, fault_time=2.0)
    with pytest.raises(ConfigError, match="duration"):
        run_fault_campaign("stand_flat", out, quick=True, overrides=["duration=-1"])
    (tmp_path / "file").write_text("x")
    with pytest.raises(ConfigError, match="not a folder"):
        run_fault_campaign("stand_flat", tmp_path / "file", quick=True, only=["latency_1"])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def run_cli(capsys, *args):
    with pytest.raises(SystemExit) as info:
        main(list(args))
        raise SystemExit(0)
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


@pytest.mark.slow
def test_cli(capsys, tmp_path):
    out = tmp_path / "f"
    code, text, err = run_cli(
        capsys, "faults", "stand_flat", "--quick", "--only", "latency_1", "--out", str(out)
    )
    assert code == 0, err
    assert "| latency_1 | no |" in text and "| none | no |" in text
    assert "latency_1" in err  # progress on stderr
    assert (out / "faults.md").is_file() and (out / "faults.json").is_file()
    code, _, err = run_cli(capsys, "faults", "stand_flat", "--quick", "--only", "nope")
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1
    code, _, err = run_cli(capsys, "faults", "stand_flat", "--quick", "--set", "sim.dt=-1")
    assert code == 2 and "sim.dt" in err
    push = "actions=[{type: push, start: 0.05, duration: 0.5, force: [400, 0, 0]}]"
    code, text, _ = run_cli(
        capsys,
        "faults",
        "stand_flat",
        "--quick",
        "--only",
        "latency_1",
        "--set",
        push,
        "--strict",
        "-q",
    )
    assert code == 1 and "| latency_1 | **yes**" in text


def test_a_diverging_run_is_a_failed_row_not_a_crash(tmp_path, bhr6p):
    diverge = ["sim.max_speed=0.01", "initial.base_offset=[0, 0, 0.1]"]
    campaign = run_fault_campaign(
        "stand_flat", tmp_path / "c", quick=True, only=["latency_1"], overrides=diverge, robot=bhr6p
    )
    assert campaign.failed == ("none", "latency_1") and campaign.survived == ()
    for row in campaign.results:
        assert row.fallen and row.error is not None and row.error.startswith("SimulationError")
    md = (tmp_path / "c" / "faults.md").read_text()
    assert md.count("**error**: SimulationError") == 2 and "survived 0/2" in md
    saved = json.loads((tmp_path / "c" / "faults.json").read_text())
    assert saved["results"][1]["max_torso_tilt_deg"] is None  # NaN -> null: strict JSON


def test_a_run_latched_in_safe_mode_is_not_a_survivor():
    """A frozen robot holding its last safe command did not fall, but did not cope either."""
    from wbcomp.runner.faults import FaultCampaign, FaultCase, FaultResult

    def row(name, latched):
        metrics = {"safety": {"latched_time_s": latched}}
        return FaultResult(
            FaultCase(name, name), False, None, 1.0, {}, (0.0, 0.0, 0.0), {}, 0.0, None, metrics
        )

    ok, frozen = row("none", None), row("imu_noise", 4.7)
    assert ok.coped and not frozen.coped and frozen.latched_time_s == pytest.approx(4.7)
    campaign = FaultCampaign("walk_flat", 11.5, 4.6, 0, False, (ok, frozen))
    assert campaign.survived == ("none",) and campaign.failed == ("imu_noise",)
    md = campaign.to_markdown()
    assert "survived 1/2" in md and "**safe mode latched** (4.70 s)" in md
