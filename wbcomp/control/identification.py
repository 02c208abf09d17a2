"""Identification of the 3-element viscoelastic model (Eq. (5)) from a recorded series.

The compliance gains (Eqs. (12)-(14)) rest on a model of the contact. This module fits
``(k1, k2, b)`` of Eq. (5) to a recorded series of the commanded position ``p(t)`` and the
measured force ``f(t)`` of one axis, from a simulator or a real robot's log:

    f + b/(k1 + k2) ḟ = -k1 k2/(k1 + k2) p - k2 b/(k1 + k2) ṗ        (Eq. (5))

**Signs** are those of :mod:`wbcomp.control.viscoelastic`: pushing into the environment
(``p`` decreasing) raises ``f``. ``f`` may carry a constant offset (a preload, a sensor
bias) and ``p`` any constant offset: both are fitted away.

**Method.** Eq. (5) is ``f(s)/p(s) = -k2 + (k2²/b) / (s + a)``, ``a = (k1+k2)/b``, i.e.
``f = -k2 p + (k2²/b) w`` with ``ẇ = -a w + p``. :func:`simulate_force` integrates this
exactly with ``p`` linear between samples (first-order hold, the same assumption as
:func:`~wbcomp.control.analysis.discrete_loop_matrix`). :func:`fit_viscoelastic`
minimises the time-response error ``f - f_model`` over ``log(k1, k2, b)`` with
``scipy.optimize.least_squares``; for each trial model the force offset and the free
response of the model's one state, ``d e^{-a t}`` (the record need not start at rest),
are solved by linear least squares (variable projection). The start is a linear ARX fit,
``f_{k+1} = α f_k + β0 p_{k+1} + β1 p_k + c``, converted to ``(k1, k2, b)``.

**Fit quality**: the normalised RMS error ``NRMSE = rms(f - f_model) / std(f)`` and
``R² = 1 - NRMSE²``; the relative standard errors of ``k1, k2, b`` come from the
Jacobian at the optimum (white-noise assumption: optimistic when the residual is
coloured, large when a parameter is not excited, e.g. ``k2`` and ``b`` by a signal far
slower than ``a``).

A non-uniformly sampled record (a real control loop's jitter) is linearly interpolated
onto a uniform grid of its median period before the fit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.optimize
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from ..exceptions import ParameterError
from .viscoelastic import ViscoelasticModel

__all__ = [
    "MIN_SAMPLES",
    "FitResult",
    "Record",
    "arx_initial_guess",
    "fit_viscoelastic",
    "load_record",
    "save_record",
    "simulate_force",
]

#: Fewest samples a record may have (3 fitted parameters, 2 projected ones, and margin).
MIN_SAMPLES = 20
#: Relative spread of the sampling period above which a record is resampled uniformly.
_UNIFORM_RTOL = 1e-6
#: Bounds of the fitted parameters [SI units]: a parameter on a bound was not identified.
_LOG_BOUNDS = (math.log(1e-6), math.log(1e12))


def _series(name: str, value: ArrayLike, n: int | None) -> NDArray[np.float64]:
    """A finite 1-D float array, or a one-line :class:`ParameterError` naming ``name``."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, type(value).__name__, "must be an array of numbers") from exc
    if arr.ndim != 1:
        raise ParameterError(name, f"shape {arr.shape}", "must be a 1-D series")
    if n is not None and arr.size != n:
        raise ParameterError(name, f"{arr.size} samples", f"length differs from t ({n} samples)")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ParameterError(
            name, f"{arr.size} samples", f"is not finite at sample {bad[0]} ({arr[bad[0]]})"
        )
    return arr


@dataclass(frozen=True)
class Record:
    """A recorded series of one compliance axis, validated.

    Attributes:
        t: (n,) time [s], strictly increasing.
        p: (n,) commanded position [m] or angle [rad] along the axis.
        f: (n,) measured force [N] or torque [N·m] the environment exerts along the axis.

    Raises:
        ParameterError: Lengths differ, a series is not finite, ``t`` does not increase
            strictly, fewer than :data:`MIN_SAMPLES` samples, or ``p`` is constant (no
            excitation). The message names the field.
    """

    t: NDArray[np.float64]
    p: NDArray[np.float64]
    f: NDArray[np.float64]

    def __post_init__(self) -> None:
        t = _series("t", self.t, None)
        p = _series("p", self.p, t.size)
        f = _series("f", self.f, t.size)
        if t.size < MIN_SAMPLES:
            raise ParameterError("t", f"{t.size} samples", f"too short: needs >= {MIN_SAMPLES}")
        dt = np.diff(t)
        bad = np.flatnonzero(dt <= 0.0)
        if bad.size:
            i = int(bad[0]) + 1
            raise ParameterError(
                "t", f"{t.size} samples", f"must increase strictly: t[{i}] = {t[i]} <= {t[i - 1]}"
            )
        if np.ptp(p) == 0.0:
            raise ParameterError("p", f"{p.size} samples", "is constant: nothing excites the axis")
        for name, arr in (("t", t), ("p", p), ("f", f)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def period(self) -> float:
        """Median sampling period [s]."""
        return float(np.median(np.diff(self.t)))

    def uniform(self) -> Record:
        """This record on a uniform grid of its median period (itself if already uniform)."""
        h = self.period
        if np.max(np.abs(np.diff(self.t) - h)) <= _UNIFORM_RTOL * h:
            return self
        n = math.floor((self.t[-1] - self.t[0]) / h + 1e-9) + 1
        t = self.t[0] + h * np.arange(n)
        return Record(t, np.interp(t, self.t, self.p), np.interp(t, self.t, self.f))


def load_record(path: str | Path) -> Record:
    """Read a record from a CSV file (header ``t,p,f``) or an NPZ file (arrays ``t, p, f``).

    Extra columns or arrays are ignored.

    Raises:
        ParameterError: Missing column or array (named), unreadable file, or an invalid
            series (see :class:`Record`).
    """
    path = Path(path)
    if path.suffix == ".npz":
        with np.load(path) as data:
            cols = {k: np.asarray(data[k]) for k in ("t", "p", "f") if k in data.files}
    else:
        try:
            table = np.genfromtxt(path, delimiter=",", names=True, dtype=float)
        except (OSError, ValueError) as exc:
            raise ParameterError("path", str(path), f"cannot read a CSV table: {exc}") from exc
        names = table.dtype.names or ()
        cols = {k: np.atleast_1d(table[k]) for k in ("t", "p", "f") if k in names}
    for key in ("t", "p", "f"):
        if key not in cols:
            raise ParameterError(key, str(path), "column is missing (need t, p, f)")
    return Record(cols["t"], cols["p"], cols["f"])


def save_record(path: str | Path, record: Record) -> None:
    """Write ``record`` as CSV (``t,p,f`` header) or NPZ, chosen by the file suffix."""
    path = Path(path)
    if path.suffix == ".npz":
        np.savez(path, t=record.t, p=record.p, f=record.f)
        return
    table = np.column_stack([record.t, record.p, record.f])
    np.savetxt(path, table, delimiter=",", header="t,p,f", comments="", fmt="%.10g")


def _foh_filter(model: ViscoelasticModel, h: float) -> tuple[NDArray[np.float64], float]:
    """Exact first-order-hold discretisation of ``ẇ = -a w + p`` over one period ``h``.

    Returns:
        ``([g1, g0 - g1], φ)``: ``w_{k+1} = φ w_k + g1 p_{k+1} + (g0 - g1) p_k``.
    """
    a = model.relaxation_rate
    x = a * h
    phi = math.exp(-x)
    g0 = -math.expm1(-x) / a
    g1 = g0 - (-math.expm1(-x) - x * phi) / (a * a * h)
    return np.array([g1, g0 - g1]), phi


def simulate_force(model: ViscoelasticModel, t: ArrayLike, p: ArrayLike) -> NDArray[np.float64]:
    """Force response of Eq. (5) to the position series ``p``, from rest at ``p[0]``.

    Integrates ``f = -k2 (p - p0) + (k2²/b) w``, ``ẇ = -a w + (p - p0)`` exactly with ``p``
    linear between samples; ``f`` is the deviation from the force at rest at ``p[0]``.

    Args:
        model: The viscoelastic model.
        t: (n,) uniformly spaced time [s].
        p: (n,) position [m] or angle [rad].

    Returns:
        (n,) force [N] or torque [N·m] deviation.
    """
    t = np.asarray(t, dtype=float)
    dp = np.asarray(p, dtype=float) - float(np.asarray(p, dtype=float)[0])
    num, phi = _foh_filter(model, float(t[1] - t[0]))
    # w_k = φ w_{k-1} + g1 p_k + (g0 - g1) p_{k-1}, from w_0 = 0 (p_0 - p0 = 0)
    w = scipy.signal.lfilter(num, [1.0, -phi], dp)
    out: NDArray[np.float64] = -model.k2 * dp + (model.k2 * model.k2 / model.b) * w
    return out


@dataclass(frozen=True)
class FitResult:
    """The fitted model of one record and the quality of the fit.

    Attributes:
        model: The identified :class:`ViscoelasticModel` (``k1, k2`` [N/m] or [N·m/rad],
            ``b`` [N·s/m] or [N·m·s/rad]).
        nrmse: Normalised RMS error ``rms(f - f_model) / std(f)`` (0: perfect).
        r2: Coefficient of determination ``1 - NRMSE²``.
        rel_std: Relative standard errors of ``(k1, k2, b)`` (``inf``: not identifiable
            from this record).
        at_bound: Names of the parameters that ended on a search bound (not identified).
        record: The (uniformly sampled) record that was fitted.
        f_model: (n,) [N] or [N·m] the model's force on ``record.t``, offsets included.
    """

    model: ViscoelasticModel
    nrmse: float
    r2: float
    rel_std: tuple[float, float, float]
    at_bound: tuple[str, ...]
    record: Record
    f_model: NDArray[np.float64]


def arx_initial_guess(record: Record) -> ViscoelasticModel | None:
    """``(k1, k2, b)`` from a linear ARX fit, the start of :func:`fit_viscoelastic`.

    Fits ``f_{k+1} = α f_k + β0 p_{k+1} + β1 p_k + c`` by linear least squares and inverts
    the first-order-hold discretisation of Eq. (5) (``α = e^{-a h}``, and ``β0, β1``
    linear in ``k2`` and ``k2²/b``).

    Returns:
        The model, or ``None`` if the ARX fit is not a valid 3-element model (``α``
        outside (0, 1) or a parameter <= 0).
    """
    rec = record.uniform()
    f, p, h = rec.f, rec.p - rec.p[0], rec.period
    X = np.column_stack([f[:-1], p[1:], p[:-1], np.ones(f.size - 1)])
    (alpha, beta0, beta1, _), *_ = np.linalg.lstsq(X, f[1:], rcond=None)
    if not 0.0 < alpha < 1.0:
        return None
    a = -math.log(alpha) / h
    x = a * h
    g0 = -math.expm1(-x) / a
    g1 = g0 - (-math.expm1(-x) - x * alpha) / (a * a * h)
    try:
        k2, c2 = np.linalg.solve(np.array([[-1.0, g1], [alpha, g0 - g1]]), [beta0, beta1])
    except np.linalg.LinAlgError:
        return None
    if not (k2 > 0.0 and c2 > 0.0):
        return None
    b = k2 * k2 / c2
    k1 = a * b - k2
    if not k1 > 0.0:
        return None
    return ViscoelasticModel(float(k1), float(k2), float(b))


def _fallback_guess(record: Record) -> ViscoelasticModel:
    """A start from the static slope alone: ``k1 = k2 = 2 k_static``, ``a = 0.1 / h``."""
    dp = record.p - record.p.mean()
    slope = float(dp @ (record.f - record.f.mean()) / (dp @ dp))
    ks = max(-slope, 1e-3)
    return ViscoelasticModel(2.0 * ks, 2.0 * ks, 4.0 * ks / (0.1 / record.period))


def _projected(model: ViscoelasticModel, rec: Record) -> tuple[NDArray[np.float64], float]:
    """Model force with the best offset and free response (variable projection), and its SSE."""
    fs = simulate_force(model, rec.t, rec.p)
    free = np.exp(-model.relaxation_rate * (rec.t - rec.t[0]))
    X = np.column_stack([np.ones_like(fs), free])
    coef, *_ = np.linalg.lstsq(X, rec.f - fs, rcond=None)
    fit = fs + X @ coef
    return fit, float(np.sum((rec.f - fit) ** 2))


def fit_viscoelastic(
    record: Record, initial: ViscoelasticModel | None = None, max_nfev: int = 2000
) -> FitResult:
    """Fit ``(k1, k2, b)`` of Eq. (5) to a record by least squares on the time response.

    Args:
        record: The series (t [s], p [m] or [rad], f [N] or [N·m]).
        initial: Start of the search (default: :func:`arx_initial_guess`, and the static
            slope's guess; the better fit is kept).
        max_nfev: Evaluation budget of each ``least_squares`` run.

    Returns:
        The :class:`FitResult`.

    Raises:
        ParameterError: ``f`` does not rise when ``p`` falls (the sign convention of
            Eq. (5); flip the sign of ``p`` or ``f``), or ``f`` is constant.
    """
    rec = record.uniform()
    scale = float(np.std(rec.f))
    if scale == 0.0:
        raise ParameterError("f", f"{rec.f.size} samples", "is constant: nothing to fit")
    dp = rec.p - rec.p.mean()
    if float(dp @ (rec.f - rec.f.mean())) >= 0.0:
        raise ParameterError(
            "f", f"{rec.f.size} samples", "must rise when p falls (Eq. (5)): flip the sign of p"
        )
    starts = [initial] if initial is not None else [arx_initial_guess(rec), _fallback_guess(rec)]
    lo, hi = _LOG_BOUNDS

    def residual(theta: NDArray[np.float64]) -> NDArray[np.float64]:
        k1, k2, b = np.exp(theta)
        fit, _ = _projected(ViscoelasticModel(k1, k2, b), rec)
        out: NDArray[np.float64] = (rec.f - fit) / scale
        return out

    best: scipy.optimize.OptimizeResult | None = None
    for start in starts:
        if start is None:
            continue
        x0 = np.clip(np.log([start.k1, start.k2, start.b]), lo + 1e-9, hi - 1e-9)
        res = scipy.optimize.least_squares(
            residual, x0, bounds=(lo, hi), x_scale=1.0, max_nfev=max_nfev
        )
        if best is None or res.cost < best.cost:
            best = res
    assert best is not None  # the fallback start always exists
    return _result(best, rec)


def _result(res: scipy.optimize.OptimizeResult, rec: Record) -> FitResult:
    """Package a ``least_squares`` optimum as a :class:`FitResult`."""
    k1, k2, b = (float(v) for v in np.exp(res.x))
    model = ViscoelasticModel(k1, k2, b)
    fit, sse = _projected(model, rec)
    nrmse = math.sqrt(sse / rec.f.size) / float(np.std(rec.f))
    dof = max(rec.f.size - 5, 1)
    J = np.asarray(res.jac, dtype=float)
    cov = (2.0 * res.cost / dof) * np.linalg.pinv(J.T @ J)
    rel = np.sqrt(np.maximum(np.diag(cov), 0.0))
    lo, hi = _LOG_BOUNDS
    on_bound = tuple(
        n for n, x in zip(("k1", "k2", "b"), res.x, strict=True) if x <= lo + 1e-6 or x >= hi - 1e-6
    )
    rel = np.where([n in on_bound for n in ("k1", "k2", "b")], np.inf, rel)
    fit.setflags(write=False)
    return FitResult(
        model=model,
        nrmse=nrmse,
        r2=1.0 - nrmse * nrmse,
        rel_std=(float(rel[0]), float(rel[1]), float(rel[2])),
        at_bound=on_bound,
        record=rec,
        f_model=fit,
    )
