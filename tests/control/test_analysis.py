"""Admittance, closed-loop responses, settling times and the sampled-loop margin."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal

from tests.control.test_compliance_controller import _position_controlled_loop
from wbcomp.control.analysis import (
    admittance,
    admittance_response,
    admittance_settling_time,
    admittance_state_space,
    closed_loop,
    closed_loop_settling_time,
    discrete_loop_matrix,
    discrete_loop_spectral_radius,
    max_stable_stiffness_scale,
    settling_time,
    step_response,
)
from wbcomp.control.compliance import ComplianceController
from wbcomp.control.config import PRESETS
from wbcomp.control.viscoelastic import ViscoelasticModel
from wbcomp.exceptions import ParameterError

AXIS = PRESETS["arm_joint"]
GAINS = AXIS.gains()
K = GAINS.kappa


def test_admittance_is_eq17_in_laplace_form() -> None:
    omega = np.logspace(-2, 3, 40)
    s = 1j * omega
    expected = -(K[0] + K[1] * s) / (s**2 + K[3] * s + K[2])
    np.testing.assert_allclose(admittance_response(K, omega), expected, rtol=1e-12)
    A, B, C = admittance_state_space(K)
    num, den = scipy.signal.ss2tf(A, B, C, np.zeros((1, 1)))
    num_ref, den_ref = admittance(K)
    np.testing.assert_allclose(np.trim_zeros(num[0]), num_ref, rtol=1e-9)
    np.testing.assert_allclose(den, den_ref, rtol=1e-12)
    assert admittance_response(K, 0.0).real == pytest.approx(GAINS.steady_state_compliance)


def test_step_response_and_settling_time_of_a_first_order_system() -> None:
    tau = 0.3
    t, y = step_response([[-1.0 / tau]], [[1.0 / tau]], [[1.0]], t_end=5.0, n=50001)
    np.testing.assert_allclose(y, 1.0 - np.exp(-t / tau), atol=1e-12)
    assert settling_time(t, y) == pytest.approx(tau * np.log(50.0), rel=1e-6)
    assert settling_time(t, np.ones_like(t)) == 0.0


def test_admittance_step_settles_to_the_static_compliance() -> None:
    A, B, C = admittance_state_space(K)
    t, y = step_response(A, B, C, 20.0)
    assert y[-1] == pytest.approx(GAINS.steady_state_compliance, rel=1e-6)
    # the Δḟ term kicks Δp first (dynamic compliance above the static one)
    assert y.max() > 5 * GAINS.steady_state_compliance
    ts = admittance_settling_time(K)
    i = np.searchsorted(t, ts)
    assert np.all(np.abs(y[i + 1 :] - y[-1]) <= 0.02 * abs(y[-1]) + 1e-15)
    assert np.abs(y[i - 2] - y[-1]) > 0.02 * abs(y[-1])


@pytest.mark.slow
def test_closed_loop_step_includes_the_force_rate_impulse() -> None:
    model = AXIS.model()
    A_cl, B_w = closed_loop(model, K)
    _, B = model.state_space()
    C = np.array([[0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0]])
    t = np.linspace(0.0, 10.0, 5001)
    # reference: the ḟ^d impulse sets x(0+) = κ2 B, then the κ1 step drives the loop
    sys = scipy.signal.StateSpace(A_cl, B * K[0], C, np.zeros((2, 1)))
    _, y_ref, _ = scipy.signal.lsim(sys, np.ones_like(t), t, X0=K[1] * B[:, 0])
    for row in range(2):
        _, y = step_response(A_cl, B_w, C[row], 10.0, 5001)
        np.testing.assert_allclose(y, y_ref[:, row], atol=1e-9 * np.abs(y_ref[:, row]).max())
    kc = model.static_stiffness * GAINS.steady_state_compliance
    _, f = step_response(A_cl, B_w, C[1], 60.0)
    assert f[-1] == pytest.approx(kc / (1.0 + kc), rel=1e-6)
    assert closed_loop_settling_time(model, K) > admittance_settling_time(K)
    with pytest.raises(ParameterError):
        closed_loop_settling_time(model, K, output=1)
    with pytest.raises(ParameterError):
        admittance([1.0, 2.0])


def test_discrete_loop_matrix_reproduces_the_controller() -> None:
    env = ViscoelasticModel(3000.0, 1500.0, 300.0)
    ctrl = ComplianceController.from_axes([AXIS], dt=0.004)
    traj = _position_controlled_loop(ctrl, env, F=0.0, n=200, f0=40.0)
    M = discrete_loop_matrix(env, K, 0.004)
    z = np.array([40.0, 0.0, 0.0])
    for k in range(1, 201):
        z = M @ z
        f, p, v = traj[k]
        np.testing.assert_allclose(z, [f, v, p], rtol=1e-9, atol=1e-12)


@pytest.mark.slow
def test_stiff_environments_destabilise_the_sampled_loop() -> None:
    model, dt = AXIS.model(), 0.004
    s = max_stable_stiffness_scale(model, K, dt)
    assert 1.0 < s < 1e6

    def env(scale: float) -> ViscoelasticModel:
        return ViscoelasticModel(model.k1 * scale, model.k2 * scale, model.b * scale)

    assert discrete_loop_spectral_radius(env(0.9 * s), K, dt) < 1.0
    assert discrete_loop_spectral_radius(env(1.1 * s), K, dt) > 1.0
    assert max_stable_stiffness_scale(model, K, 0.001) > s  # faster sampling, more margin
    # simulated: a stable environment lets Δp settle; a too stiff one makes it chatter,
    # a limit cycle bounded only by the clamp on Δṗ (|ΔΔp| ≤ dp_dot_limit·T per period)
    tails = []
    for scale in (0.5 * s, 3.0 * s):
        ctrl = ComplianceController.from_axes([AXIS], dt=dt)
        traj = _position_controlled_loop(ctrl, env(scale), F=0.0, n=1500, f0=10.0)
        assert np.all(np.abs(traj[:, 1]) <= AXIS.dp_limit)
        assert np.all(np.abs(traj[:, 2]) <= AXIS.dp_dot_limit)
        tails.append(np.ptp(traj[-50:, 1]))
    assert tails[1] > 1e2 * tails[0]
    assert tails[1] > 0.5 * AXIS.dp_dot_limit * dt
