"""Linear analysis of a compliance axis: admittance, closed loop, step response, settling.

Two views of one axis with gains κ:

- **Admittance** (the controller alone, Eq. (17) with the robot holding ``p* = p^d + Δp``):
  force error ``Δf`` → ``Δp``,
  ``C(s) = Δp(s)/Δf(s) = -(κ2 s + κ1) / (s² + κ4 s + κ3)``, DC gain ``-κ1/κ3``
  (``Δḟ = s Δf``, the true derivative).
- **Closed loop on the design model** (Eq. (10) with Eq. (11)): the viscoelastic model
  of Eq. (7) is the environment and ``f^d`` steps; ``ẋ = (A - Bκ) x + B (κ1 f^d + κ2 ḟ^d)``.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from ..exceptions import ParameterError
from .viscoelastic import ViscoelasticModel


def _kappa(kappa: ArrayLike) -> NDArray[np.float64]:
    k = np.asarray(kappa, dtype=float).ravel()
    if k.shape != (4,) or not np.all(np.isfinite(k)):
        raise ParameterError("kappa", kappa, "must be 4 finite gains")
    return k


def admittance(kappa: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Transfer function ``Δp/Δf`` of the controller alone (Eq. (17) in Laplace form).

    Args:
        kappa: Gains ``[κ1, κ2, κ3, κ4]``.

    Returns:
        ``(num, den)``, highest power first: ``num = [-κ2, -κ1]``, ``den = [1, κ4, κ3]``
        [m/N] or [rad/(N·m)].
    """
    k = _kappa(kappa)
    return np.array([-k[1], -k[0]]), np.array([1.0, k[3], k[2]])


def admittance_response(kappa: ArrayLike, omega: ArrayLike) -> NDArray[np.complex128]:
    """Complex admittance ``C(jω)`` [m/N] or [rad/(N·m)] at frequencies ``omega`` [rad/s]."""
    num, den = admittance(kappa)
    s = 1j * np.asarray(omega, dtype=float)
    return np.asarray(np.polyval(num, s) / np.polyval(den, s), dtype=np.complex128)


def admittance_state_space(
    kappa: ArrayLike,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """State-space ``(A, B, C)`` of the admittance, state ``[Δp, ξ]``, input ``Δf``, output ``Δp``.

    Uses ``Δp̈ = -κ1 Δf - κ2 Δḟ - κ3 Δp - κ4 Δṗ`` rewritten with ``ξ = Δṗ + κ2 Δf`` so
    that the input's derivative disappears: ``ξ̇ = -κ3 Δp - κ4 ξ + (κ4 κ2 - κ1) Δf``.
    """
    k1, k2, k3, k4 = _kappa(kappa)
    A = np.array([[0.0, 1.0], [-k3, -k4]])
    B = np.array([[-k2], [k4 * k2 - k1]])
    C = np.array([[1.0, 0.0]])
    return A, B, C


def closed_loop(
    model: ViscoelasticModel, kappa: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Closed loop of Eq. (10)-(11) on the design model, driven by a step of ``f^d``.

    ``ẋ = A_cl x + B_w w`` with ``x = [f, ḟ, p, ṗ]`` (offsets from the initial rest),
    ``A_cl = A - Bκ`` and, for a step ``w = f^d`` (``ḟ^d`` its impulse),
    ``B_w = κ1 B + κ2 A_cl B`` (the impulse of ``ḟ^d`` is folded into the state, which
    is exact because ``C B = 0`` for the outputs ``f`` and ``p``).

    Returns:
        ``(A_cl, B_w)``, shapes (4, 4) and (4, 1).
    """
    k = _kappa(kappa)
    A, B = model.state_space()
    A_cl = A - B @ k[None, :]
    return A_cl, k[0] * B + k[1] * (A_cl @ B)


def step_response(
    A: ArrayLike, B: ArrayLike, C: ArrayLike, t_end: float, n: int = 20001
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Unit-step response ``y = C x`` of ``ẋ = A x + B`` from ``x(0) = 0``, exact on a grid.

    Args:
        A: (n, n) state matrix.
        B: (n, 1) input matrix.
        C: (1, n) output row.
        t_end: Duration [s].
        n: Number of samples (uniform grid including 0 and ``t_end``).

    Returns:
        ``(t, y)``, each shape (n,).
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(A.shape[0], 1)
    C = np.asarray(C, dtype=float).reshape(1, A.shape[0])
    t = np.linspace(0.0, float(t_end), n)
    h = t[1] - t[0]
    m = A.shape[0]
    M = np.zeros((m + 1, m + 1))
    M[:m, :m] = A * h
    M[:m, m:] = B * h
    E = scipy.linalg.expm(M)
    Phi, Gam = E[:m, :m], E[:m, m]
    x = np.zeros((n, m))
    for i in range(1, n):
        x[i] = Phi @ x[i - 1] + Gam
    return t, x @ C[0]


def settling_time(t: ArrayLike, y: ArrayLike, tol: float = 0.02) -> float:
    """Time after which ``y`` stays within ``tol·|y_final|`` of its final value.

    ``y_final`` is the last sample (make ``t`` long enough); if it is 0 the band is
    ``tol·max|y|``. Linear interpolation between samples.

    Returns:
        Settling time [s] (0 if ``y`` never leaves the band).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    y_final = y[-1]
    band = tol * (abs(y_final) if y_final != 0.0 else float(np.max(np.abs(y))))
    err = np.abs(y - y_final) - band
    outside = np.flatnonzero(err > 0.0)
    if outside.size == 0:
        return 0.0
    i = int(outside[-1])
    if i + 1 >= t.size:
        return float(t[-1])
    # crossing between i (outside) and i + 1 (inside)
    frac = err[i] / (err[i] - err[i + 1])
    return float(t[i] + frac * (t[i + 1] - t[i]))


def response_horizon(poles: ArrayLike, factor: float = 25.0) -> float:
    """A simulation horizon [s] long enough for every mode to settle: ``factor / min|Re p|``."""
    p = np.asarray(poles, dtype=complex)
    return float(factor / np.min(np.abs(p.real)))


def admittance_settling_time(kappa: ArrayLike, tol: float = 0.02) -> float:
    """2 % settling time [s] of ``Δp`` after a step of the force error (controller alone)."""
    A, B, C = admittance_state_space(kappa)
    T = response_horizon(np.linalg.eigvals(A))
    t, y = step_response(A, B, C, T)
    return settling_time(t, y, tol)


def closed_loop_settling_time(
    model: ViscoelasticModel, kappa: ArrayLike, output: int = 2, tol: float = 0.02
) -> float:
    """2 % settling time [s] of state ``output`` (0: f, 2: Δp) after a step of ``f^d``."""
    if output not in (0, 2):
        raise ParameterError("output", output, "must be 0 (f) or 2 (p)")
    A_cl, B_w = closed_loop(model, kappa)
    C = np.zeros((1, 4))
    C[0, output] = 1.0
    T = response_horizon(np.linalg.eigvals(A_cl))
    t, y = step_response(A_cl, B_w, C, T)
    return settling_time(t, y, tol)


def discrete_loop_matrix(
    environment: ViscoelasticModel, kappa: ArrayLike, dt: float
) -> NDArray[np.float64]:
    """Transition matrix of the sampled loop: position-controlled robot + environment.

    The robot follows the commanded ``p* = p^d + Δp`` exactly: over each period its
    position moves linearly from ``Δp_k`` to ``Δp_{k+1} = Δp_k + T Δṗ_{k+1}`` (Eq. (16)),
    and the environment's force obeys Eq. (6), ``ḟ = -(k1+k2)/b f - k1 k2/b p - k2 ṗ``,
    integrated exactly. At each sample the controller reads the environment's ``f`` and
    exact ``ḟ`` (no filter) and applies Eq. (17) with constant ``f^d``. State
    ``z = [f, Δṗ, Δp]`` (offsets from an equilibrium), ``z_{k+1} = M z_k``.

    Args:
        environment: The model the robot actually touches (may differ from the design).
        kappa: Gains (designed on any model).
        dt: Control period T [s].

    Returns:
        ``M``, shape (3, 3).
    """
    k1, k2, k3, k4 = _kappa(kappa)
    a = environment.relaxation_rate
    c = environment.k1 * environment.k2 / environment.b
    ke = environment.k2
    E = scipy.linalg.expm(np.array([[-a, -c, -ke], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]) * dt)
    fdot = np.array([-a, -ke, -c])  # ḟ_k = fdot · z_k
    u = -k1 * np.array([1.0, 0.0, 0.0]) - k2 * fdot - np.array([0.0, k4, k3])
    v_next = np.array([0.0, 1.0, 0.0]) + dt * u
    p_next = np.array([0.0, 0.0, 1.0]) + dt * v_next
    f_next = E[0, 0] * np.array([1.0, 0.0, 0.0]) + E[0, 1] * np.array([0.0, 0.0, 1.0])
    f_next = f_next + E[0, 2] * v_next
    return np.vstack([f_next, v_next, p_next])


def discrete_loop_spectral_radius(
    environment: ViscoelasticModel, kappa: ArrayLike, dt: float
) -> float:
    """Spectral radius of :func:`discrete_loop_matrix` (< 1: the sampled loop is stable)."""
    return float(np.max(np.abs(np.linalg.eigvals(discrete_loop_matrix(environment, kappa, dt)))))


def max_stable_stiffness_scale(
    model: ViscoelasticModel, kappa: ArrayLike, dt: float, s_max: float = 1e6
) -> float:
    """Largest ``s`` for which the sampled loop on ``s·model`` (k1, k2, b all × s) is stable.

    The continuous loop of LQR gains stays stable on stiffer environments, but the
    sampled one (period ``dt``) does not: the loop gain grows with the environment's
    stiffness. Scans ``s`` on a log grid from 1, then bisects the first crossing.
    ``f`` and ``ḟ`` are exact (no filter lag), so this is an upper bound.

    Returns:
        The scale (``s_max`` if stable up to it, 0 if unstable on the design model).
    """

    def stable(s: float) -> bool:
        env = ViscoelasticModel(model.k1 * s, model.k2 * s, model.b * s)
        return discrete_loop_spectral_radius(env, kappa, dt) < 1.0

    if not stable(1.0):
        return 0.0
    grid = np.logspace(0.0, np.log10(s_max), 64)
    lo = 1.0
    for s in grid[1:]:
        if not stable(float(s)):
            hi = float(s)
            break
        lo = float(s)
    else:
        return float(s_max)
    for _ in range(40):
        mid = float(np.sqrt(lo * hi))
        lo, hi = (mid, hi) if stable(mid) else (lo, mid)
    return lo


def discrete_loop_matrix_filtered(
    environment: ViscoelasticModel, kappa: ArrayLike, dt: float, cutoff: float = np.inf
) -> NDArray[np.float64]:
    """Transition matrix of the sampled loop with ``ḟ`` estimated from the samples.

    As :func:`discrete_loop_matrix`, but the controller's ``ḟ`` is the forward difference
    of the sampled force, low-passed at ``cutoff`` [Hz] (the linear part of
    :class:`~wbcomp.control.filters.ForwardDifference`, limits not reached):
    ``y_k = y_{k-1} + α ((f_k - f_{k-1})/T - y_{k-1})``, ``α = 1 - e^{-2π·cutoff·T}``.
    State ``z_k = [f_k, Δṗ_k, Δp_k, f_{k-1}, y_{k-1}]``, ``z_{k+1} = M z_k``.

    Args:
        environment: The model the robot actually touches.
        kappa: Gains.
        dt: Control period T [s].
        cutoff: Low-pass cutoff [Hz] of the derivative (``inf``: the bare difference).

    Returns:
        ``M``, shape (5, 5).
    """
    k1, k2, k3, k4 = _kappa(kappa)
    a = environment.relaxation_rate
    c = environment.k1 * environment.k2 / environment.b
    ke = environment.k2
    E = scipy.linalg.expm(np.array([[-a, -c, -ke], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]) * dt)
    alpha = 1.0 if np.isinf(cutoff) else float(-np.expm1(-2.0 * np.pi * cutoff * dt))
    e = np.eye(5)
    y = (1.0 - alpha) * e[4] + alpha / dt * (e[0] - e[3])
    u = -k1 * e[0] - k2 * y - k4 * e[1] - k3 * e[2]
    v_next = e[1] + dt * u
    p_next = e[2] + dt * v_next
    f_next = E[0, 0] * e[0] + E[0, 1] * e[2] + E[0, 2] * v_next
    return np.vstack([f_next, v_next, p_next, e[0], y])
