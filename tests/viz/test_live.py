from __future__ import annotations

import meshcat
import numpy as np
import pytest

from wbcomp.viz import LiveViewer, ViewerError, write_replay_html
from wbcomp.viz.scene import ROBOT_PATH, delete

from .chromium import changed, find_chromium, load_rgb, render
from .conftest import synthetic_motion


@pytest.fixture()
def viewer(bhr6p):
    boxes = [{"center": [0.6, 0.0, 0.0125], "size": [0.3, 1.0, 0.025]}]
    v = LiveViewer(bhr6p, terrain_boxes=boxes, footsteps=[[0.2, 0.1, 0.0, 0.0]], fps=30.0)
    yield v
    v.close()


@pytest.mark.slow
def test_live_viewer_throttles_to_fps_of_sim_time(viewer, bhr6p):
    assert viewer.url.startswith("http://127.0.0.1:")
    t, qs, markers, forces = synthetic_motion(bhr6p, duration=2.0)
    sent = 0
    for i in range(len(t)):
        sent += viewer.update(
            t[i],
            qs[i],
            markers={k: v[i] for k, v in markers.items()},
            forces={k: v[i] for k, v in forces.items()},
        )
    assert sent == pytest.approx(2.0 * 30 + 1, abs=1)
    assert viewer.update(10.0, qs[-1], force=True)
    assert not viewer.update(10.01, qs[-1])
    assert viewer.update(10.04, qs[-1])
    assert viewer.update(0.0, qs[0])  # time went back: a new run starts drawing at once


@pytest.mark.slow
def test_live_viewer_shows_ground_truth(viewer, bhr6p, monkeypatch):
    from types import SimpleNamespace

    sent: list[dict] = []
    send = viewer._send_all
    monkeypatch.setattr(viewer, "_send_all", lambda cmds: (sent.extend(cmds), send(cmds)))
    q = bhr6p.q_stand
    truth = SimpleNamespace(
        t=0.0,
        q=q,
        com=bhr6p.com(q),
        contact_forces={"l_sole": np.array([0.0, 0.0, 250.0]), "r_hand": np.zeros(3)},
        contact_cops={"l_sole": np.array([0.0, 0.1, 0.0]), "r_hand": np.full(3, np.nan)},
    )
    assert viewer.show(truth, markers={"dcm": np.array([0.0, 0.0, 0.0])})
    poses = {
        c["path"]: np.reshape(c["matrix"], (4, 4)).T for c in sent if c["type"] == "set_transform"
    }
    np.testing.assert_allclose(poses["/meshcat/markers/com"][:3, 3], truth.com)
    arrow = poses["/meshcat/forces/l_sole"]
    np.testing.assert_allclose(arrow[:3, 3], [0.0, 0.1, 0.0])
    np.testing.assert_allclose(arrow[:3, 2], [0.0, 0.0, 250.0 * viewer.style.force_scale])
    assert poses["/meshcat/forces/r_hand"][2, 3] < -10  # no contact: hidden
    truth.t = 0.01
    assert not viewer.show(truth)  # within the same frame period


def test_live_viewer_close_stops_its_server(bhr6p):
    v = LiveViewer(bhr6p)
    proc = v._window.server_proc
    assert proc.poll() is None
    v.close()
    assert proc.poll() is not None
    v.close()  # idempotent
    with pytest.raises(ViewerError, match="closed"):
        v.update(0.0, bhr6p.q_stand, force=True)


def test_replay_needs_no_server(tmp_path, bhr6p, monkeypatch):
    def no_server(*args, **kwargs):
        raise AssertionError("write_replay_html must not start a Meshcat server")

    monkeypatch.setattr(meshcat, "Visualizer", no_server)
    monkeypatch.setattr(meshcat.visualizer, "ViewerWindow", no_server)
    t, qs, _, _ = synthetic_motion(bhr6p, duration=0.5)
    assert write_replay_html(tmp_path / "replay.html", bhr6p, t, qs).stat().st_size > 0


@pytest.mark.slow
@pytest.mark.skipif(find_chromium() is None, reason="needs Chromium (apt-get install chromium)")
def test_live_viewer_draws_the_robot_in_a_browser(viewer, bhr6p, tmp_path):
    q = bhr6p.q_stand
    viewer.update(0.0, q, markers={"com": bhr6p.com(q)}, force=True)
    render(viewer.url, tmp_path / "live.png", budget_ms=1500)
    viewer._send_all([delete(ROBOT_PATH)])
    render(viewer.url, tmp_path / "empty.png", budget_ms=1500)
    with_robot, without = load_rgb(tmp_path / "live.png"), load_rgb(tmp_path / "empty.png")
    robot = changed(with_robot, without)
    rows = np.flatnonzero(robot.any(axis=1))
    cols = np.flatnonzero(robot.any(axis=0))
    assert robot.mean() > 0.02
    assert rows[-1] - rows[0] > 1.2 * (cols[-1] - cols[0])
