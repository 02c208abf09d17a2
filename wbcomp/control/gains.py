"""Feedback gains κ of the compliance controller (paper Sec. II-B, Eqs. (10)-(14)).

Two designs, python-control style, both returning a :class:`Gains`:

- :func:`lqr_gains`: the LQR of Eqs. (12)-(14) on the model of Eq. (7);
- :func:`place_gains`: pole placement, the alternative the paper mentions.

Structure worth knowing: the pair ``(A, B)`` of Eq. (7) is stabilizable but *not*
controllable. The residual of the constitutive relation, ``z = (k1+k2)/b f + ḟ +
k1 k2/b p + k2 ṗ``, obeys ``ż = -(k1+k2)/b z`` whatever ``p̈`` does, so
``-(k1+k2)/b`` (:attr:`ViscoelasticModel.relaxation_rate`) is a closed-loop pole of
every gain. Only the three other poles can be chosen.

Provenance of the inputs: the design (Eqs. (7), (12)-(14)) and the weights of Table I
(``Q = diag(1, 1, 4, 1)``, R per axis) are the paper's; the paper prints no design model
``(k1, k2, b)``. The models the presets design on are the public BHR code base's torque
model, wbcomp's estimate for the ankle z axis, or models identified on a plant
(``wbcomp identify``); see :mod:`wbcomp.control.config`.
"""

from __future__ import annotations

import warnings
from typing import Any, NamedTuple

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from ..exceptions import ControlError, ParameterError
from .viscoelastic import ViscoelasticModel

#: Relative tolerance of the rank tests (PBH) on row-equilibrated matrices.
_RANK_RTOL = 1e-10
#: Newton refinement steps of the Riccati solution (each is one 4x4 Lyapunov solve).
_NEWTON_STEPS = 6


class Gains(NamedTuple):
    """Gains of the state feedback ``Δu = -κ Δx`` (Eq. (11)).

    Attributes:
        kappa: ``[κ1, κ2, κ3, κ4]``, shape (4,). Units for a linear axis:
            [m/(N·s²)], [m/N/s], [1/s²], [1/s] (angular: rad and N·m in place of m, N).
        poles: Closed-loop poles, eigenvalues of ``A - B κ`` [1/s], shape (4,) complex,
            sorted by decreasing real part (the slowest first).
        P: Stabilizing solution of the Riccati equation (14), shape (4, 4), or ``None``
            for pole placement.
    """

    kappa: NDArray[np.float64]
    poles: NDArray[np.complex128]
    P: NDArray[np.float64] | None

    @property
    def steady_state_compliance(self) -> float:
        """``-κ1/κ3``: static ``Δp`` per unit force error [m/N] or [rad/(N·m)] (Eq. (17))."""
        return float(-self.kappa[0] / self.kappa[2])


def _full_rank(M: NDArray[np.float64 | np.complex128], n: int) -> bool:
    """Whether ``M`` has rank ``n``, after scaling each row to unit max-norm."""
    scale = np.max(np.abs(M), axis=1, keepdims=True)
    scale[scale == 0.0] = 1.0
    s = np.linalg.svd(M / scale, compute_uv=False)
    return bool(s.size >= n and s[n - 1] > _RANK_RTOL * s[0])


def _sorted_poles(poles: NDArray[np.complex128]) -> NDArray[np.complex128]:
    poles = np.asarray(poles, dtype=complex)
    return poles[np.lexsort((poles.imag, -poles.real))]


def is_stabilizable(A: ArrayLike, B: ArrayLike) -> bool:
    """PBH test: ``rank [A - λI, B] = n`` for every eigenvalue ``λ`` of ``A`` with Re λ ≥ 0.

    Args:
        A: State matrix (n, n).
        B: Input matrix (n, m).

    Returns:
        True if every unstable or marginal mode of ``A`` is controllable.
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    n = A.shape[0]
    tol = _RANK_RTOL * max(1.0, float(np.max(np.abs(A))))
    for lam in np.linalg.eigvals(A):
        if lam.real >= -tol and not _full_rank(np.hstack([A - lam * np.eye(n), B]), n):
            return False
    return True


def _imaginary_axis_unobservable(A: NDArray[np.float64], Q: NDArray[np.float64]) -> list[complex]:
    """Eigenvalues of ``A`` on the imaginary axis that ``Q`` does not observe (PBH)."""
    n = A.shape[0]
    tol = _RANK_RTOL * max(1.0, float(np.max(np.abs(A))))
    bad = []
    for lam in np.linalg.eigvals(A):
        if abs(lam.real) <= tol and not _full_rank(np.vstack([A - lam * np.eye(n), Q]), n):
            bad.append(complex(lam))
    return bad


def _weight_q(Q: ArrayLike, n: int) -> NDArray[np.float64]:
    try:
        Qm = np.array(Q, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError("Q", Q, "must be a real (4,) diagonal or (4, 4) matrix") from exc
    if Qm.shape == (n,):
        Qm = np.diag(Qm)
    if Qm.shape != (n, n):
        raise ParameterError("Q", Q, f"must have shape ({n},) (diagonal) or ({n}, {n})")
    if not np.all(np.isfinite(Qm)):
        raise ParameterError("Q", Q, "must be finite")
    scale = max(1.0, float(np.max(np.abs(Qm))))
    if np.max(np.abs(Qm - Qm.T)) > 1e-12 * scale:
        raise ParameterError("Q", Q, "must be symmetric")
    Qm = 0.5 * (Qm + Qm.T)
    if np.min(np.linalg.eigvalsh(Qm)) < -1e-12 * scale:
        raise ParameterError("Q", Q, "must be positive semi-definite")
    return Qm


def _weight_r(R: ArrayLike) -> float:
    try:
        Rm = np.array(R, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError("R", R, "must be a real number > 0") from exc
    if Rm.size != 1 or Rm.ndim > 2:
        raise ParameterError("R", R, "must be a scalar or a (1, 1) matrix (single input p̈)")
    r = float(Rm.reshape(()))
    if not np.isfinite(r) or r <= 0.0:
        raise ParameterError("R", R, "must be finite and > 0")
    return r


def _care_terms(A: Any, B: Any, Q: Any, r: Any, P: Any) -> tuple[Any, Any, Any, Any]:
    """The four terms of Eq. (14) (float64 or longdouble arrays)."""
    PB = P @ B
    return A.T @ P, P @ A, -(PB @ PB.T) / r, Q


def riccati_residual(A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: float, P: ArrayLike) -> float:
    """Relative residual of the Riccati equation (14).

    ``‖AᵀP + PA - PBR⁻¹BᵀP + Q‖_F / (‖AᵀP‖_F + ‖PA‖_F + ‖PBR⁻¹BᵀP‖_F + ‖Q‖_F)``.

    Args:
        A: State matrix (n, n).
        B: Input matrix (n, 1).
        Q: State weight (n, n).
        R: Input weight (> 0).
        P: Candidate solution (n, n).

    Returns:
        The relative residual (0 for an exact solution).
    """
    A, B, Q, P = (np.asarray(m, dtype=float) for m in (A, B, Q, P))
    terms = _care_terms(A, B.reshape(A.shape[0], -1), Q, float(R), P)
    den = sum(float(np.linalg.norm(t)) for t in terms)
    return float(np.linalg.norm(sum(terms))) / den if den > 0.0 else 0.0


def _solve_care(
    A: NDArray[np.float64], B: NDArray[np.float64], Q: NDArray[np.float64], r: float
) -> NDArray[np.float64]:
    """Stabilizing solution of Eq. (14), accurate for badly scaled models.

    The parameters of Eq. (7) span many orders of magnitude (``k1 k2 / b`` next to 1),
    so a plain Schur solve can leave a relative residual of 1e-6. Hence: (i) diagonal
    balancing of ``[A B]`` (a similarity on the state and a scaling of the input, both
    exact), (ii) ``scipy.linalg.solve_continuous_are`` in the balanced coordinates,
    (iii) Newton-Kleinman refinement in correction form, ``A_clᵀ ΔP + ΔP A_cl =
    -Res(P)``, with the residual evaluated in extended precision (``np.longdouble``,
    80-bit on x86-64) and the best iterate kept; (iv) the same from the unbalanced
    Schur solution, keeping the smaller relative residual.
    """
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = A
    M[:n, n:] = B
    _, (scale, _) = scipy.linalg.matrix_balance(M, permute=False, separate=True)
    s, beta = scale[:n], float(scale[n])
    At = A * s[None, :] / s[:, None]
    Bt = B * beta / s[:, None]
    Qt = Q * s[:, None] * s[None, :]
    rt = r * beta * beta
    candidates: list[tuple[float, NDArray[np.float64]]] = []
    for scale_, (Ax, Bx, Qx, rx) in ((s, (At, Bt, Qt, rt)), (np.ones(n), (A, B, Q, r))):
        try:
            P0 = scipy.linalg.solve_continuous_are(Ax, Bx, Qx, np.array([[rx]]))
        except (np.linalg.LinAlgError, ValueError) as exc:
            if not candidates and scale_ is not s:
                raise ControlError(
                    f"the Riccati equation (14) has no stabilizing solution: {exc}"
                ) from exc
            continue
        PL = _newton_refine(Ax, Bx, Qx, rx, P0)
        sL = scale_.astype(np.longdouble)
        Px = (PL / sL[:, None] / sL[None, :]).astype(float)
        if np.all(np.isfinite(Px)):
            Px = 0.5 * (Px + Px.T)
            candidates.append((riccati_residual(A, B, Q, r, Px), Px))
    if not candidates:
        raise ControlError("the Riccati equation (14) returned no finite solution")
    # Balancing helps badly scaled models but can hurt when a mode sits next to the
    # imaginary axis (b ≫ k1 + k2): keep the solution with the smaller relative residual
    # in the original coordinates, the quantity the caller relies on.
    P: NDArray[np.float64] = min(candidates, key=lambda c: c[0])[1]
    return P


def _newton_refine(At: Any, Bt: Any, Qt: Any, rt: float, Pt: Any) -> Any:
    """Newton-Kleinman refinement of a CARE solution, residual in extended precision."""
    ld = np.longdouble
    AtL, BtL, QtL, rtL = At.astype(ld), Bt.astype(ld), Qt.astype(ld), ld(rt)
    PL = Pt.astype(ld)
    res: Any = sum(_care_terms(AtL, BtL, QtL, rtL, PL))
    best, best_norm = PL, float(np.max(np.abs(res)))
    for _ in range(_NEWTON_STEPS):
        if best_norm == 0.0:
            break
        P64 = PL.astype(float)
        A_cl = At - Bt @ (Bt.T @ P64) / rt
        with warnings.catch_warnings():
            # trsyl may perturb a near-singular Lyapunov operator; the residual check
            # below decides whether the step is kept.
            warnings.simplefilter("ignore", RuntimeWarning)
            dP = scipy.linalg.solve_continuous_lyapunov(A_cl.T, -res.astype(float))
        PL = PL + dP.astype(ld)
        PL = (PL + PL.T) / 2
        res = sum(_care_terms(AtL, BtL, QtL, rtL, PL))
        norm = float(np.max(np.abs(res)))
        if not norm < best_norm:
            break
        best, best_norm = PL, norm
    return best


def lqr_gains(model: ViscoelasticModel, Q: ArrayLike, R: ArrayLike) -> Gains:
    """LQR gains of the compliance controller, Eqs. (12)-(14).

    Minimises ``J = ∫ Δxᵀ Q Δx + R Δu² dt`` (Eq. (12)) for the model of Eq. (7); the
    gain is ``κ = R⁻¹ Bᵀ P`` with ``P`` the stabilizing solution of Eq. (14).

    Args:
        model: The viscoelastic model the gains are designed for.
        Q: State weight, symmetric positive semi-definite: a (4,) diagonal
            ``[w_Δf, w_Δḟ, w_Δp, w_Δṗ]`` or a (4, 4) matrix, in the units of
            ``x = [f, ḟ, p, ṗ]``.
        R: Input weight on ``Δp̈`` (scalar > 0).

    Returns:
        :class:`Gains` with ``kappa``, the closed-loop ``poles`` and ``P``.

    Raises:
        ParameterError: Bad weights (shape, non-finite, asymmetric, indefinite,
            ``R <= 0``), or a ``Q`` that leaves a marginal mode of ``A`` unobservable
            (then no stabilizing solution exists).
        ControlError: ``(A, B)`` not stabilizable, or the solver failed.
    """
    if not isinstance(model, ViscoelasticModel):
        raise ParameterError("model", model, "must be a ViscoelasticModel")
    A, B = model.state_space()
    Qm = _weight_q(Q, A.shape[0])
    r = _weight_r(R)
    if not is_stabilizable(A, B):
        raise ControlError("(A, B) of Eq. (7) is not stabilizable (PBH test)")
    bad = _imaginary_axis_unobservable(A, Qm)
    if bad:
        raise ParameterError(
            "Q", Q, f"leaves the marginal mode(s) {bad} of A unobservable: no stabilizing LQR"
        )
    P = _solve_care(A, B, Qm, r)
    kappa = (B.T @ P).ravel() / r
    poles = np.linalg.eigvals(A - B @ kappa[None, :])
    if np.max(poles.real) >= 0.0:
        raise ControlError(f"LQR closed loop is not stable (poles {poles})")
    return Gains(kappa=kappa, poles=_sorted_poles(poles), P=P)


def place_gains(model: ViscoelasticModel, poles: ArrayLike, kappa2: float = 0.0) -> Gains:
    """Gains placing the closed-loop poles of ``A - Bκ`` (Eq. (7)) by ``scipy.signal.place_poles``.

    ``-(k1+k2)/b`` is a pole of every closed loop (see the module docstring), so give
    either the three free poles or four poles of which one is ``-(k1+k2)/b``. The three
    free poles leave a one-parameter family of gains; it is parametrised by ``kappa2``
    (the gain on ``ḟ``): with ``x2 = z - a f - c p - k2 ṗ`` (``a = (k1+k2)/b``,
    ``c = k1 k2/b``) the loop on ``(f, p, ṗ)`` sees the effective gain
    ``[κ1 - a κ2, κ3 - c κ2, κ4 - k2 κ2]``, which is placed.

    Args:
        model: The viscoelastic model.
        poles: Three (or four, see above) distinct poles [1/s], closed under complex
            conjugation, each with a negative real part.
        kappa2: Gain on the force-rate error ``Δḟ`` [m/N/s] or [rad/(N·m)/s].

    Returns:
        :class:`Gains` with ``P = None``.

    Raises:
        ParameterError: Bad poles (count, non-finite, unstable, not conjugate-closed,
            repeated, or four poles none of which is the fixed one).
    """
    if not isinstance(model, ViscoelasticModel):
        raise ParameterError("model", model, "must be a ViscoelasticModel")
    try:
        req = np.array(poles, dtype=complex).ravel()
        k2_gain = float(kappa2)
    except (TypeError, ValueError) as exc:
        raise ParameterError("poles", poles, "must be complex numbers") from exc
    if not np.isfinite(k2_gain):
        raise ParameterError("kappa2", kappa2, "must be finite")
    if not np.all(np.isfinite(req)):
        raise ParameterError("poles", poles, "must be finite")
    if np.any(req.real >= 0.0):
        raise ParameterError("poles", poles, "must all have a negative real part")
    a = model.relaxation_rate
    if req.size == 4:
        i = int(np.argmin(np.abs(req + a)))
        if abs(req[i] + a) > 1e-6 * a:
            raise ParameterError(
                "poles", poles, f"four poles must include the fixed pole -(k1+k2)/b = {-a:.6g}"
            )
        req = np.delete(req, i)
    if req.size != 3:
        raise ParameterError("poles", poles, "give 3 poles (or 4 including -(k1+k2)/b)")
    if not np.allclose(np.sort_complex(req), np.sort_complex(req.conj()), rtol=1e-12, atol=0):
        raise ParameterError("poles", poles, "must be closed under complex conjugation")

    k1, k2 = model.k1, model.k2
    c = k1 * k2 / model.b
    A_sub = np.array([[-a, -c, -k2], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])  # (f, p, ṗ)
    B_sub = np.array([[0.0], [0.0], [1.0]])
    import scipy.signal  # here, not at the top: importing scipy.signal takes ~0.5 s

    try:
        result = scipy.signal.place_poles(A_sub, B_sub, req)
    except ValueError as exc:
        raise ParameterError("poles", poles, str(exc)) from exc
    k_eff = np.asarray(result.gain_matrix, dtype=float).ravel()
    kappa = np.array(
        [k_eff[0] + a * k2_gain, k2_gain, k_eff[1] + c * k2_gain, k_eff[2] + k2 * k2_gain]
    )
    A, B = model.state_space()
    achieved = np.linalg.eigvals(A - B @ kappa[None, :])
    return Gains(kappa=kappa, poles=_sorted_poles(achieved), P=None)
