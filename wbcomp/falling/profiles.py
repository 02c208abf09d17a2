"""Scalar trajectories through via points: the quintic smoothstep and its profiles.

Used for the reduced fall models' inputs (leg length, flywheel angle), the protective
motion's blends and the fall controller's stages.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from ..exceptions import ParameterError

__all__ = ["ViaPointProfile", "smoothstep", "smoothstep_derivatives", "trapezoid"]

#: A scalar or an array of samples.
FloatOrArray = TypeVar("FloatOrArray", float, np.ndarray)


def smoothstep(s: FloatOrArray) -> FloatOrArray:
    """Quintic 10s³−15s⁴+6s⁵ of ``s`` clamped to [0, 1] (floats or arrays alike)."""
    sc = np.clip(s, 0.0, 1.0)
    return sc * sc * sc * (10.0 + sc * (-15.0 + 6.0 * sc))


def trapezoid(s: np.ndarray, ramp: float) -> np.ndarray:
    """Rest-to-rest step of ``s`` in [0, 1] with a trapezoidal rate (``s`` clamped).

    The rate ramps up linearly over ``s`` in [0, ``ramp``], is constant at ``1/(1 − ramp)``,
    and ramps down over the last ``ramp``; ``ramp`` in (0, 0.5].
    """
    if not 0.0 < ramp <= 0.5:
        raise ParameterError("ramp", ramp, "must be in (0, 0.5]")
    sc = np.clip(np.asarray(s, dtype=float), 0.0, 1.0)
    peak = 1.0 / (1.0 - ramp)
    start = 0.5 * peak * sc * sc / ramp
    end = 1.0 - 0.5 * peak * (1.0 - sc) ** 2 / ramp
    middle = peak * (sc - 0.5 * ramp)
    return np.where(sc < ramp, start, np.where(sc > 1.0 - ramp, end, middle))


def smoothstep_derivatives(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`smoothstep` of ``s`` with its 1st and 2nd derivatives (0 outside (0, 1))."""
    inside = (s > 0.0) & (s < 1.0)
    sc = np.clip(s, 0.0, 1.0)
    value = smoothstep(s)
    d1 = np.where(inside, 30.0 * (sc * sc) * (1.0 - sc) ** 2, 0.0)
    d2 = np.where(inside, 60.0 * sc * (1.0 - sc) * (1.0 - 2.0 * sc), 0.0)
    return value, d1, d2


@dataclass(frozen=True)
class ViaPointProfile:
    """A scalar trajectory through via points joined by quintic smoothsteps.

    The value starts at ``start`` at t = 0 and moves to ``values[i]`` during the i-th
    segment, of duration ``durations[i]``; velocity and acceleration vanish at every via
    point, so the profile never leaves the range of its via points (bounds on the via
    points bound the whole trajectory). After the last segment it holds.

    Attributes:
        start: value at t = 0 (unit of the profiled quantity, [m] or [rad]).
        values: via-point values, one per segment.
        durations: [s] segment durations (> 0).
    """

    start: float
    values: tuple[float, ...]
    durations: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.values) != len(self.durations):
            raise ParameterError("durations", self.durations, "needs one duration per value")
        for d in self.durations:
            if not (math.isfinite(d) and d > 0.0):
                raise ParameterError("durations", self.durations, "must all be finite and > 0")

    @classmethod
    def constant(cls, value: float) -> ViaPointProfile:
        """A profile that stays at ``value``."""
        return cls(float(value), (), ())

    @property
    def end_time(self) -> float:
        """[s] time of the last via point."""
        return float(sum(self.durations))

    def at(self, t: float) -> tuple[float, float, float]:
        """Value, first and second time derivative at one time ``t`` [s] (scalar fast path)."""
        value, d1, d2 = self.start, 0.0, 0.0
        t0 = 0.0
        previous = self.start
        for target, duration in zip(self.values, self.durations, strict=True):
            s = (t - t0) / duration
            delta = target - previous
            if s >= 1.0:
                value += delta
            elif s > 0.0:
                s2 = s * s
                value += delta * s2 * s * (10.0 + s * (-15.0 + 6.0 * s))
                d1 += delta * 30.0 * s2 * (1.0 - s) ** 2 / duration
                d2 += delta * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (duration * duration)
            else:
                break
            previous = target
            t0 += duration
        return value, d1, d2

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, first and second time derivative at times ``t`` [s] (vectorised)."""
        t = np.asarray(t, dtype=float)
        value = np.full(t.shape, self.start)
        d1 = np.zeros(t.shape)
        d2 = np.zeros(t.shape)
        t0 = 0.0
        previous = self.start
        for target, duration in zip(self.values, self.durations, strict=True):
            s, ds, dds = smoothstep_derivatives((t - t0) / duration)
            delta = target - previous
            value = value + delta * s
            d1 = d1 + delta * ds / duration
            d2 = d2 + delta * dds / (duration * duration)
            previous = target
            t0 += duration
        return value, d1, d2
