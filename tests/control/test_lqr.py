"""LQR gains (Eqs. (12)-(14)): exactness, residual, stability, validation."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from wbcomp.control.gains import Gains, is_stabilizable, lqr_gains, riccati_residual
from wbcomp.control.viscoelastic import ViscoelasticModel
from wbcomp.exceptions import ControlError, ParameterError

Q_TABLE_I = np.diag([1.0, 1.0, 4.0, 1.0])


def _hamiltonian_care(A: np.ndarray, B: np.ndarray, Q: np.ndarray, r: float) -> np.ndarray:
    """Independent CARE solution: stable invariant subspace of the Hamiltonian (eigenvectors)."""
    n = A.shape[0]
    H = np.block([[A, -B @ B.T / r], [-Q, -A.T]])
    w, V = np.linalg.eig(H)
    stable = V[:, w.real < 0]
    assert stable.shape[1] == n
    X, Y = stable[:n], stable[n:]
    P = np.real(Y @ np.linalg.inv(X))
    return 0.5 * (P + P.T)


def _lqr_cost(A: np.ndarray, B: np.ndarray, Q: np.ndarray, r: float, k: np.ndarray) -> np.ndarray:
    """Cost matrix X of the gain k: J = x0ᵀ X x0 (Lyapunov equation of Eq. (13))."""
    A_cl = A - B @ k[None, :]
    return scipy.linalg.solve_continuous_lyapunov(A_cl.T, -(Q + r * np.outer(k, k)))


def _relative_residual(A, B, Q, r, P):  # type: ignore[no-untyped-def]
    res = A.T @ P + P @ A - P @ B @ B.T @ P / r + Q
    scale = (
        np.linalg.norm(A.T @ P) + np.linalg.norm(P @ A)
        + np.linalg.norm(P @ B @ B.T @ P / r) + np.linalg.norm(Q)
    )  # fmt: skip
    return np.linalg.norm(res) / scale


def test_reference_case_is_the_exact_lqr_solution() -> None:
    """k1=1000, k2=500, b=100, Q=diag(1,1,4,1), R=50."""
    model = ViscoelasticModel(1000.0, 500.0, 100.0)
    r = 50.0
    g = lqr_gains(model, Q_TABLE_I, r)
    A, B = model.state_space()
    assert isinstance(g, Gains) and g.P is not None
    assert g.kappa.shape == (4,) and g.poles.shape == (4,) and g.poles.dtype == complex
    # optimality condition κ = R⁻¹ Bᵀ P
    np.testing.assert_allclose(g.kappa, (B.T @ g.P).ravel() / r, rtol=1e-14, atol=0)
    # Riccati equation (14), computed here independently of the library
    assert _relative_residual(A, B, Q_TABLE_I, r, g.P) <= 1e-12
    # P symmetric positive definite (Q > 0)
    np.testing.assert_allclose(g.P, g.P.T, rtol=0, atol=1e-12 * np.abs(g.P).max())
    assert np.linalg.eigvalsh(g.P).min() > 0
    # independent solver: Hamiltonian eigen-decomposition
    P_ham = _hamiltonian_care(A, B, Q_TABLE_I, r)
    k_ham = (B.T @ P_ham).ravel() / r
    np.testing.assert_allclose(g.kappa, k_ham, rtol=1e-7)
    # the LQR gain minimises the cost: any perturbation costs more (X_pert - X_opt ⪰ 0)
    X_opt = _lqr_cost(A, B, Q_TABLE_I, r, g.kappa)
    np.testing.assert_allclose(X_opt, g.P, rtol=1e-8, atol=1e-10 * np.abs(g.P).max())
    rng = np.random.default_rng(3)
    for _ in range(20):
        k = g.kappa * (1.0 + 0.05 * rng.normal(size=4))
        if np.max(np.linalg.eigvals(A - B @ k[None, :]).real) >= 0:
            continue
        gap = np.linalg.eigvalsh(_lqr_cost(A, B, Q_TABLE_I, r, k) - X_opt)
        assert gap.min() >= -1e-9 * np.abs(X_opt).max()
        assert gap.max() > 0
    # closed-loop poles are those of A - Bκ, one of them the fixed -(k1+k2)/b
    np.testing.assert_allclose(
        np.sort_complex(g.poles), np.sort_complex(np.linalg.eigvals(A - B @ g.kappa[None, :]))
    )
    assert np.min(np.abs(g.poles + model.relaxation_rate)) < 1e-9 * model.relaxation_rate


def test_sign_convention_is_compliant() -> None:
    """κ1 < 0 < κ3: a force excess f - f^d > 0 gives Δp > 0 (the end point yields)."""
    g = lqr_gains(ViscoelasticModel(1000.0, 500.0, 100.0), Q_TABLE_I, 50.0)
    assert g.kappa[0] < 0 < g.kappa[2]
    assert g.steady_state_compliance == pytest.approx(-g.kappa[0] / g.kappa[2])
    assert g.steady_state_compliance > 0


def _random_cases(n: int, seed: int):  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(seed)
    for _ in range(n):
        k1, k2, b = 10 ** rng.uniform(1, 5, 3)
        yield ViscoelasticModel(k1, k2, b), 10 ** rng.uniform(-2, 2, 4), 10 ** rng.uniform(-2, 3)


@pytest.mark.parametrize("case", list(_random_cases(40, seed=7)))
def test_riccati_residual_is_tiny(case) -> None:  # type: ignore[no-untyped-def]
    model, q, r = case
    g = lqr_gains(model, q, r)
    A, B = model.state_space()
    Q = np.diag(q)
    assert _relative_residual(A, B, Q, r, g.P) <= 1e-9
    assert riccati_residual(A, B, Q, r, g.P) <= 1e-9
    np.testing.assert_allclose(g.kappa, (B.T @ g.P).ravel() / r, rtol=1e-13)


def test_refinement_beats_plain_scipy_on_a_badly_scaled_model() -> None:
    model = ViscoelasticModel(21.0, 12488.6, 658930.0)
    q, r = np.array([14.07, 195.6, 0.012, 53.9]), 0.00287
    A, B = model.state_space()
    P_plain = scipy.linalg.solve_continuous_are(A, B, np.diag(q), np.array([[r]]))
    g = lqr_gains(model, q, r)
    ours = riccati_residual(A, B, np.diag(q), r, g.P)
    # closed-loop poles span 11 decades here: float64 rounding of P alone costs ~1e-9
    assert ours <= 1e-8
    assert ours < 1e-4 * riccati_residual(A, B, np.diag(q), r, P_plain)


log_uniform = st.floats(min_value=0.0, max_value=6.0).map(lambda e: 10.0**e)
weights = st.floats(min_value=-3.0, max_value=3.0).map(lambda e: 10.0**e)


@settings(max_examples=150, deadline=None)
@given(log_uniform, log_uniform, log_uniform, st.lists(weights, min_size=4, max_size=4), weights)
@pytest.mark.slow
def test_closed_loop_is_hurwitz_for_any_valid_design(k1, k2, b, q, r) -> None:  # type: ignore[no-untyped-def]
    model = ViscoelasticModel(k1, k2, b)
    g = lqr_gains(model, q, r)
    A, B = model.state_space()
    assert np.max(np.linalg.eigvals(A - B @ g.kappa[None, :]).real) < 0
    assert np.max(g.poles.real) < 0
    # Δp returns to 0 in free space (the controller alone is stable): κ3, κ4 > 0
    assert g.kappa[2] > 0 and g.kappa[3] > 0
    # and it is compliant: a force excess makes the end point yield (-κ1/κ3 > 0)
    assert g.kappa[0] < 0
    assert riccati_residual(A, B, np.diag(q), r, g.P) <= 1e-6


def test_full_q_matrix_equals_diagonal_form() -> None:
    model = ViscoelasticModel(1000.0, 500.0, 100.0)
    a = lqr_gains(model, [1.0, 1.0, 4.0, 1.0], 20.0)
    b = lqr_gains(model, Q_TABLE_I, np.array([[20.0]]))
    np.testing.assert_allclose(a.kappa, b.kappa, rtol=1e-14)


def test_positive_semidefinite_q_is_accepted_when_detectable() -> None:
    model = ViscoelasticModel(1000.0, 500.0, 100.0)
    g = lqr_gains(model, [1.0, 0.0, 0.0, 0.0], 10.0)  # p observed through f = -k p
    assert np.max(g.poles.real) < 0


@pytest.mark.parametrize(
    "Q, what",
    [
        (np.eye(3), "shape"),
        ([1.0, 1.0, 4.0], "shape"),
        ([1.0, np.nan, 4.0, 1.0], "finite"),
        (np.array([[1, 1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]]), "symmetric"),
        ([1.0, -1.0, 4.0, 1.0], "semi-definite"),
        ([0.0, 0.0, 0.0, 0.0], "unobservable"),
        ([0.0, 1.0, 0.0, 1.0], "unobservable"),
        ("abc", "real"),
    ],
)
def test_bad_state_weight(Q, what: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError) as info:
        lqr_gains(ViscoelasticModel(1000.0, 500.0, 100.0), Q, 1.0)
    assert info.value.name == "Q"
    assert what in str(info.value)


@pytest.mark.parametrize("R", [0.0, -1.0, np.nan, np.inf, [1.0, 2.0], "x"])
def test_bad_input_weight(R) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ParameterError) as info:
        lqr_gains(ViscoelasticModel(1000.0, 500.0, 100.0), Q_TABLE_I, R)
    assert info.value.name == "R"


def test_model_type_is_checked() -> None:
    with pytest.raises(ParameterError):
        lqr_gains((1000.0, 500.0, 100.0), Q_TABLE_I, 1.0)  # type: ignore[arg-type]


def test_stabilizability_pbh() -> None:
    A, B = ViscoelasticModel(1000.0, 500.0, 100.0).state_space()
    assert is_stabilizable(A, B)
    # Eq. (7) is stabilizable but not controllable: rank of [B, AB, A²B, A³B] is 3
    ctrb = np.hstack([np.linalg.matrix_power(A, i) @ B for i in range(4)])
    assert np.linalg.matrix_rank(ctrb / np.abs(ctrb).max(axis=0)) == 3
    # an unstable mode the input cannot reach
    assert not is_stabilizable(np.diag([1.0, -1.0]), np.array([[0.0], [1.0]]))
    assert is_stabilizable(np.diag([-1.0, 1.0]), np.array([[0.0], [1.0]]))


def test_unstabilizable_pair_raises_control_error(monkeypatch: pytest.MonkeyPatch) -> None:
    model = ViscoelasticModel(1000.0, 500.0, 100.0)
    A_bad = np.diag([1.0, -1.0, -2.0, -3.0])
    B_bad = np.array([[0.0], [1.0], [1.0], [1.0]])
    monkeypatch.setattr(ViscoelasticModel, "state_space", lambda self: (A_bad, B_bad))
    with pytest.raises(ControlError, match="stabilizable"):
        lqr_gains(model, Q_TABLE_I, 1.0)


def test_mode_next_to_the_imaginary_axis_is_solved_accurately() -> None:
    # b ≫ k1 + k2: the fixed pole -(k1 + k2)/b = -2e-6 1/s; balancing alone left a 6 % residual
    model = ViscoelasticModel(1.0, 1.0, 1e6)
    g = lqr_gains(model, [1.0, 1.0, 1.0, 1.0], 1.0)
    A, B = model.state_space()
    assert riccati_residual(A, B, np.eye(4), 1.0, g.P) <= 1e-6
    assert np.max(g.poles.real) < 0
