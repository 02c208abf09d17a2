"""The 3-element viscoelastic model of the paper (Sec. II-A, Fig. 2, Eqs. (1)-(7)).

A parallel spring ``k1`` and damper ``b`` in series with a spring ``k2`` (a Hill-type
muscle model). ``f`` is the external force acting on the model, ``p`` its total strain
(displacement) and ``σ = -f`` its internal stress (Eq. (2)), so a compressed model
(``p > 0`` along the axis) gives a restoring ``f < 0``:

    f + b/(k1 + k2) ḟ = -k1 k2/(k1 + k2) p - k2 b/(k1 + k2) ṗ        (Eq. (5))

In the applications ``p`` is the position of the robot's end point along the axis
(foot height, joint angle) and ``f`` the force/torque the environment exerts on it
along the same axis: pushing into the environment (``p`` decreasing) raises ``f``.
The same class serves linear axes (force [N], position [m], stiffness [N/m],
viscosity [N·s/m]) and angular axes (torque [N·m], angle [rad], stiffness
[N·m/rad], viscosity [N·m·s/rad]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..exceptions import ParameterError


def _positive_finite(name: str, value: object) -> float:
    """Return ``value`` as a float, or raise :class:`ParameterError` unless finite and > 0."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterError(name, value, "must be a real number")
    out = float(value)
    if not math.isfinite(out) or out <= 0.0:
        raise ParameterError(name, value, "must be finite and > 0")
    return out


@dataclass(frozen=True)
class ViscoelasticModel:
    """Three-element viscoelastic model: (``k1`` ∥ ``b``) in series with ``k2``.

    Attributes:
        k1: Parallel stiffness [N/m] or [N·m/rad].
        k2: Series stiffness [N/m] or [N·m/rad].
        b: Parallel viscosity [N·s/m] or [N·m·s/rad].

    Raises:
        ParameterError: If a parameter is not finite and > 0.
    """

    k1: float
    k2: float
    b: float

    def __post_init__(self) -> None:
        for name in ("k1", "k2", "b"):
            object.__setattr__(self, name, _positive_finite(name, getattr(self, name)))

    @property
    def static_stiffness(self) -> float:
        """Stiffness at rest, ``k1 k2 / (k1 + k2)`` [N/m] or [N·m/rad] (Eq. (5), ṗ = ḟ = 0)."""
        return self.k1 * self.k2 / (self.k1 + self.k2)

    @property
    def relaxation_rate(self) -> float:
        """Rate ``(k1 + k2) / b`` [1/s] of the force relaxation (diagonal of Eq. (7)).

        ``-relaxation_rate`` is an eigenvalue of ``A`` that no state feedback can move:
        the combination of states of Eq. (5) (the constitutive relation's residual) is
        not controllable from ``p̈``, so it is a closed-loop pole of every controller.
        """
        return (self.k1 + self.k2) / self.b

    def state_space(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """State-space matrices of Eq. (7).

        State ``x = [f, ḟ, p, ṗ]``, input ``u = p̈``, ``ẋ = A x + B u``.

        Returns:
            ``(A, B)`` with shapes (4, 4) and (4, 1).
        """
        k1, k2, b = self.k1, self.k2, self.b
        a = (k1 + k2) / b
        c = k1 * k2 / b
        A = np.array(
            [
                [-a, 0.0, -c, -k2],
                [0.0, -a, 0.0, -c],
                [0.0, 0.0, 0.0, 1.0],
                [0.0, 0.0, 0.0, 0.0],
            ]
        )
        B = np.array([[0.0], [-k2], [0.0], [1.0]])
        return A, B

    def force_rate(self, f: ArrayLike, p: ArrayLike, p_dot: ArrayLike) -> NDArray[np.float64]:
        """Force derivative of Eq. (6), first line: ``ḟ = -(k1+k2)/b f - k1 k2/b p - k2 ṗ``.

        Vectorised (broadcasts its arguments); useful to simulate the model as an
        environment driven by a position trajectory.

        Args:
            f: External force [N] or torque [N·m].
            p: Displacement [m] or angle [rad].
            p_dot: Velocity [m/s] or angular velocity [rad/s].

        Returns:
            ``ḟ`` [N/s] or [N·m/s].
        """
        k1, k2, b = self.k1, self.k2, self.b
        out: NDArray[np.float64] = (
            -(k1 + k2) / b * np.asarray(f, dtype=float)
            - k1 * k2 / b * np.asarray(p, dtype=float)
            - k2 * np.asarray(p_dot, dtype=float)
        )
        return out

    def transfer_function(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Transfer function ``f(s)/p(s)`` of Eq. (5).

        ``f(s)/p(s) = -(k2 b s + k1 k2) / (b s + k1 + k2)``.

        Returns:
            ``(num, den)`` polynomial coefficients, highest power first (the
            ``scipy.signal`` convention).
        """
        num = np.array([-self.k2 * self.b, -self.k1 * self.k2])
        den = np.array([self.b, self.k1 + self.k2])
        return num, den

    def frequency_response(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """Complex gain ``f(jω)/p(jω)`` of Eq. (5).

        Args:
            omega: Angular frequencies [rad/s] (any shape).

        Returns:
            Complex array of the shape of ``omega`` [N/m] or [N·m/rad].
        """
        s = 1j * np.asarray(omega, dtype=float)
        num, den = self.transfer_function()
        return np.asarray(np.polyval(num, s) / np.polyval(den, s), dtype=np.complex128)
