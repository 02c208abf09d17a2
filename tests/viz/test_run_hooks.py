from __future__ import annotations

import meshcat
import numpy as np
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.runner.run import run_task
from wbcomp.viz import LiveViewObserver, write_run_replay
from wbcomp.viz.run_hooks import info_markers, marker_key, replay_inputs

from .test_replay import decode_commands


def test_marker_keys():
    assert marker_key("dcm") == "dcm"
    assert marker_key("dcm_des") == "dcm_des"
    assert marker_key("walking/vrp_ref") == "vrp_ref"
    assert marker_key("com") == "com_ctrl"
    assert marker_key("compliance_dz") is None
    assert marker_key("com_offset") is None
    assert marker_key("dcm_meas") == "dcm_meas"
    assert marker_key("ankle_torque") is None
    markers = info_markers({"dcm": np.ones(3), "vrp": np.ones(2), "dz": 0.1, "zmp_des": [0, 0, 0]})
    assert sorted(markers) == ["dcm", "zmp_des"]


def test_replay_inputs_from_a_log():
    n = 5
    log = {
        "t": np.arange(n) * 0.004,
        "gt/q": np.zeros((n, 28)),
        "gt/com": np.ones((n, 3)),
        "ctrl/dcm_des": np.full((n, 3), 2.0),
        "ctrl/gain": np.ones(n),
        "gt/contact/l_sole/force": np.tile([0.0, 0.0, 300.0], (n, 1)),
        "gt/contact/l_sole/cop": np.zeros((n, 3)),
        "gt/contact/chest/force": np.zeros((n, 3)),
        "gt/contact/chest/cop": np.full((n, 3), np.nan),
    }
    t, q, markers, forces = replay_inputs(log)
    assert t.shape == (n,) and q.shape == (n, 28)
    assert sorted(markers) == ["com", "dcm_des"]
    assert sorted(forces) == ["chest", "l_sole"]
    np.testing.assert_allclose(forces["l_sole"][1][:, 2], 300.0)
    with pytest.raises(ParameterError, match="gt/q"):
        replay_inputs({"t": log["t"]})


def test_run_writes_a_replay_without_starting_a_server(tmp_path, monkeypatch):
    def no_server(*args, **kwargs):
        raise AssertionError("a run without --viz must not start a Meshcat server")

    monkeypatch.setattr(meshcat, "Visualizer", no_server)
    monkeypatch.setattr(meshcat.visualizer, "ViewerWindow", no_server)
    out = tmp_path / "drop"
    result = run_task("drop", out_dir=out, overrides=["duration=0.3"], writers=[write_run_replay])
    cmds = decode_commands((out / "replay.html").read_text(encoding="utf-8"))
    paths = {a["path"] for a in cmds[-1]["animations"]}
    assert "/meshcat/markers/com" in paths
    bodies = [str(b) for b in result.log["meta/body_names"]]
    assert {f"/meshcat/forces/{b}" for b in bodies} <= paths


@pytest.mark.slow
def test_live_view_observer_follows_a_run_and_stops(bhr6p):
    urls: list[str] = []
    observer = LiveViewObserver(announce=urls.append, realtime=False)
    assert observer.url is None  # nothing started before the run
    try:
        run_task("drop", overrides=["duration=0.2"], observers=[observer], robot=bhr6p)
        assert urls == [f"Meshcat viewer: {observer.url}"]
        proc = observer.viewer._window.server_proc
        assert proc.poll() is None  # still up after the run: the caller closes it
    finally:
        observer.close()
    assert proc.poll() is not None and observer.url is None
