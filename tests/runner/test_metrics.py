"""MetricsTracker: peak contact forces and the fall criteria, tick by tick."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np

from wbcomp.runner.metrics import MetricsTracker
from wbcomp.runner.task import MetricsConfig


def _gt(t, forces, tilt_cos=1.0, com_z=0.8):
    rot = np.eye(3)
    rot[2, 2] = tilt_cos
    return SimpleNamespace(
        t=t,
        torso_orientation=rot,
        contact_forces=forces,
        com=np.array([0.0, 0.0, com_z]),
        penetration=0.0,
        base_position=np.zeros(3),
    )


def test_peak_force_is_the_exact_norm_of_the_largest_force():
    """|F|² on floats is bit for bit the BLAS dot product it replaced."""
    names = ("l_sole", "r_sole", "l_hand")
    cfg = MetricsConfig(support_bodies=("l_sole", "r_sole"))
    tracker = MetricsTracker(cfg, names, 0.0, np.array([0.0, 0.0, 0.8]))
    rng = np.random.default_rng(0)
    # rows of one F-ordered (n_b, 3) array, like the simulator's ground truth
    stream = [np.array(rng.standard_normal((3, 3)).T * 300.0) for _ in range(200)]
    for k, rows in enumerate(stream):
        rows[2] = 0.0  # the hand never touches
        tracker.update(_gt(0.004 * k, dict(zip(names, rows, strict=True))))
    result = tracker.result()
    for b, name in enumerate(names):
        expected = max(float(rows[b] @ rows[b]) for rows in stream)
        assert result["peak_contact_force_N"][name] == math.sqrt(expected)
    assert result["fallen"] is False


def test_force_on_a_non_support_body_is_a_fall():
    names = ("l_sole", "l_hand")
    cfg = MetricsConfig(support_bodies=("l_sole",))
    tracker = MetricsTracker(cfg, names, 0.0, np.array([0.0, 0.0, 0.8]))
    small = cfg.contact_threshold / 2.0
    tracker.update(
        _gt(0.0, {"l_sole": np.array([0.0, 0.0, 400.0]), "l_hand": np.array([small, 0, 0])})
    )
    assert tracker.result()["fallen"] is False
    big = np.array([0.0, cfg.contact_threshold, 1.0])
    tracker.update(_gt(0.004, {"l_sole": np.zeros(3), "l_hand": big}))
    result = tracker.result()
    assert result["fallen"] is True and result["fall_time_s"] == 0.004
