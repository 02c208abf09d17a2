"""Torso posture feedback and the Eq. (19) distribution of its torque between the ankles.

The paper modifies the desired ankle torques by Δτ_r^d, Δτ_p^d from "a posture feedback
controller based on inverted pendulum" (its ref. [15]) to keep the upper body upright. Here it
is approximated by a PD law on the torso roll/pitch error, the restoring torque an inverted
pendulum needs about the ankles::

    Δτ^d_i = -(kp_i (θ_i - θ_i^d) + kd_i (θ̇_i - θ̇_i^d)),   i ∈ {r, p},

clamped to ``torque_limit``. Sign convention (as in :mod:`wbcomp.walking.wrench`): torques
are exerted by the ground on the feet about the sole-frame x (roll) and y (pitch) axes; a
torso pitched forward (θ_p > 0 about +y) needs the CoP to move forward, i.e. a more negative
pitch torque, hence the minus sign (same for roll).

:func:`distribute_torque` then splits Δτ^d between the feet in proportion to the *measured*
vertical forces, Eq. (19).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..exceptions import ParameterError
from .config import PostureConfig


class PostureOutput(NamedTuple):
    """Result of one posture-feedback update.

    Attributes:
        delta_tau: Torque modification [Δτ_r^d, Δτ_p^d] [N·m].
        saturated: True if ``torque_limit`` clamped an axis.
        fault: True if an input was non-finite (the last valid one was used).
    """

    delta_tau: np.ndarray
    saturated: bool
    fault: bool


class PostureFeedback:
    """PD posture feedback on torso roll and pitch (approximation of the paper's ref. [15]).

    Non-finite inputs are rejected: that entry uses its last valid value (zero before the
    first one), the axis' :attr:`fault_count` increases, the output's ``fault`` flag is set
    and :attr:`fault` latches until :meth:`reset`.

    Args:
        config: Gains and limits.
    """

    def __init__(self, config: PostureConfig | None = None) -> None:
        self.config = config if config is not None else PostureConfig()
        c = self.config
        self._kp = np.array([c.kp_roll, c.kp_pitch])
        self._kd = np.array([c.kd_roll, c.kd_pitch])
        self._gains = (float(c.kp_roll), float(c.kp_pitch), float(c.kd_roll), float(c.kd_pitch))
        self._limit = float(c.torque_limit)
        self._last = np.zeros((2, 2))
        self._fault_count = np.zeros(2, dtype=np.int64)

    @property
    def fault(self) -> bool:
        """Whether any input was rejected since construction or :meth:`reset`."""
        return bool(self._fault_count.any())

    @property
    def fault_count(self) -> np.ndarray:
        """Number of updates with a rejected input, per axis [roll, pitch] (copy)."""
        return self._fault_count.copy()

    def reset(self) -> None:
        """Forget the held inputs and the fault counts."""
        self._last[:] = 0.0
        self._fault_count[:] = 0

    def update(self, tilt_error: np.ndarray, rate_error: np.ndarray) -> PostureOutput:
        """Torque modification from the torso orientation error.

        Args:
            tilt_error: Measured minus desired torso [roll, pitch], shape (2,) [rad].
            rate_error: Measured minus desired torso [roll rate, pitch rate], (2,) [rad/s].

        Returns:
            Δτ^d = [Δτ_r^d, Δτ_p^d] [N·m] and status flags.

        Raises:
            ParameterError: Wrong input shape.
        """
        if (
            type(tilt_error) is np.ndarray
            and type(rate_error) is np.ndarray
            and tilt_error.shape == rate_error.shape == (2,)
            and tilt_error.dtype == rate_error.dtype == np.float64
        ):  # the control tick: the finite case on Python floats (same operations)
            (t_roll, t_pitch), (r_roll, r_pitch) = tilt_error.tolist(), rate_error.tolist()
            if (
                math.isfinite(t_roll)
                and math.isfinite(t_pitch)
                and math.isfinite(r_roll)
                and math.isfinite(r_pitch)
            ):
                last = self._last
                last[0] = tilt_error
                last[1] = rate_error
                return self._law(t_roll, t_pitch, r_roll, r_pitch, False)
        e = np.array((tilt_error, rate_error), dtype=float)
        if e.shape != (2, 2):
            raise ParameterError("tilt_error/rate_error", e.shape, "must both have shape (2,)")
        fault = np.count_nonzero(np.isfinite(e)) != 4
        if fault:
            ok = np.isfinite(e)
            e = np.where(ok, e, self._last)
            self._fault_count += ~ok.all(axis=0)
        self._last[:] = e
        # Two axes: scalar arithmetic (a numpy call on a 2-vector costs more than its maths).
        (t_roll, t_pitch), (r_roll, r_pitch) = e.tolist()
        return self._law(t_roll, t_pitch, r_roll, r_pitch, fault)

    def _law(
        self, t_roll: float, t_pitch: float, r_roll: float, r_pitch: float, fault: bool
    ) -> PostureOutput:
        """Δτ^d = -(kp e + kd ė) per axis on floats [N·m], clamped to the limit."""
        kp_roll, kp_pitch, kd_roll, kd_pitch = self._gains
        tau_roll = -(kp_roll * t_roll + kd_roll * r_roll)
        tau_pitch = -(kp_pitch * t_pitch + kd_pitch * r_pitch)
        lim = self._limit
        saturated = abs(tau_roll) > lim or abs(tau_pitch) > lim
        tau = np.array((tau_roll, tau_pitch))
        if saturated:
            np.clip(tau, -lim, lim, out=tau)
        return PostureOutput(tau, saturated, fault)


def left_share(fz_left: float, fz_right: float, min_total_force: float) -> float:
    """The left foot's share ``f_zL / (f_zL + f_zR)`` of Eq. (19), on Python floats.

    The law of :func:`distribute_torque` for one pair of feet (``min_total_force`` is not
    validated here): negative or non-finite forces count as 0, and below
    ``min_total_force`` [N] in total the share is 0.5. The right share is ``1 - left``,
    applied as ``Δτ - left · Δτ`` so that the two parts sum to ``Δτ``.
    """
    fz_l = fz_left if 0.0 < fz_left < math.inf else 0.0  # NaN, inf, <= 0 count as 0
    fz_r = fz_right if 0.0 < fz_right < math.inf else 0.0
    sum_fz = fz_l + fz_r
    return fz_l / max(sum_fz, min_total_force) if sum_fz >= min_total_force else 0.5


def distribute_torque(
    delta_tau: np.ndarray,
    fz_left: np.ndarray | float,
    fz_right: np.ndarray | float,
    min_total_force: float = 10.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Split Δτ^d between the ankles by the measured vertical forces, Eq. (19).

    Δτ_{i,L}^d = f_zL / (f_zL + f_zR) Δτ_i^d and Δτ_{i,R}^d = f_zR / (f_zL + f_zR) Δτ_i^d.
    Negative or non-finite forces count as 0 (a foot cannot pull); if the clipped total is
    below ``min_total_force`` (robot lifted, both feet unloaded) the split is half-half.
    The two parts always sum to ``delta_tau``. Broadcasts over leading axes.

    Args:
        delta_tau: Torque modification, shape (..., k) (usually k = 2: roll, pitch) [N·m].
        fz_left: Measured vertical force on the left foot, shape (...) or scalar [N].
        fz_right: Measured vertical force on the right foot, shape (...) or scalar [N].
        min_total_force: Total force below which the split is even [N] (> 0).

    Returns:
        (left, right) torque modifications, each shaped like ``delta_tau`` [N·m].

    Raises:
        ParameterError: Non-positive ``min_total_force``.
    """
    if isinstance(min_total_force, float | int):
        valid = math.isfinite(min_total_force) and min_total_force > 0
    else:
        valid = bool(np.isfinite(min_total_force)) and min_total_force > 0
    if not valid:
        raise ParameterError("min_total_force", min_total_force, "must be finite and > 0 [N]")
    tau = np.asarray(delta_tau, dtype=float)
    if isinstance(fz_left, float) and isinstance(fz_right, float) and tau.ndim >= 1:
        # One pair of feet (the control tick): the same law on Python floats.
        left_tau = left_share(float(fz_left), float(fz_right), min_total_force) * tau
        return left_tau, tau - left_tau
    fl = np.asarray(fz_left, dtype=float)
    fr = np.asarray(fz_right, dtype=float)
    fl = np.where(np.isfinite(fl) & (fl > 0.0), fl, 0.0)
    fr = np.where(np.isfinite(fr) & (fr > 0.0), fr, 0.0)
    total = fl + fr
    share = np.where(total >= min_total_force, fl / np.maximum(total, min_total_force), 0.5)
    left = share[..., None] * tau
    return left, tau - left
