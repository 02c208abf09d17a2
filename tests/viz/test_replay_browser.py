"""The replay page in a real headless browser: the robot is drawn, scrubbing and playback work."""

from __future__ import annotations

import re

import numpy as np
import pytest

from wbcomp.viz import write_replay_html
from wbcomp.viz.browser import replay_url, screenshot_replay

from .chromium import changed, find_chromium, load_rgb, render
from .conftest import synthetic_motion

pytestmark = [
    pytest.mark.skipif(
        find_chromium() is None,
        reason="headless browser test needs Chromium (Debian: apt-get install -y chromium)",
    ),
    pytest.mark.slow,  # a headless browser per test: seconds each
]


@pytest.fixture(scope="module")
def page(tmp_path_factory, bhr6p):
    t, qs, markers, forces = synthetic_motion(bhr6p, duration=6.0)
    path = tmp_path_factory.mktemp("run") / "replay.html"
    boxes = [{"center": [1.5, 0.0, 0.0125], "size": [0.3, 1.0, 0.025]}]
    write_replay_html(path, bhr6p, t, qs, terrain_boxes=boxes, markers=markers, forces=forces)
    return path


def shot(page, tmp_path, name: str, fragment: str, **kwargs):
    png = tmp_path / f"{name}.png"
    dom = render(f"{page.as_uri()}#{fragment}", png, **kwargs)
    return load_rgb(png), dom


def test_canvas_draws_the_robot(page, tmp_path):
    screenshot_replay(page, tmp_path / "robot.png", t=1.0, gui=False, size=(640, 480))
    with_robot = load_rgb(tmp_path / "robot.png")
    without, _ = shot(page, tmp_path, "empty", "t=1&nogui&hide=robot")
    assert with_robot.std() > 10  # not a blank canvas
    robot = changed(with_robot, without)
    h = robot.shape[0]
    assert robot.mean() > 0.02, "too few pixels differ when the robot is hidden"
    rows = np.flatnonzero(robot.any(axis=1))
    cols = np.flatnonzero(robot.any(axis=0))
    height, width = rows[-1] - rows[0], cols[-1] - cols[0]
    assert height > 0.3 * h  # a standing humanoid fills a good part of the view...
    assert height > 1.2 * width  # ...and is taller than wide


def test_animation_advances(page, tmp_path):
    start, _ = shot(page, tmp_path, "t0", "t=0&nogui")
    scrubbed, _ = shot(page, tmp_path, "t3", "t=3&nogui")
    assert changed(start, scrubbed).mean() > 0.01  # scrubbing moves the robot
    # Autoplay: after 2.5 s of virtual time the clock and the picture have moved on (how far
    # varies: headless Chromium grants animation frames irregularly under virtual time).
    played, dom = shot(page, tmp_path, "play", "nogui", budget_ms=2500, dump_dom=True)
    match = re.search(r'id="wb-time">t = ([0-9.]+) / ([0-9.]+) s', dom)
    assert match is not None, "the control bar's time label is missing"
    assert float(match.group(1)) > 0.1
    assert float(match.group(2)) == pytest.approx(6.0, abs=0.05)
    assert changed(start, played).mean() > 0.01


def test_replay_url_fragment(tmp_path):
    page = tmp_path / "replay.html"
    assert replay_url(page) == page.resolve().as_uri()
    url = replay_url(page, t=2.5, hide=("robot", "forces"), gui=False, follow=False)
    assert url.endswith("#t=2.5&hide=robot,forces&nogui&nofollow")
