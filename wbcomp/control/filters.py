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
Over N axes with per-axis parameters (:func:`wbcomp.control._kernels.forward_difference_step`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..exceptions import ParameterError
from ._kernels import forward_difference_step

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
        self.cutoff = _per_axis("cutoff", cutoff, self.n, allow_inf=True)
        self.amplitude_limit = _per_axis("amplitude_limit", amplitude_limit, self.n, allow_inf=True)
        self.rate_limit = _per_axis("rate_limit", rate_limit, self.n, allow_inf=True)
        self.derivative_limit = _per_axis(
            "derivative_limit", derivative_limit, self.n, allow_inf=True
        )
        #: Low-pass coefficient α per axis (1 = no filtering).
        self.alpha = -np.expm1(-2.0 * np.pi * self.cutoff * self.dt)
        y_limit = np.minimum(self.derivative_limit, np.finfo(float).max)
        # rows: amplitude limit, max step = rate_limit·T (inf stays inf), α, derivative limit
        self._params = np.array(
            [self.amplitude_limit, self.rate_limit * self.dt, self.alpha, y_limit]
        )
        # rows: last accepted, limited sample; filtered derivative; axis started (0/1)
        self._state = np.zeros((3, self.n))
        self._x, self._y, self._init = self._state
        self._ok = np.zeros(self.n, dtype=bool)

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
        self._state.fill(0.0)
        self._ok.fill(False)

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
        if xs.shape == ():
            xs = np.full(self.n, xs)
        forward_difference_step(xs, self._state, self._params, self.dt, self._ok)
        return self._y
