import numpy as np
import pytest

from wbcomp.exceptions import ParameterError
from wbcomp.walking import PostureConfig, PostureFeedback, distribute_torque


def test_pd_restores_the_torso():
    cfg = PostureConfig(kp_roll=100.0, kp_pitch=200.0, kd_roll=10.0, kd_pitch=20.0)
    post = PostureFeedback(cfg)
    out = post.update(np.array([0.01, 0.02]), np.array([0.1, -0.1]))
    np.testing.assert_allclose(out.delta_tau, [-(1.0 + 1.0), -(4.0 - 2.0)])
    assert not out.saturated and not out.fault
    # Forward pitch -> negative pitch torque (CoP forward, see the module docstring).
    assert post.update(np.array([0.0, 0.05]), np.zeros(2)).delta_tau[1] < 0


def test_torque_is_clamped():
    post = PostureFeedback(PostureConfig(torque_limit=5.0))
    out = post.update(np.array([1.0, -1.0]), np.zeros(2))
    np.testing.assert_allclose(out.delta_tau, [-5.0, 5.0])
    assert out.saturated


def test_non_finite_inputs_hold_the_last_valid_value():
    post = PostureFeedback()
    first = post.update(np.array([0.01, 0.02]), np.array([0.0, 0.1]))
    out = post.update(np.array([np.nan, 0.02]), np.array([0.0, 0.1]))
    assert out.fault
    np.testing.assert_allclose(out.delta_tau, first.delta_tau)
    np.testing.assert_array_equal(post.fault_count, [1, 0])
    post.reset()
    assert not post.fault
    with pytest.raises(ParameterError):
        post.update(np.zeros(3), np.zeros(3))


def test_eq_19_splits_proportionally_and_sums():
    rng = np.random.default_rng(0)
    tau = rng.normal(size=(50, 2)) * 10.0
    fl = rng.uniform(0.0, 500.0, size=50)
    fr = rng.uniform(0.0, 500.0, size=50)
    left, right = distribute_torque(tau, fl, fr)
    np.testing.assert_allclose(left + right, tau, atol=1e-12)
    big = fl + fr >= 10.0
    np.testing.assert_allclose(left[big], (fl / (fl + fr))[big, None] * tau[big])
    np.testing.assert_allclose(right[big], (fr / (fl + fr))[big, None] * tau[big])


def test_eq_19_is_robust_to_unloaded_or_bad_forces():
    tau = np.array([2.0, -4.0])
    left, right = distribute_torque(tau, -30.0, 300.0)  # a foot cannot pull
    np.testing.assert_allclose(left, 0.0)
    np.testing.assert_allclose(right, tau)
    left, right = distribute_torque(tau, 0.5, -0.2)  # lifted robot: even split
    np.testing.assert_allclose(left, tau / 2)
    np.testing.assert_allclose(right, tau / 2)
    left, right = distribute_torque(tau, np.nan, 100.0)
    np.testing.assert_allclose(right, tau)
    assert np.isfinite(left).all()
    with pytest.raises(ParameterError):
        distribute_torque(tau, 1.0, 1.0, min_total_force=0.0)


def test_left_share_is_the_law_of_distribute_torque():
    from wbcomp.walking.posture import left_share

    rng = np.random.default_rng(3)
    cases = [(300.0, 200.0), (0.0, 0.0), (-5.0, 400.0), (np.nan, 100.0), (np.inf, 1.0), (4.0, 5.0)]
    cases += [tuple(rng.uniform(-50.0, 600.0, 2)) for _ in range(200)]
    tau = np.array([3.0, -7.5])
    for fl, fr in cases:
        s = left_share(float(fl), float(fr), 10.0)
        left, right = distribute_torque(tau, np.array(fl), np.array(fr))  # the array path
        assert 0.0 <= s <= 1.0
        np.testing.assert_allclose(left, s * tau, rtol=1e-15, atol=0.0)
        np.testing.assert_array_equal(left + right, tau)
