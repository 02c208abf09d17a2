"""Derivative estimation by "forward difference with limiting filters" (paper Sec. III-A).

The paper estimates ``ḟ``, ``ḟ^d`` and ``τ̇`` by differencing the sampled signal and
limiting the result. :class:`ForwardDifference` does, per axis and per sample ``k``:

1. reject a non-finite sample (the previous accepted value and derivative are held);
2. clamp the sample to ``±amplitude_limit``;
3. rate-limit it: ``x_k = x_{k-1} + clip(x_raw - x_{k-1}, ±rate_limit·T)``;
4. difference: ``d_k = (x_k - x_{k-1}) / T`` (the forward difference of sample k-1);
5. first-order low-pass with cutoff ``cutoff`` [Hz] (exact discretisation,
   ``y_k = y_{k-1} + α (d_k - y_{k-1})``, ``α = 1 - exp(-2π·cutoff·T)``; ``inf`` = none);
6. clamp the derivative to ``±derivative_limit``.

The first accepted sample of an axis has no predecessor: its derivative is 0.
Vectorised over N axes (per-axis parameters), preallocated, no per-axis Python loop.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..exceptions import ParameterError
from ._kernels import forward_difference as _fd_kernel

try:  # numpy's C count_nonzero without the ~0.3 µs Python wrapper of np.count_nonzero
    from numpy._core._multiarray_umath import count_nonzero as _count_nonzero
except ImportError:  # pragma: no cover - other numpy versions
    _count_nonzero = np.count_nonzero

if TYPE_CHECKING:
    from .config import DerivativeFilterConfig


def _per_axis(name: str, value: ArrayLike, n: int, *, allow_inf: bool) -> NDArray[np.float64]:
    """Broadcast a scalar or (n,) parameter to (n,) floats, all > 0 (and finite unless allowed)."""
    try:
        arr = np.array(np.broadcast_to(np.asarray(value, dtype=float), (n,)))
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, value, f"must be a scalar or a ({n},) array of reals") from exc
    if (
        np.any(np.isnan(arr))
        or np.any(arr <= 0.0)
        or (not allow_inf and not np.all(np.isfinite(arr)))
    ):
        rule = "must be > 0 (inf = no limit)" if allow_inf else "must be finite and > 0"
        raise ParameterError(name, value, rule)
    return arr


class ForwardDifference:
    """Rate/amplitude-limited, low-passed finite-difference derivative of N signals.

    Args:
        dt: Sampling period T [s].
        n: Number of axes N.
        cutoff: Low-pass cutoff frequency [Hz], scalar or (N,); ``inf`` disables it.
        amplitude_limit: Clamp on the input [signal units], scalar or (N,); ``inf`` = none.
        rate_limit: Clamp on the input's rate of change [units/s]; ``inf`` = none.
        derivative_limit: Clamp on the output derivative [units/s]; ``inf`` = none.

    Raises:
        ParameterError: If a parameter is not > 0 (``dt`` must also be finite).
    """

    def __init__(
        self,
        dt: float,
        n: int = 1,
        *,
        cutoff: ArrayLike = np.inf,
        amplitude_limit: ArrayLike = np.inf,
        rate_limit: ArrayLike = np.inf,
        derivative_limit: ArrayLike = np.inf,
    ) -> None:
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ParameterError("n", n, "must be an integer >= 1")
        self.n = int(n)
        self.dt = float(_per_axis("dt", dt, 1, allow_inf=False)[0])
        self._dt_src = self.dt
        self._dt0 = np.array(self.dt)
        self.cutoff = _per_axis("cutoff", cutoff, self.n, allow_inf=True)
        self.amplitude_limit = _per_axis("amplitude_limit", amplitude_limit, self.n, allow_inf=True)
        self.rate_limit = _per_axis("rate_limit", rate_limit, self.n, allow_inf=True)
        self.derivative_limit = _per_axis(
            "derivative_limit", derivative_limit, self.n, allow_inf=True
        )
        #: Low-pass coefficient α per axis (1 = no filtering).
        self.alpha = -np.expm1(-2.0 * np.pi * self.cutoff * self.dt)
        self._max_step = self.rate_limit * self.dt  # inf stays inf
        self._x = np.zeros(self.n)  # last accepted, limited sample
        self._y = np.zeros(self.n)  # filtered derivative
        self._init = np.zeros(self.n, dtype=bool)
        self._ok = np.zeros(self.n, dtype=bool)
        self._first = np.zeros(self.n, dtype=bool)
        self._raw = np.zeros(self.n)
        self._step = np.zeros(self.n)
        self._tmp = np.zeros(self.n)
        self._lo = np.zeros(self.n)
        self._hi = np.zeros(self.n)
        self._y_limit = np.minimum(self.derivative_limit, np.finfo(float).max)
        # Negated limits, for clamps written as np.maximum/np.minimum (np.clip costs
        # ~2 µs of Python wrapping on small arrays, and -limit would allocate per call).
        self._amp_low = -self.amplitude_limit
        self._y_low = -self._y_limit
        self._all_init = False  # every axis has had an accepted sample

    @classmethod
    def from_configs(
        cls, configs: Sequence[DerivativeFilterConfig], dt: float
    ) -> ForwardDifference:
        """Build one filter over ``len(configs)`` axes from per-axis configurations."""
        if len(configs) == 0:
            raise ParameterError("configs", configs, "must hold at least one axis")
        return cls(
            dt,
            len(configs),
            cutoff=[c.cutoff for c in configs],
            amplitude_limit=[c.amplitude_limit for c in configs],
            rate_limit=[c.rate_limit for c in configs],
            derivative_limit=[c.derivative_limit for c in configs],
        )

    @property
    def value(self) -> NDArray[np.float64]:
        """Last accepted, limited input sample, shape (N,) (a copy)."""
        return self._x.copy()

    @property
    def derivative(self) -> NDArray[np.float64]:
        """Last derivative estimate, shape (N,) (a copy)."""
        return self._y.copy()

    @property
    def accepted(self) -> NDArray[np.bool_]:
        """Which axes had a finite sample at the last :meth:`update`, shape (N,) (a copy)."""
        return self._ok.copy()

    def reset(self) -> None:
        """Forget the history: the next sample of every axis has derivative 0."""
        self._x.fill(0.0)
        self._y.fill(0.0)
        self._init.fill(False)
        self._ok.fill(False)
        self._all_init = False

    def update(self, x: ArrayLike) -> NDArray[np.float64]:
        """Feed one sample per axis and return the derivative estimate.

        Args:
            x: Sample, scalar or shape (N,) [signal units]. Non-finite entries are
                rejected (that axis holds its previous value; see :attr:`accepted`).

        Returns:
            The derivative estimate [units/s], shape (N,). This is an internal buffer,
            overwritten by the next call: copy it to keep it.
        """
        xs = np.asarray(x, dtype=float)
        if xs.shape not in ((), (self.n,)):
            raise ParameterError("x", x, f"must be a scalar or have shape ({self.n},)")
        with np.errstate(over="ignore", invalid="ignore"):
            return self._update(xs, finite=False)

    def _update_compiled(self, xs: NDArray[np.float64]) -> NDArray[np.float64] | None:
        """The compiled fast path of :meth:`_update` alone, for callers outside ``np.errstate``.

        ``xs`` must have shape ``(N,)``. Returns the derivative estimate (internal buffer),
        or ``None``, with the state untouched, when the fast path does not apply (no numba,
        an axis not initialised yet, a non-finite sample): then call :meth:`_update`.
        """
        if not self._all_init or _fd_kernel is None:
            return None
        raw = self._raw
        raw[...] = xs
        if self._dt_src != self.dt:
            self._dt_src, self._dt0 = self.dt, np.array(self.dt)
        if self._compiled_step():
            return self._y
        return None

    def _compiled_step(self) -> bool:
        """One compiled step on the sample in ``self._raw`` (numba present).

        True: the state and ``self._y`` are updated; False (an axis not initialised, a
        non-finite sample): the state is untouched.
        """
        return bool(
            _fd_kernel(
                self._raw,
                self._ok,
                self._x,
                self._y,
                self._amp_low,
                self.amplitude_limit,
                self._max_step,
                self.dt,
                self.alpha,
                self._y_low,
                self._y_limit,
            )
        )

    def _update(self, xs: ArrayLike, *, finite: bool) -> NDArray[np.float64]:
        """:meth:`update` without the shape check and the ``np.errstate`` context.

        For callers that validated ``xs`` (shape ``()`` or ``(N,)``) and already run
        inside ``np.errstate(over="ignore", invalid="ignore")``. ``finite=True`` promises
        that every entry of ``xs`` is finite (saves the check).
        """
        raw, ok, step, tmp = self._raw, self._ok, self._step, self._tmp
        # dt as a 0-d array: the same division as by the float, ~0.3 µs less dispatch
        if self._dt_src != self.dt:
            self._dt_src, self._dt0 = self.dt, np.array(self.dt)
        dt = self._dt0
        x_prev, y, lo, hi = self._x, self._y, self._lo, self._hi
        raw[...] = xs
        if self._all_init and _fd_kernel is not None and self._compiled_step():
            # compiled fast path: the operations of the numpy one below, clamp included
            return y
        # (count_nonzero: the cheap all-test on small arrays)
        if self._all_init and (finite or _count_nonzero(np.isfinite(raw)) == self.n):
            # Fast path, the usual case: every sample accepted, every axis initialised.
            # The same operations as below without the masks (all True here).
            ok.fill(True)
            np.maximum(raw, self._amp_low, out=raw)
            np.minimum(raw, self.amplitude_limit, out=raw)
            np.subtract(x_prev, self._max_step, out=lo)
            np.add(x_prev, self._max_step, out=hi)
            np.maximum(raw, lo, out=raw)
            np.minimum(raw, hi, out=raw)
            np.subtract(raw, x_prev, out=step)
            x_prev[...] = raw
            np.divide(step, dt, out=tmp)
            tmp -= y
            tmp *= self.alpha
            y += tmp
        else:
            first = self._first
            np.isfinite(raw, out=ok)
            np.maximum(raw, self._amp_low, out=raw)
            np.minimum(raw, self.amplitude_limit, out=raw)
            # axes accepted for the first time start at their sample (derivative 0)
            np.greater(ok, self._init, out=first)
            np.copyto(x_prev, raw, where=first)
            self._init |= ok
            self._all_init = bool(self._init.all())
            # rate limit: x_k within x_{k-1} ± rate_limit·T (finite whatever the input)
            np.subtract(x_prev, self._max_step, out=lo)
            np.add(x_prev, self._max_step, out=hi)
            np.maximum(raw, lo, out=raw)
            np.minimum(raw, hi, out=raw)
            step.fill(0.0)
            np.subtract(raw, x_prev, out=step, where=ok)
            np.copyto(x_prev, raw, where=ok)
            # difference, low-pass (rejected axes hold)
            np.divide(step, dt, out=tmp)
            tmp -= y
            tmp *= self.alpha
            np.add(y, tmp, out=y, where=ok)
        # clamp (also keeps y finite)
        np.maximum(y, self._y_low, out=y)
        np.minimum(y, self._y_limit, out=y)
        return y
