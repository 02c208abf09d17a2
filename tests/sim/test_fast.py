"""The cheap numpy spellings of wbcomp.sim._fast give bit-identical results."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from wbcomp.sim import ContactSimulator, SimConfig
from wbcomp.sim._fast import all_true, any_true, count_nonzero, scalar

SPECIAL = np.array([0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300, 1e308, -1e308, np.inf, -np.inf, np.nan])


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    """Equal bit for bit (NaN equal to NaN, -0.0 different from 0.0)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("x", [0.0, -0.0, 1e-300, 0.004, -9.81, 2.5e4, np.inf, np.nan])
def test_zero_d_scalar_ops_equal_python_float_ops(x):
    rng = np.random.default_rng(0)
    arr = np.concatenate((rng.standard_normal(200) * 10.0 ** rng.integers(-5, 6, 200), SPECIAL))
    s = scalar(x)
    with np.errstate(all="ignore"):
        for op in (np.add, np.subtract, np.multiply, np.divide, np.minimum, np.maximum):
            assert _same(op(arr, s), op(arr, x)), op
            assert _same(op(s, arr), op(x, arr)), op
        for op in (np.less, np.less_equal, np.greater, np.greater_equal, np.equal):
            assert _same(op(arr, s), op(arr, x)), op
        assert _same(np.where(arr > scalar(0.0), arr, s), np.where(arr > 0.0, arr, x))


def test_scalar_is_read_only():
    s = scalar(2.0)
    assert s.shape == () and s.dtype == np.float64
    with pytest.raises(ValueError):
        s[...] = 3.0


@pytest.mark.parametrize(
    "x",
    [
        np.array([], dtype=bool),
        np.array([False, False]),
        np.array([True, False, True]),
        np.array([True, True]),
        np.array([0.0, np.nan]),
        np.array([0.0, -0.0]),
        np.array([[1.0, 2.0], [3.0, 0.0]]),
    ],
)
def test_count_any_all_match_numpy(x):
    assert count_nonzero(x) == np.count_nonzero(x)
    assert any_true(x) == bool(x.any())
    assert all_true(x) == bool(x.all())


def test_jacobians_without_second_placement_pass_give_the_same_run(bhr6p):
    """The Jacobian pass that reuses ccrba's placements changes nothing in a run."""
    fast = ContactSimulator(bhr6p)
    full = ContactSimulator(bhr6p)

    def always_full() -> None:  # the original two-pass call, every time
        pin.computeJointJacobians(full.model, full.data, full._q)

    full._joint_jacobians = always_full
    fast.reset()
    full.reset()
    rng = np.random.default_rng(3)
    q_cmd = np.asarray(bhr6p.q_stand[7:], dtype=float)
    for _ in range(25):
        q_cmd = q_cmd + rng.normal(0.0, 2e-3, q_cmd.shape)
        a, b = fast.step(q_cmd), full.step(q_cmd)
        assert _same(a.q_joints, b.q_joints)
        assert _same(a.ft["l_ft"].force, b.ft["l_ft"].force)
    assert _same(fast.q, full.q) and _same(fast.v, full.v)
    pa, fa, _ = fast.contact_state()
    pb, fb, _ = full.contact_state()
    assert _same(pa, pb) and _same(fa, fb)
    assert np.abs(fa).sum() > 0.0  # the robot stands on the ground: contacts did work


def test_placement_views_follow_pinocchio(bhr6p):
    """The stacks filled from views of data.oMf / data.oMi equal the SE3 placements."""
    sim = ContactSimulator(bhr6p, SimConfig(kernel="numpy"))  # (the numpy kernel's stacks)
    sim.reset()
    q_cmd = np.asarray(bhr6p.q_stand[7:], dtype=float) + 0.05
    for _ in range(3):
        sim.step(q_cmd)
    q = sim.q
    data = sim.model.createData()
    pin.framesForwardKinematics(sim.model, data, q)
    # the observation filled _jstack at q; refresh every body's block at q too
    sim._joint_jacobians()
    sim._refresh_bodies(range(len(sim.body_names)))
    for b in range(len(sim.body_names)):
        block = sim._stack[:, 4 * b : 4 * b + 4]
        expected = data.oMf[sim._body_fids[b]].homogeneous[:3]
        assert block.tobytes() == np.ascontiguousarray(expected).tobytes()
    for u, joint in enumerate(sim._role_joints):
        block = sim._jstack[:, 4 * u : 4 * u + 4]
        assert block.tobytes() == data.oMi[joint].homogeneous[:3].tobytes()
