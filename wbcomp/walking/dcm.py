"""3-D DCM/VRP pattern generator, Eqs. (22)-(26) (Englsberger, Ott, Albu-Schäffer 2015).

With b = sqrt(z_c / g) the VRP γ, DCM ξ and CoM x_c satisfy

* Eq. (22) ẍ_c = (x_c - γ) / b²,
* Eq. (23) ξ̇ = (ξ - γ) / b,
* Eq. (24) ẋ_c = -(x_c - ξ) / b,

and with γ constant Eq. (23) integrates to Eq. (26), ξ(t) = γ + e^{t/b} (ξ(0) - γ).

**VRP placement.** In single support (SS) the VRP is constant at the stance sole centre raised by
the CoM height, γ_i^SS = p_i + [0, 0, z_c]: in 3-D the VRP is the point the CoM is "repelled"
from; the total force on the CoM is F = m (x_c - γ) / b² (Eq. (25)), which equals m g straight
up when x_c = γ. So at rest the CoM sits at γ, z_c above the contact, and the ZMP / eCMP on the
ground is γ - z_c e_z (see :mod:`wbcomp.walking.wrench`).

**DCM plan.** With the VRP waypoints γ_0 (between the initial feet), γ_1..γ_n (stance soles) and
γ_N (between the final feet, N = n + 1), the end-of-plan condition ξ_end,N = γ_N (the DCM comes
to rest on the last VRP) and Eq. (26) run backward give the initial DCM of every step,

    ξ_ini,N = γ_N,   ξ_ini,i = γ_i + e^{-T_step / b} (ξ_ini,i+1 - γ_i),   i = N-1 .. 1,

and the "virtual" SS trajectory of waypoint i, ξ_i(τ) = γ_i + e^{τ/b} (ξ_ini,i - γ_i), τ being
the time since the nominal switch t_i. Each DS phase of duration T_DS is placed around a switch
(``ds_split`` of it before, see :mod:`wbcomp.walking.schedule`); in it the DCM is the polynomial
(quintic or cubic Hermite) that matches position, velocity (and acceleration) of ξ_i at the DS
start and of ξ_{i+1} at the DS end, so DCM, DCM velocity and, by Eq. (23), the VRP
γ = ξ - b ξ̇ are continuous at every phase change (quintic: the VRP rate too). The initial
shift is a DS polynomial from the DCM at rest at γ_0 to the start of SS_1; the final DS ends at
ξ = γ_N with zero velocity, after which ξ = γ = γ_N and the CoM converges.

**CoM.** Eq. (24) is integrated in closed form, segment by segment, from the CoM at rest at the
initial DCM: with ξ(τ) = P(τ) + E e^{τ/b} on a segment (P a polynomial, E a constant vector)

    x_c(τ) = X(τ) + (E / 2) e^{τ/b} + H e^{-τ/b},   X = Σ_j (-b)^j P^(j)  (i.e. (1 + b d/dτ) X = P),

with H set by continuity of x_c. Everything returned (ξ̇, γ̇, ẋ_c, ẍ_c, x⃛_c) is the exact time
derivative of these closed forms, so Eqs. (22)-(24) hold to rounding error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ..exceptions import ParameterError
from .schedule import GaitSchedule, PhaseKind

_NC = 6  # polynomial coefficients per segment (quintic)


def _derivative_matrix() -> np.ndarray:
    """Matrix D with (c' ) = D c for the coefficient vector c of a degree-5 polynomial."""
    D = np.zeros((_NC, _NC))
    for j in range(1, _NC):
        D[j - 1, j] = j
    return D


def _hermite_inverse(degree: int) -> np.ndarray:
    """Inverse boundary matrix of the Hermite polynomial on s in [0, 1].

    Quintic: unknowns c0..c5 from [x(0), x'(0), x''(0), x(1), x'(1), x''(1)];
    cubic: c0..c3 from [x(0), x'(0), x(1), x'(1)].
    """
    j = np.arange(degree + 1, dtype=float)
    rows = [
        (j == 0).astype(float),
        (j == 1).astype(float),
    ]
    if degree == 5:
        rows.append(2.0 * (j == 2))
    rows += [np.ones(degree + 1), j]
    if degree == 5:
        rows.append(j * (j - 1))
    return np.linalg.inv(np.array(rows))


_D = _derivative_matrix()
_HERMITE = {5: _hermite_inverse(5), 3: _hermite_inverse(3)}


def hermite_coefficients(
    p0: np.ndarray,
    v0: np.ndarray,
    a0: np.ndarray,
    p1: np.ndarray,
    v1: np.ndarray,
    a1: np.ndarray,
    duration: np.ndarray,
    degree: int = 5,
) -> np.ndarray:
    """Coefficients (in local time τ, ascending powers) of Hermite polynomials, batched.

    Args:
        p0: Start positions, shape (k, d).
        v0: Start velocities, shape (k, d).
        a0: Start accelerations, shape (k, d) (ignored for ``degree=3``).
        p1: End positions, shape (k, d).
        v1: End velocities, shape (k, d).
        a1: End accelerations, shape (k, d) (ignored for ``degree=3``).
        duration: Durations, shape (k,) [s], > 0.
        degree: 5 (quintic: position, velocity, acceleration at both ends) or 3 (cubic).

    Returns:
        Coefficients c with x(τ) = Σ_j c[:, j] τ^j, shape (k, 6, d) (zero-padded for cubics).
    """
    if degree not in _HERMITE:
        raise ParameterError("degree", degree, "must be 3 or 5")
    D = np.asarray(duration, dtype=float)
    if np.any(~np.isfinite(D)) or np.any(D <= 0):
        raise ParameterError("duration", duration, "must be finite and > 0 [s]")
    Dc = D[:, None]
    if degree == 5:
        rhs = np.stack([p0, v0 * Dc, a0 * Dc**2, p1, v1 * Dc, a1 * Dc**2], axis=1)
    else:
        rhs = np.stack([p0, v0 * Dc, p1, v1 * Dc], axis=1)
    cs = np.einsum("ij,kjd->kid", _HERMITE[degree], rhs)
    out = np.zeros((D.shape[0], _NC, rhs.shape[2]))
    out[:, : degree + 1] = cs / Dc[:, :, None] ** np.arange(degree + 1)[None, :, None]
    return out


class DcmSamples(NamedTuple):
    """DCM, VRP and CoM at a set of times, each shape (n, 3) [SI units].

    Attributes:
        t: Times, shape (n,) [s].
        dcm: DCM ξ [m].
        dcm_vel: ξ̇ [m/s].
        vrp: VRP γ [m].
        vrp_vel: γ̇ [m/s].
        com: CoM x_c [m].
        com_vel: ẋ_c [m/s].
        com_acc: ẍ_c [m/s²].
        com_jerk: x⃛_c [m/s³].
    """

    t: np.ndarray
    dcm: np.ndarray
    dcm_vel: np.ndarray
    vrp: np.ndarray
    vrp_vel: np.ndarray
    com: np.ndarray
    com_vel: np.ndarray
    com_acc: np.ndarray
    com_jerk: np.ndarray


@dataclass(frozen=True, eq=False)
class DcmTrajectory:
    """Piecewise closed-form DCM/VRP/CoM trajectory of a gait schedule.

    On segment k (the phases of the schedule), with τ = t - starts[k]:
    ξ = P_k(τ) + E_k e^{τ/b} and x_c = X_k(τ) + (E_k / 2) e^{τ/b} + H_k e^{-τ/b}.

    Attributes:
        b: Time constant sqrt(z_c / g) [s].
        starts: Segment start times, shape (m,) [s].
        ends: Segment end times, shape (m,) [s].
        dcm_coefficients: Coefficients of P_k in ascending powers of τ, shape (m, 6, 3).
        exp_coefficients: E_k, shape (m, 3) [m].
        com_homogeneous: H_k, shape (m, 3) [m].
        vrp_points: VRP waypoints γ_0..γ_N, shape (N + 1, 3) [m].
        initial_dcm: ξ_ini,i of every waypoint (the nominal DCM at switch t_i, Eq. (26)
            backward); entry 0 is γ_0, shape (N + 1, 3) [m].
    """

    b: float
    starts: np.ndarray
    ends: np.ndarray
    dcm_coefficients: np.ndarray
    exp_coefficients: np.ndarray
    com_homogeneous: np.ndarray
    vrp_points: np.ndarray
    initial_dcm: np.ndarray

    def __post_init__(self) -> None:
        for name in (
            "starts",
            "ends",
            "dcm_coefficients",
            "exp_coefficients",
            "com_homogeneous",
            "vrp_points",
            "initial_dcm",
        ):
            getattr(self, name).flags.writeable = False
        # Per-segment coefficients of 8 polynomial parts (ops[q] @ P gives part q).
        b = self.b
        eye = np.eye(_NC)
        x_op = np.linalg.inv(eye + b * _D)  # (1 + b d/dτ)^-1: particular CoM solution
        ops = np.stack(
            [
                eye,  # P          -> ξ (poly part)
                _D,  # P'         -> ξ̇
                eye - b * _D,  # P - b P'   -> γ (Eq. (23))
                _D - b * _D @ _D,  # γ̇
                x_op,  # X          -> x_c
                _D @ x_op,  # X'
                _D @ _D @ x_op,  # X''
                _D @ _D @ _D @ x_op,  # X'''
            ]
        )  # (8, 6, 6): out_coeff = ops[q] @ P_coeff
        m = self.starts.shape[0]
        parts = ops @ self.dcm_coefficients[:, None]  # (m, 8, 6, 3)
        coeffs = np.ascontiguousarray(parts.transpose(0, 2, 1, 3)).reshape(m, _NC, 24)
        coeffs.flags.writeable = False
        object.__setattr__(self, "_coeffs", coeffs)

    @property
    def duration(self) -> float:
        """End time of the last segment [s]."""
        return float(self.ends[-1])

    def segment_index(self, t: np.ndarray) -> np.ndarray:
        """Segment containing each time (half-open ``[start, end)``, clipped to the ends)."""
        idx = np.searchsorted(self.starts, t, side="right") - 1
        return np.clip(idx, 0, self.starts.shape[0] - 1)

    def evaluate(self, t: np.ndarray | float) -> DcmSamples:
        """Exact DCM, VRP, CoM and their derivatives at arbitrary times (vectorised).

        Times are clipped to ``[0, duration]``.

        Args:
            t: Times, scalar or shape (n,) [s].

        Returns:
            :class:`DcmSamples` with arrays of shape (n, 3) (n = 1 for a scalar).
        """
        t = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, self.duration)
        seg = self.segment_index(t)
        tau = t - self.starts[seg]
        powers = np.empty((t.shape[0], _NC))  # τ^j, j = 0..5
        powers[:, 0] = 1.0
        powers[:, 1] = tau
        for j in range(2, _NC):
            np.multiply(powers[:, j - 1], tau, out=powers[:, j])
        coeffs: np.ndarray = self._coeffs  # type: ignore[attr-defined]
        if t.shape[0] > 1 and bool(np.all(seg[1:] >= seg[:-1])):
            # Sorted times (the sampling grid): one small matmul per segment.
            flat = np.empty((t.shape[0], 24))
            bounds = np.searchsorted(seg, np.arange(coeffs.shape[0] + 1))
            for k in np.flatnonzero(bounds[1:] > bounds[:-1]):
                lo, hi = bounds[k], bounds[k + 1]
                np.matmul(powers[lo:hi], coeffs[k], out=flat[lo:hi])
        else:
            flat = np.einsum("nj,njc->nc", powers, coeffs[seg])
        vals = flat.reshape(-1, 8, 3)  # parts: ξ, ξ̇, γ, γ̇ polys, X, X', X'', X'''
        # Add the exponential terms in place: the outputs are views of one buffer.
        b = self.b
        ep = np.exp(tau / b)[:, None]
        E = self.exp_coefficients[seg]
        E *= ep
        H = self.com_homogeneous[seg]
        H *= np.exp(-tau / b)[:, None]
        vals[:, 0] += E
        E /= b
        vals[:, 1] += E
        vals[:, 4] += 0.5 * b * E + H
        H /= b
        vals[:, 5] += 0.5 * E - H
        E /= b
        H /= b
        vals[:, 6] += 0.5 * E + H
        E /= b
        H /= b
        vals[:, 7] += 0.5 * E - H
        dcm, dcm_vel, vrp, vrp_vel, com, com_vel, com_acc, com_jerk = vals.transpose(1, 0, 2)
        return DcmSamples(t, dcm, dcm_vel, vrp, vrp_vel, com, com_vel, com_acc, com_jerk)


def _com_homogeneous(
    P: np.ndarray, E: np.ndarray, starts: np.ndarray, ends: np.ndarray, b: float, x00: np.ndarray
) -> np.ndarray:
    """Homogeneous CoM coefficients of every segment, Eq. (24) in closed form (m, 3) [m].

    ``P`` (m, 6, 3) the DCM polynomials, ``E`` (m, 3) their exponential parts, segment
    ``starts``/``ends`` [s], ``b`` [s], ``x00`` the CoM at the first start [m].
    """
    durations = ends - starts
    m = starts.shape[0]
    # CoM (closed form of Eq. (24) on every segment). With r_k = e^{-D_k/b}, continuity gives
    # the start values x0_{k+1} = c_k + r_k x0_k, c_k = X_k(D_k) + E_k e^{D_k/b}/2
    # - r_k (X_k(0) + E_k/2); unrolled, x0_k = Σ_{j<k} e^{-(s_k - e_j)/b} c_j + e^{-s_k/b} x0_0
    # (s, e: segment starts and ends), a lower-triangular product without overflow.
    x_op = np.linalg.inv(np.eye(_NC) + b * _D)
    X = x_op @ P  # particular-solution coefficients, (m, 6, 3)
    x_end = (durations[:, None] ** np.arange(_NC))[:, None, :] @ X  # (m, 1, 3)
    r = np.exp(-durations / b)
    c = x_end[:, 0] + 0.5 * E / r[:, None] - r[:, None] * (X[:, 0] + 0.5 * E)
    lag = starts[:, None] - ends[None, :]
    W = np.where(np.tri(m, k=-1, dtype=bool), np.exp(-np.maximum(lag, 0.0) / b), 0.0)
    x0 = W @ c + np.exp(-(starts - starts[0]) / b)[:, None] * x00
    return np.asarray(x0 - X[:, 0] - 0.5 * E)


def plan_dcm(
    schedule: GaitSchedule,
    com_height: float,
    g: float,
    ds_polynomial: str = "quintic",
    initial_com: np.ndarray | None = None,
) -> DcmTrajectory:
    """DCM/VRP/CoM trajectory of a schedule, Eqs. (22)-(26) (see the module docstring).

    Args:
        schedule: Phases and VRP waypoints (:func:`~wbcomp.walking.schedule.build_schedule`).
        com_height: z_c [m] (> 0).
        g: Gravity [m/s²] (> 0).
        ds_polynomial: ``"quintic"`` or ``"cubic"`` DCM interpolation in DS.
        initial_com: CoM at t = 0, shape (3,) [m]; default the initial DCM γ_0 (at rest).

    Returns:
        The trajectory.

    Raises:
        ParameterError: Bad height, gravity or polynomial name.
    """
    if not math.isfinite(com_height) or com_height <= 0:
        raise ParameterError("com_height", com_height, "must be finite and > 0 [m]")
    if not math.isfinite(g) or g <= 0:
        raise ParameterError("g", g, "must be finite and > 0 [m/s²]")
    degree = {"quintic": 5, "cubic": 3}.get(ds_polynomial)
    if degree is None:
        raise ParameterError("ds_polynomial", ds_polynomial, "must be 'quintic' or 'cubic'")
    b = math.sqrt(com_height / g)
    gam = np.asarray(schedule.vrp_points, dtype=float)
    N = gam.shape[0] - 1
    T = schedule.step_time
    t_ds = schedule.ds_time
    a = schedule.ds_split

    # Eq. (26) backward from ξ_end,N = γ_N.
    xi_ini = np.empty_like(gam)
    xi_ini[0] = gam[0]
    xi_ini[N] = gam[N]
    decay = math.exp(-T / b)
    for i in range(N - 1, 0, -1):
        xi_ini[i] = gam[i] + decay * (xi_ini[i + 1] - gam[i])

    kinds = schedule.kinds
    steps = schedule.step
    m = kinds.shape[0]
    durations = schedule.ends - schedule.starts
    P = np.zeros((m, _NC, 3))
    E = np.zeros((m, 3))

    # STAND: ξ = γ constant (γ_0 before the first step, γ_N after the last).
    stand = np.flatnonzero(kinds == PhaseKind.STAND)
    P[stand, 0] = np.where((steps[stand] < 0)[:, None], gam[0], gam[N])
    # SS of step k uses waypoint i = k + 1, entered (1 - a) T_DS after its switch.
    ss = np.flatnonzero(kinds == PhaseKind.SS)
    i_ss = steps[ss] + 1
    P[ss, 0] = gam[i_ss]
    E[ss] = math.exp((1.0 - a) * t_ds / b) * (xi_ini[i_ss] - gam[i_ss])
    # DS preceding step j: from the end of waypoint j's SS (or rest at γ_0 for j = 0) to the
    # start of waypoint j + 1's SS.
    ds = np.flatnonzero(kinds == PhaseKind.DS)
    if ds.size:
        j = steps[ds]
        i1 = j + 1
        p1 = gam[i1] + math.exp((1.0 - a) * t_ds / b) * (xi_ini[i1] - gam[i1])
        v1 = (p1 - gam[i1]) / b
        i0 = np.maximum(j, 0)
        p0 = gam[i0] + math.exp((T - a * t_ds) / b) * (xi_ini[i0] - gam[i0])
        first = j == 0
        p0[first] = gam[0]
        v0 = (p0 - gam[i0]) / b
        v0[first] = 0.0
        P[ds] = hermite_coefficients(p0, v0, v0 / b, p1, v1, v1 / b, durations[ds], degree=degree)

    starts = np.asarray(schedule.starts, dtype=float)
    ends = np.asarray(schedule.ends, dtype=float)
    x00 = gam[0] if initial_com is None else np.asarray(initial_com, float).reshape(3)
    H = _com_homogeneous(P, E, starts, ends, b, x00)
    return DcmTrajectory(
        b=b,
        starts=starts.copy(),
        ends=ends.copy(),
        dcm_coefficients=P,
        exp_coefficients=E,
        com_homogeneous=H,
        vrp_points=gam.copy(),
        initial_dcm=xi_ini,
    )
