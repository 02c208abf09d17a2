"""Tests of wbcomp.walking.dynamics_filter: zero-phase smoothing, LIPM split, given targets."""

import math

import numpy as np
import pytest

from wbcomp.walking.dynamics_filter import _zero_phase_lowpass


def _scipy_reference(x: np.ndarray, tau: float, dt: float) -> np.ndarray:
    signal = pytest.importorskip("scipy.signal")
    a = -math.expm1(-dt / tau)
    num, den = [a], [1.0, a - 1.0]
    y = signal.lfilter(num, den, x, axis=0, zi=((1.0 - a) * x[:1]))[0]
    z = signal.lfilter(num, den, y[::-1], axis=0, zi=((1.0 - a) * y[-1:]))[0]
    return np.asarray(z[::-1])


@pytest.mark.parametrize("tau", [0.004, 0.01, 0.1])
def test_zero_phase_lowpass_matches_scipy_lfilter_forward_backward(tau):
    rng = np.random.default_rng(3)
    x = np.cumsum(rng.normal(size=(700, 2)), axis=0) * 1e-3 + rng.normal(size=(700, 2)) * 1e-2
    got = _zero_phase_lowpass(x, tau, 0.004)
    ref = _scipy_reference(x, tau, 0.004)
    assert got.shape == x.shape
    np.testing.assert_allclose(got, ref, rtol=0.0, atol=1e-12)


def test_zero_phase_lowpass_keeps_constants_and_has_no_lag():
    x = np.full((50, 2), 0.3)
    np.testing.assert_allclose(_zero_phase_lowpass(x, 0.05, 0.004), x, atol=1e-15)
    t = np.arange(400) * 0.004
    x = np.stack([np.sin(2 * np.pi * 0.5 * t)] * 2, axis=1)
    y = _zero_phase_lowpass(x, 0.01, 0.004)
    # zero phase: the smoothed peak stays at the original peak's sample
    assert np.argmax(y[:300, 0]) == np.argmax(x[:300, 0])


def test_zero_phase_lowpass_off_returns_input():
    x = np.ones((5, 2))
    assert _zero_phase_lowpass(x, 0.0, 0.004) is x


def test_lipm_split_equals_the_row_recursions():
    from wbcomp.walking.dynamics_filter import _lipm_split

    rng = np.random.default_rng(5)
    dgamma = rng.normal(size=(300, 2)) * 1e-2
    decay = math.exp(-0.004 / 0.287)
    xi_ref = np.zeros_like(dgamma)
    for k in range(len(dgamma) - 2, -1, -1):
        xi_ref[k] = dgamma[k] + decay * (xi_ref[k + 1] - dgamma[k])
    c_ref = np.zeros_like(dgamma)
    for k in range(len(dgamma) - 1):
        c_ref[k + 1] = xi_ref[k] + decay * (c_ref[k] - xi_ref[k])
    xi, c = _lipm_split(dgamma, decay)
    np.testing.assert_array_equal(xi, xi_ref)
    np.testing.assert_array_equal(c, c_ref)


def test_given_sole_transforms_give_the_same_correction():
    from wbcomp.exceptions import ParameterError
    from wbcomp.ik import IKConfig
    from wbcomp.robot import load_robot
    from wbcomp.walking import WalkingConfig, generate_pattern, straight_walk
    from wbcomp.walking.dynamics_filter import multibody_correction

    robot = load_robot("bhr6p")
    wc = WalkingConfig()
    pattern = generate_pattern(straight_walk(2, 0.2, wc.step_width), wc)
    arms = {
        side: np.array([robot.q_stand[robot.joint_q_index(n)] for n in names])
        for side, names in robot.arm_joints.items()
    }
    args = (robot, pattern, robot.q_stand, IKConfig(), arms)
    built = multibody_correction(*args)
    soles = np.array([pattern.sole_transforms(k) for k in range(pattern.n_samples)])
    given = multibody_correction(*args, sole_transforms=soles)
    for name in ("com", "com_vel", "dcm", "zmp_error", "residual"):
        np.testing.assert_array_equal(getattr(given, name), getattr(built, name))
    with pytest.raises(ParameterError, match="sole_transforms"):
        multibody_correction(*args, sole_transforms=soles[1:])
