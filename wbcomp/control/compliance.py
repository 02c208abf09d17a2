"""Discrete compliance controller, Eq. (17) integrated by Eq. (16) (paper Sec. II-B).

Per axis, at every control period ``T``::

    Δp̈ = -κ1 (f - f^d) - κ2 (ḟ - ḟ^d) - κ3 Δp - κ4 Δṗ        (Eq. (17))
    Δṗ ← Δṗ + T Δp̈,   Δp ← Δp + T Δṗ                          (Eq. (16))

and the motion generator's command becomes ``p* = p^d + Δp`` (Fig. 3, Eqs. (21), (31)).

Sign convention (read this before wiring an axis)
--------------------------------------------------
``f`` is the force (torque) the environment exerts on the robot's end point along
the axis and ``p`` the end point's position (angle) along the same axis, as in the
model of Eq. (5): pushing into the environment (moving ``p`` towards it) *raises*
``f``. For the ankle z axis with z up: ``f`` is the measured vertical ground reaction
on the foot (positive, ≈ m g / 2 in double support) and ``p`` the foot height. For
ankle roll/pitch, ``f`` is the torque of the ground wrench *on the foot* about the axis
of the foot rotation ``p`` (same frame): pitching the toes down (+θ_y, x forward, z up)
presses the toes into the ground and gives τ_y < 0, as ``f = -k p`` requires. For a
joint, ``f`` is the torque the contact exerts about the joint axis (Eq. (30),
``τ = Jᵀ F`` with ``F`` the force *on* the robot, e.g. Eq. (32)) and ``p`` the angle.

LQR gains (and any sensible gains) have ``κ1 < 0 < κ3``: a force excess ``f - f^d > 0``
makes ``Δp`` grow, i.e. the end point retreats from the environment, and at rest
``Δp = -(κ1/κ3) (f - f^d)`` (the *compliance* ``-κ1/κ3 > 0``, [m/N] or [rad/(N·m)]).
In contact with an environment of static stiffness ``k`` this reduces a force error
``e0`` caused by a position error to ``e0 / (1 + k·(-κ1/κ3))``: ``f`` is pulled towards
``f^d`` by a spring-like compliance, not tracked exactly (``κ3`` pulls ``Δp`` back to
0, so the foot returns to its planned trajectory when the force error vanishes). If
your force sensor's axis points the other way (e.g. it reports the force the robot
exerts on the ground), negate ``f`` and ``f^d`` before calling :meth:`step`.

Stiff environments
------------------
The continuous loop of LQR gains stays stable on any stiffer environment, the sampled
one does not: at T = 4 ms the Table I gains (designed on k1 = 1000, k2 = 500, b = 100)
keep the loop stable up to about 41x (ankle z), 5.3x (ankle roll/pitch) and 14x (arm)
the design model's stiffness with the exact ḟ fed back; the default ḟ estimate
(:class:`ForwardDifference`, 30 Hz) attenuates the κ2 term at high frequency and raised
these margins about 2-3x in wbcomp's simulations. Beyond, Δp chatters at the Δṗ clamp.
Check a contact model with :func:`wbcomp.control.analysis.max_stable_stiffness_scale`.

Robustness
----------
- ``|Δp| ≤ dp_limit`` (or the run-time bounds of :meth:`set_dp_bounds`) and
  ``|Δṗ| ≤ dp_dot_limit`` per axis, with anti-windup: when ``Δp`` sits on a bound and
  ``Δṗ`` points outwards, ``Δṗ`` is zeroed, so the integrator never winds up against
  the bound and leaves it as soon as ``Δp̈`` reverses.
- A non-finite input sample is rejected: that axis uses its previous valid sample, its
  :attr:`fault_count` increases and :attr:`fault` is raised (latched until
  :meth:`reset`). An axis without any valid sample yet sees a zero force error.
  NaN or inf never reaches ``Δp``, whatever the inputs.
- The law runs over the N axes in one call (:func:`wbcomp.control._kernels.compliance_step`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..exceptions import ParameterError
from ._kernels import compliance_step
from .config import ComplianceAxisConfig, DerivativeFilterConfig
from .filters import ForwardDifference
from .gains import Gains


def _vector(name: str, value: ArrayLike, n: int) -> NDArray[np.float64]:
    try:
        return np.array(np.broadcast_to(np.asarray(value, dtype=float), (n,)))
    except (TypeError, ValueError) as exc:
        raise ParameterError(name, value, f"must be a scalar or a ({n},) array of reals") from exc


def free_space_stable(kappa: ArrayLike, dt: float) -> NDArray[np.bool_]:
    """Whether Eqs. (16)-(17) with zero force error decay to ``Δp = Δṗ = 0`` at period ``dt``.

    The homogeneous recursion on ``(Δṗ, Δp)`` has the matrix
    ``[[1 - Tκ4, -Tκ3], [T(1 - Tκ4), 1 - T²κ3]]`` (trace ``2 - Tκ4 - T²κ3``, determinant
    ``1 - Tκ4``); by the Jury test it is stable iff ``κ3 > 0``, ``0 < Tκ4 < 2`` and
    ``2Tκ4 + T²κ3 < 4``. This is what keeps ``Δp`` bounded when contact is lost.

    Args:
        kappa: Gains, shape (4,) or (N, 4).
        dt: Control period T [s].

    Returns:
        Boolean array of shape (N,) (or () for a single (4,) gain).
    """
    k = np.asarray(kappa, dtype=float)
    k3, k4 = k[..., 2] * dt * dt, k[..., 3] * dt
    out: NDArray[np.bool_] = (k3 > 0.0) & (k4 > 0.0) & (k4 < 2.0) & (2.0 * k4 + k3 < 4.0)
    return out


class ComplianceController:
    """Vectorised compliance controller over N independent axes (Eqs. (16)-(17)).

    Args:
        kappa: Gains ``[κ1, κ2, κ3, κ4]`` per axis, shape (N, 4) (or (4,) for N = 1).
        dt: Control period T [s].
        dp_limit: Clamp on ``|Δp|`` [m] or [rad], scalar or (N,), finite > 0.
        dp_dot_limit: Clamp on ``|Δṗ|`` [m/s] or [rad/s], scalar or (N,), finite > 0.
        derivative: ``ḟ`` estimator settings when ``f_dot`` is not given: one config
            for all axes or one per axis (default :class:`DerivativeFilterConfig`).
        names: Optional axis names (for logs), N strings.

    Raises:
        ParameterError: Bad shapes or values, or gains whose controller is unstable in
            free space at ``dt`` (see :func:`free_space_stable`).
    """

    def __init__(
        self,
        kappa: ArrayLike,
        dt: float,
        dp_limit: ArrayLike,
        dp_dot_limit: ArrayLike,
        *,
        derivative: DerivativeFilterConfig | Sequence[DerivativeFilterConfig] | None = None,
        names: Sequence[str] | None = None,
    ) -> None:
        try:
            k = np.array(kappa, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ParameterError("kappa", kappa, "must be a (N, 4) array of reals") from exc
        if k.ndim == 1:
            k = k[None, :]
        if k.ndim != 2 or k.shape[1] != 4 or k.shape[0] < 1:
            raise ParameterError("kappa", kappa, "must have shape (N, 4) or (4,)")
        if not np.all(np.isfinite(k)):
            raise ParameterError("kappa", kappa, "must be finite")
        dt_f = float(dt) if isinstance(dt, int | float | np.integer | np.floating) else np.nan
        if isinstance(dt, bool) or not np.isfinite(dt_f) or dt_f <= 0.0:
            raise ParameterError("dt", dt, "must be finite and > 0 [s]")
        self.n = int(k.shape[0])
        self.dt = dt_f
        stable = free_space_stable(k, self.dt)
        if not np.all(stable):
            i = int(np.argmin(stable))
            raise ParameterError(
                f"kappa[{i}]",
                k[i].tolist(),
                f"the controller alone is unstable at dt={self.dt:g} s: need κ3 > 0, "
                "0 < κ4·dt < 2 and 2κ4·dt + κ3·dt² < 4",
            )
        self._kappa = k
        self._kappa.setflags(write=False)
        self.dp_limit = _vector("dp_limit", dp_limit, self.n)
        self.dp_dot_limit = _vector("dp_dot_limit", dp_dot_limit, self.n)
        for name, lim in (("dp_limit", self.dp_limit), ("dp_dot_limit", self.dp_dot_limit)):
            if not np.all(np.isfinite(lim)) or np.any(lim <= 0.0):
                raise ParameterError(name, lim.tolist(), "must be finite and > 0")
        if names is None:
            self.names: tuple[str, ...] = tuple(f"axis{i}" for i in range(self.n))
        else:
            self.names = tuple(str(s) for s in names)
            if len(self.names) != self.n:
                raise ParameterError("names", names, f"must hold {self.n} names")
        if derivative is None:
            derivative = DerivativeFilterConfig()
        if isinstance(derivative, DerivativeFilterConfig):
            configs = [derivative] * self.n
        elif isinstance(derivative, Sequence):
            configs = list(derivative)
        else:
            raise ParameterError("derivative", derivative, "must be DerivativeFilterConfig(s)")
        if len(configs) != self.n or not all(
            isinstance(c, DerivativeFilterConfig) for c in configs
        ):
            raise ParameterError("derivative", derivative, f"must be 1 or {self.n} configs")
        # ḟ and ḟ^d estimators stacked in one filter, one update per step: axes [0, N)
        # filter f, axes [N, 2N) filter f^d. A half whose rate is given is fed NaN, which
        # the filter rejects, leaving that half's state untouched.
        self._rate_filter = ForwardDifference.from_configs(configs * 2, self.dt)
        #: Gains the controller was built from (set by :meth:`from_axes`), else None.
        self.gains: tuple[Gains, ...] | None = None

        n = self.n
        # Held samples, rows f, f^d, ḟ, ḟ^d (NaN = no valid sample yet)
        self._held = np.full((4, n), np.nan)
        self._f, self._f_des, self._f_dot, self._f_dot_des = self._held
        self._staged = np.zeros((4, n))  # this step's inputs, same rows
        # Δp, Δṗ, Δp̈ (the state) and the law's parameters κ1..κ4, Δṗ_max, lower, upper
        self._state = np.zeros((3, n))
        self._dp, self._dp_dot, self._dp_ddot = self._state
        self._params = np.vstack((k.T, self.dp_dot_limit, -self.dp_limit, self.dp_limit))
        self._lower, self._upper = self._params[5], self._params[6]
        self._bad = np.zeros(n, dtype=bool)
        self._fault_count = np.zeros(n, dtype=np.int64)

    @classmethod
    def from_axes(
        cls,
        axes: Sequence[ComplianceAxisConfig],
        dt: float,
        names: Sequence[str] | None = None,
    ) -> ComplianceController:
        """Controller over ``len(axes)`` axes, each with its LQR gains (Eqs. (12)-(14)).

        Args:
            axes: One configuration per axis (e.g. ``[PRESETS["ankle_z"]] * 2``).
            dt: Control period T [s].
            names: Optional axis names.

        Returns:
            The controller; its :attr:`gains` holds the per-axis :class:`Gains`.
        """
        axes = list(axes)
        if not axes or not all(isinstance(a, ComplianceAxisConfig) for a in axes):
            raise ParameterError("axes", axes, "must be a non-empty list of ComplianceAxisConfig")
        gains = tuple(a.gains() for a in axes)
        ctrl = cls(
            np.stack([g.kappa for g in gains]),
            dt,
            [a.dp_limit for a in axes],
            [a.dp_dot_limit for a in axes],
            derivative=[a.derivative for a in axes],
            names=names,
        )
        ctrl.gains = gains
        return ctrl

    # ------------------------------------------------------------------ state
    @property
    def kappa(self) -> NDArray[np.float64]:
        """Gains, shape (N, 4) (read-only)."""
        return self._kappa

    @property
    def dp(self) -> NDArray[np.float64]:
        """Position offset ``Δp`` [m] or [rad], shape (N,) (a copy)."""
        return self._dp.copy()

    @property
    def dp_dot(self) -> NDArray[np.float64]:
        """Velocity offset ``Δṗ`` [m/s] or [rad/s], shape (N,) (a copy)."""
        return self._dp_dot.copy()

    @property
    def dp_ddot(self) -> NDArray[np.float64]:
        """Last acceleration ``Δp̈`` of Eq. (17) [m/s²] or [rad/s²], shape (N,) (a copy)."""
        return self._dp_ddot.copy()

    @property
    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Current ``(lower, upper)`` bounds of ``Δp``, each (N,) (copies)."""
        return self._lower.copy(), self._upper.copy()

    @property
    def fault(self) -> bool:
        """Whether any input sample was rejected since construction or :meth:`reset`."""
        return bool(self._fault_count.any())

    @property
    def fault_count(self) -> NDArray[np.int64]:
        """Number of steps with a rejected input (or a NaN Δp̈), per axis (a copy)."""
        return self._fault_count.copy()

    @property
    def last_fault(self) -> NDArray[np.bool_]:
        """Axes whose input was rejected at the last :meth:`step` (a copy)."""
        return self._bad.copy()

    def set_dp_bounds(self, lower: ArrayLike, upper: ArrayLike) -> None:
        """Replace the bounds of ``Δp`` for the next steps (e.g. a joint range).

        For an arm joint with range ``[q_min, q_max]`` and planned angle ``q^d`` use
        ``lower = q_min - q^d``, ``upper = q_max - q^d`` (intersected with ``±dp_limit``
        if you want both). ``Δp`` outside the new bounds is clamped at the next step.

        Args:
            lower: Lower bounds [m] or [rad], scalar or (N,), finite.
            upper: Upper bounds [m] or [rad], scalar or (N,), finite, ≥ ``lower``.
        """
        lo = _vector("lower", lower, self.n)
        hi = _vector("upper", upper, self.n)
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ParameterError("lower/upper", (lower, upper), "must be finite")
        if np.any(lo > hi):
            raise ParameterError("lower/upper", (lower, upper), "need lower <= upper")
        self._lower[:] = lo
        self._upper[:] = hi

    def set_state(self, dp: ArrayLike, dp_dot: ArrayLike) -> None:
        """Overwrite ``Δp`` and ``Δṗ`` (a constraint across axes applied by the caller).

        Args:
            dp: New ``Δp`` [m] or [rad], scalar or (N,), finite; clamped to the bounds.
            dp_dot: New ``Δṗ`` [m/s] or [rad/s], scalar or (N,), finite; clamped to
                ``±dp_dot_limit``.
        """
        x = _vector("dp", dp, self.n)
        v = _vector("dp_dot", dp_dot, self.n)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(v))):
            raise ParameterError("dp/dp_dot", (dp, dp_dot), "must be finite")
        np.clip(x, self._lower, self._upper, out=self._dp)
        np.clip(v, -self.dp_dot_limit, self.dp_dot_limit, out=self._dp_dot)

    def reset(self) -> None:
        """Zero ``Δp``, ``Δṗ``, forget held samples, filter history and faults (not bounds)."""
        for buf in (self._dp, self._dp_dot, self._dp_ddot):
            buf.fill(0.0)
        for buf in (self._f, self._f_des, self._f_dot, self._f_dot_des):
            buf.fill(np.nan)
        self._fault_count.fill(0)
        self._bad.fill(False)
        self._rate_filter.reset()

    # ------------------------------------------------------------------ step
    def _stage(self, name: str, row: int, value: ArrayLike) -> None:
        """Copy one input (scalar or (N,)) into its row of the staging buffer."""
        try:
            self._staged[row] = value
        except (TypeError, ValueError):
            raise ParameterError(
                name, value, f"must be a scalar or have shape ({self.n},)"
            ) from None

    def _estimate_rates(self, f_dot: bool, f_dot_des: bool) -> None:
        """Estimate ḟ (if ``f_dot``) and ḟ^d (if ``f_dot_des``) from the held f, f^d.

        One filter over 2N axes; a half whose rate is given is fed NaN, which the
        filter rejects, leaving that half's state untouched.
        """
        n, staged = self.n, self._staged
        forces = staged[:2]  # f, f^d; a rejected sample is replaced by the held one
        x = np.where(np.isfinite(forces), forces, self._held[:2]).reshape(2 * n)
        if not f_dot:
            x[:n] = np.nan
        if not f_dot_des:
            x[n:] = np.nan
        rates = self._rate_filter.update(x)
        if f_dot:
            staged[2] = rates[:n]
        if f_dot_des:
            staged[3] = rates[n:]

    def step(
        self,
        f: ArrayLike,
        f_des: ArrayLike,
        f_dot: ArrayLike | None = None,
        f_dot_des: ArrayLike | None = None,
        out: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """Advance one control period (Eqs. (16)-(17)) and return ``Δp``.

        Args:
            f: Measured force [N] or torque [N·m] on the robot, (N,) or scalar.
            f_des: Desired force ``f^d``, same units.
            f_dot: Measured/estimated ``ḟ`` [N/s] or [N·m/s]; if ``None`` it is
                estimated from ``f`` by the :class:`ForwardDifference` filter. Pass it
                at every step or never.
            f_dot_des: Desired ``ḟ^d``; if ``None`` estimated from ``f_des`` likewise.
            out: Optional (N,) array receiving ``Δp``.

        Returns:
            ``Δp`` [m] or [rad], shape (N,): ``out``, or a new array.
        """
        for row, (name, value) in enumerate(
            (("f", f), ("f_des", f_des), ("f_dot", f_dot), ("f_dot_des", f_dot_des))
        ):
            if value is not None:
                self._stage(name, row, value)
        if f_dot is None or f_dot_des is None:
            self._estimate_rates(f_dot is None, f_dot_des is None)
        compliance_step(self._staged, self._held, self._state, self._params, self.dt, self._bad)
        self._fault_count += self._bad
        if out is None:
            return self._dp.copy()
        out[...] = self._dp
        return out
