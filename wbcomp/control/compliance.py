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
- All work happens in preallocated (N,) buffers, without a Python loop per axis.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..exceptions import ParameterError

try:  # numpy's C count_nonzero without the ~0.3 µs Python wrapper of np.count_nonzero
    from numpy._core._multiarray_umath import count_nonzero as _count_nonzero
except ImportError:  # pragma: no cover - other numpy versions
    _count_nonzero = np.count_nonzero
from ._kernels import compliance_step as _step_kernel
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
        self._scalar_dt()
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
        self._k1, self._k2, self._k3, self._k4 = (np.ascontiguousarray(k[:, j]) for j in range(4))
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
        self._rate_in = np.zeros(2 * self.n)
        #: Gains the controller was built from (set by :meth:`from_axes`), else None.
        self.gains: tuple[Gains, ...] | None = None

        n = self.n
        self._lower = -self.dp_limit
        self._upper = self.dp_limit.copy()
        self._dp_dot_low = -self.dp_dot_limit
        # Held samples, rows f, f^d, ḟ, ḟ^d (NaN = no valid sample yet), and a staging
        # buffer of the same layout for the inputs of the current step.
        self._held = np.full((4, n), np.nan)
        self._f, self._f_des, self._f_dot, self._f_dot_des = self._held
        self._stage = np.zeros((4, n))
        # Eq. (17) operands, rows e1 = f - f^d, e2 = ḟ - ḟ^d, Δp, Δṗ (the state lives
        # here), and the gains laid out alike: Δp̈ = -Σ_rows gains * operands.
        self._ops = np.zeros((4, n))
        # Fixed views of those buffers for the fast path (made once, not per step)
        self._held_meas = self._held[0::2]  # f, ḟ
        self._held_des = self._held[1::2]  # f^d, ḟ^d
        self._held_forces = self._held[:2].reshape(2 * n)  # f then f^d, the filter input
        self._held_rates = self._held[2:]
        self._errors = self._ops[:2]  # e1, e2
        self._e1, self._e2, self._dp, self._dp_dot = self._ops
        self._gain_rows = np.ascontiguousarray(k.T)
        self._prod = np.zeros((4, n))
        self._dp_ddot = np.zeros(n)
        self._tmp = np.zeros(n)
        self._ok = np.zeros(n, dtype=bool)
        self._bad = np.zeros(n, dtype=bool)
        self._bad_set = False  # whether _bad may hold a True (saves the fill and the test)
        self._mask = np.zeros(n, dtype=bool)
        self._shapes = ((), (n,))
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

    def reset(self) -> None:
        """Zero ``Δp``, ``Δṗ``, forget held samples, filter history and faults (not bounds)."""
        for buf in (self._dp, self._dp_dot, self._dp_ddot):
            buf.fill(0.0)
        for buf in (self._f, self._f_des, self._f_dot, self._f_dot_des):
            buf.fill(np.nan)
        self._fault_count.fill(0)
        self._bad.fill(False)
        self._bad_set = False
        self._rate_filter.reset()

    # ------------------------------------------------------------------ step
    def _scalar_dt(self) -> NDArray[np.float64]:
        """``self.dt`` as a 0-d array, refreshed if ``dt`` was reassigned.

        ``x * dt`` with it is the same product as with the float, ~0.3 µs less dispatch.
        """
        self._dt_src = self.dt
        self._dt0: NDArray[np.float64] = np.array(self.dt)
        return self._dt0

    def _hold(self, name: str, value: ArrayLike, held: NDArray[np.float64]) -> None:
        """Copy the finite entries of ``value`` into ``held``; flag the others."""
        x = np.asarray(value, dtype=float)
        if x.shape not in ((), (self.n,)):
            raise ParameterError(name, value, f"must be a scalar or have shape ({self.n},)")
        np.isfinite(x, out=self._ok)
        np.copyto(held, x, where=self._ok)
        np.logical_not(self._ok, out=self._ok)
        self._bad |= self._ok
        self._bad_set = True

    def _staged(
        self,
        f: ArrayLike,
        f_des: ArrayLike,
        f_dot: ArrayLike | None,
        f_dot_des: ArrayLike | None,
    ) -> bool:
        """Copy the inputs into the staging buffer if they are plain and all finite.

        Plain: a Python/NumPy float or int, or a float64 array of shape () or (N,) (what
        :meth:`_hold` accepts without conversion). An input left to the estimator
        (``None``) stages as 0. False sends the step down the checked per-input path.
        """
        stage = self._stage
        for row, value in enumerate((f, f_des, f_dot, f_dot_des)):
            if value is None:
                stage[row] = 0.0
            elif isinstance(value, np.ndarray):
                if value.dtype != np.float64 or value.shape not in self._shapes:
                    return False
                stage[row] = value
            elif isinstance(value, float | int):
                stage[row] = value
            else:
                return False
        # (count_nonzero is the cheap any/all test on small arrays, here and below)
        return _count_nonzero(np.isfinite(stage)) == stage.size

    def _estimate_rates(self, f_dot: bool, f_dot_des: bool, *, finite: bool) -> None:
        """Estimate ḟ (if ``f_dot``) and ḟ^d (if ``f_dot_des``) from the held f, f^d.

        ``finite=True`` promises that the held f and f^d are finite.
        """
        n, held = self.n, self._held
        if f_dot and f_dot_des:  # rows f, f^d of the holds are the filter input as is
            rates = self._rate_filter._update(self._held_forces, finite=finite)
            self._held_rates[...] = rates.reshape(2, n)
        elif f_dot or f_dot_des:
            x = self._rate_in
            x[:n] = held[0] if f_dot else np.nan
            x[n:] = held[1] if f_dot_des else np.nan
            rates = self._rate_filter._update(x, finite=False)
            if f_dot:
                held[2] = rates[:n]
            else:
                held[3] = rates[n:]

    def _compiled_step(
        self,
        f: np.ndarray,
        f_des: np.ndarray,
        f_dot: np.ndarray,
        f_dot_des: np.ndarray,
        out: NDArray[np.float64] | None,
    ) -> NDArray[np.float64] | None:
        """The compiled Eq. (16)-(17) step on float64 (N,) inputs; ``None``: not finite.

        The numpy fast path's operations (``None`` when an input is not finite: the
        caller then takes the numpy path, which handles it).
        """
        if _step_kernel is None:  # (the callers checked it)
            return None
        faults = _step_kernel(
            f,
            f_des,
            f_dot,
            f_dot_des,
            self._held,
            self._ops,
            self._gain_rows,
            self._dp_ddot,
            self.dt,
            self._dp_dot_low,
            self.dp_dot_limit,
            self._lower,
            self._upper,
            self._bad,
            self._fault_count,
        )
        if faults < 0:
            return None
        self._bad_set = faults > 0
        dp = self._dp
        if out is None:
            return dp.copy()
        out[...] = dp
        return out

    def step(
        self,
        f: ArrayLike,
        f_des: ArrayLike,
        f_dot: ArrayLike | None = None,
        f_dot_des: ArrayLike | None = None,
        out: NDArray[np.float64] | None = None,
    ) -> NDArray[np.float64]:
        """Advance one control period and return ``Δp``.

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
        bad = self._bad
        if self._bad_set:
            bad.fill(False)
            self._bad_set = False
        if (
            _step_kernel is not None
            and type(f) is np.ndarray
            and type(f_des) is np.ndarray
            and type(f_dot) is np.ndarray
            and type(f_dot_des) is np.ndarray
            and f.dtype == f_des.dtype == f_dot.dtype == f_dot_des.dtype == np.float64
            and f.shape == f_des.shape == f_dot.shape == f_dot_des.shape == (self.n,)
        ):
            # compiled fast path (all four inputs given as float64 (N,) arrays): the
            # numpy fast path's operations below; -1 = an input is not finite, go there
            done = self._compiled_step(f, f_des, f_dot, f_dot_des, out)
            if done is not None:
                return done
        if (
            _step_kernel is not None
            and f_dot is None
            and f_dot_des is None
            and self._rate_filter._all_init
            and type(f) is np.ndarray
            and type(f_des) is np.ndarray
            and f.dtype == f_des.dtype == np.float64
            and f.shape == f_des.shape == (self.n,)
            and math.isfinite(np.add.reduce(f))
            and math.isfinite(np.add.reduce(f_des))
        ):
            # compiled, rates estimated: the numpy fast path's holds and filter update,
            # then Eq. (17) on the held rows (finite: the filter clamps its rates)
            held = self._held
            held[0] = f
            held[1] = f_des
            rates = self._rate_filter._update_compiled(self._held_forces)
            if rates is not None:
                self._held_rates[...] = rates.reshape(2, self.n)
                done = self._compiled_step(held[0], held[1], held[2], held[3], out)
                if done is not None:
                    return done
        with np.errstate(over="ignore", invalid="ignore"):
            if self._staged(f, f_des, f_dot, f_dot_des):
                # Fast path: all inputs finite, staged in one buffer, taken as they are.
                self._held[...] = self._stage
                self._estimate_rates(f_dot is None, f_dot_des is None, finite=True)
                np.subtract(self._held_meas, self._held_des, out=self._errors)  # e1, e2
            else:
                self._hold("f", f, self._f)
                self._hold("f_des", f_des, self._f_des)
                if f_dot is not None:
                    self._hold("f_dot", f_dot, self._f_dot)
                if f_dot_des is not None:
                    self._hold("f_dot_des", f_dot_des, self._f_dot_des)
                self._estimate_rates(f_dot is None, f_dot_des is None, finite=False)
                e1, e2, mask = self._e1, self._e2, self._mask
                np.subtract(self._f, self._f_des, out=e1)
                np.subtract(self._f_dot, self._f_dot_des, out=e2)
                # no valid sample yet -> no error (NaN only from the NaN-initialised holds)
                np.isnan(e1, out=mask)
                np.copyto(e1, 0.0, where=mask)
                np.isnan(e2, out=mask)
                np.copyto(e2, 0.0, where=mask)

            # Eq. (17): Δp̈ = -(κ1 e1 + κ2 e2 + κ3 Δp + κ4 Δṗ), summed in this order
            acc, tmp, mask = self._dp_ddot, self._tmp, self._mask
            dp, dp_dot = self._dp, self._dp_dot
            np.multiply(self._gain_rows, self._ops, out=self._prod)
            np.add.reduce(self._prod, axis=0, out=acc)
            np.negative(acc, out=acc)
            # Overflowing (finite) inputs give ±inf or inf - inf = NaN: a fault, no push.
            # (A finite sum means every entry is finite: the per-entry test only if not.)
            if not math.isfinite(np.add.reduce(acc)):
                np.isfinite(acc, out=mask)
                np.logical_not(mask, out=mask)
                if _count_nonzero(mask):
                    np.copyto(acc, 0.0, where=mask)
                    bad |= mask
                    self._bad_set = True

            # Eq. (16) with velocity clamp
            dt = self._dt0 if self._dt_src == self.dt else self._scalar_dt()
            np.multiply(acc, dt, out=tmp)
            dp_dot += tmp
            np.maximum(dp_dot, self._dp_dot_low, out=dp_dot)
            np.minimum(dp_dot, self.dp_dot_limit, out=dp_dot)
            np.multiply(dp_dot, dt, out=tmp)
            dp += tmp
            # position bounds with anti-windup
            np.greater_equal(dp, self._upper, out=mask)
            if _count_nonzero(mask):
                np.copyto(dp, self._upper, where=mask)
                np.minimum(dp_dot, 0.0, out=dp_dot, where=mask)
            np.less_equal(dp, self._lower, out=mask)
            if _count_nonzero(mask):
                np.copyto(dp, self._lower, where=mask)
                np.maximum(dp_dot, 0.0, out=dp_dot, where=mask)

        if self._bad_set and _count_nonzero(bad):
            self._fault_count += bad
        if out is None:
            return dp.copy()
        out[...] = dp
        return out
