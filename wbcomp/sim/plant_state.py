"""The state accessors both simulated plants share (built-in and MuJoCo)."""

from __future__ import annotations

import numpy as np


class PlantState:
    """Time, configuration, contact bodies and saturation of a simulated plant.

    A plant keeps ``dt`` [s], the period count ``_k``, its configuration ``_q`` (nq,) and
    velocity ``_v`` (nv,) in Pinocchio's convention (base twist in the base frame), its
    contact body names ``_body_names`` and the (n_joints,) bool ``_saturated``.
    """

    dt: float
    _k: int
    _q: np.ndarray
    _v: np.ndarray
    _body_names: tuple[str, ...]
    _saturated: np.ndarray

    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return self._k * self.dt

    @property
    def q(self) -> np.ndarray:
        """Current configuration (nq,) (a copy)."""
        return self._q.copy()

    @property
    def v(self) -> np.ndarray:
        """Current velocity (nv,): base twist in the base frame, then joint rates (a copy)."""
        return self._v.copy()

    @property
    def body_names(self) -> tuple[str, ...]:
        """Contact body names, in the order of the per-body outputs."""
        return self._body_names

    @property
    def saturated(self) -> np.ndarray:
        """(n_joints,) joints whose torque limit was reached since the last reset."""
        return self._saturated.copy()
