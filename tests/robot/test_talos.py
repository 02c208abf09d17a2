"""Talos from example-robot-data through the same Robot API."""

from __future__ import annotations

import numpy as np
import pytest

from wbcomp.robot_description import cache_dir


def test_talos_loads(talos):
    assert talos.name == "talos"
    assert talos.n_joints == talos.nv - 6 == 32
    assert 85.0 < talos.mass < 100.0
    urdf = talos.description_dir / "robot.urdf"
    assert urdf.is_file() and urdf == talos.urdf_path
    assert "package://" not in urdf.read_text()
    for frame in talos.frames.as_dict().values():
        assert frame in talos.frame_names
    q = talos.q_stand
    for side in ("left", "right"):
        placement = talos.frame_placement(q, talos.frames.sole(side))
        assert abs(placement.translation[2]) < 1e-6
        np.testing.assert_allclose(placement.rotation[:, 2], [0, 0, 1], atol=1e-6)
        assert talos.arm_jacobian(q, side).shape == (3, 3)
        assert np.isfinite(talos.hand_height(q, side))
    np.testing.assert_allclose(talos.com(q)[0], 0.0, atol=1e-6)


def test_talos_cache_honours_env(tmp_path, monkeypatch):
    import wbcomp.robot as wr

    monkeypatch.setenv("WBCOMP_CACHE_DIR", str(tmp_path))
    assert cache_dir() == tmp_path
    robot = wr.load_robot("talos")
    assert robot.description_dir.parent == tmp_path


@pytest.mark.slow
def test_placo_loads_both_descriptions(bhr6p, talos):
    placo = pytest.importorskip("placo")
    for robot in (bhr6p, talos):
        wrapper = placo.RobotWrapper(str(robot.description_dir))
        assert wrapper.model.nq == robot.nq
        for frame in (robot.frames.l_sole, robot.frames.l_hand, robot.frames.l_knee):
            assert wrapper.model.existFrame(frame)
