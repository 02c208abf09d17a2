"""A denser sole contact grid: same statics, every point in the vectorised contact step."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from wbcomp.sim import ContactSimulator

G = 9.81


def with_sole_grid(robot, nx: int, ny: int):
    """A copy of ``robot`` whose soles carry an ``nx`` x ``ny`` grid spanning the same
    rectangle, the per-point stiffness and damping scaled to keep the sole totals."""
    bodies = []
    for body in robot.contact_bodies:
        if body.name in ("l_sole", "r_sole"):
            pts = body.points
            x = np.linspace(pts[:, 0].min(), pts[:, 0].max(), nx)
            y = np.linspace(pts[:, 1].min(), pts[:, 1].max(), ny)
            grid = np.array([(a, b, pts[0, 2]) for a in x for b in y])
            scale = pts.shape[0] / grid.shape[0]
            body = dataclasses.replace(
                body, points=grid, stiffness=body.stiffness * scale, damping=body.damping * scale
            )
        bodies.append(body)
    dense = copy.copy(robot)
    dense.contact_bodies = tuple(bodies)
    return dense


def stand(robot, n: int = 100):
    sim = ContactSimulator(robot)
    sim.reset(robot.q_stand)
    for _ in range(n):
        sim.step(robot.q_stand[7:])
    return sim


def test_dense_sole_grid_stands_like_the_default_one(bhr6p):
    n_sole = {b.name: b.points.shape[0] for b in bhr6p.contact_bodies}["l_sole"]
    dense = with_sole_grid(bhr6p, 9, 3)
    base, fine = stand(bhr6p), stand(dense)
    assert fine.contact.n_points == base.contact.n_points + 2 * (27 - n_sole)
    gt_b, gt_f = base.ground_truth(), fine.ground_truth()
    for gt in (gt_b, gt_f):
        fz = sum(f[2] for f in gt.contact_forces.values())
        assert fz == pytest.approx(bhr6p.mass * G, rel=5e-3)
    # every sole point carries load (the whole grid is in the contact step) ...
    _, forces, depth = fine.contact_state()
    sole = np.isin(
        fine.contact.body_index, [fine.body_names.index(s) for s in ("l_sole", "r_sole")]
    )
    assert np.all(depth[sole] > 0.0) and np.all(forces[sole, 2] > 0.0)
    # ... and the feet share the weight and press where they did with the coarse grid
    for side in ("l_sole", "r_sole"):
        np.testing.assert_allclose(
            gt_f.contact_forces[side], gt_b.contact_forces[side], rtol=0.05, atol=2.0
        )
        np.testing.assert_allclose(gt_f.contact_cops[side], gt_b.contact_cops[side], atol=5e-3)
