"""The state estimator's algebra after its Pinocchio calls, as one law on scalars.

:class:`~wbcomp.walking.estimator.StateEstimator` gathers the frames of a tick in one array
and hands it here with the sensor readings; :func:`estimate_state` writes every estimate
into one output array (the :class:`~wbcomp.walking.estimator.StateEstimate` fields are views
of it). Plain Python on scalars, compiled by numba when it is installed (``njit``: no
fast-math, numpy's error model) and run as it is otherwise: one implementation. Its helpers
live in this file, so numba's cache, keyed on this file, cannot go stale.

Row layouts (every row a 3-vector):

* ``frames`` (21, 3), base frame with the base at rest at the identity: 0-1 the sole
  positions, 2-3 the F/T sensor positions, 4-5 the sole velocities, 6 the CoM, 7 its
  velocity, 8 the IMU's angular velocity, 9-11 and 12-14 the sole rotations, 15-17 the
  IMU rotation, 18-20 the torso rotation [m, m/s, rad/s, -].
* ``sensors`` (8, 3): 0-2 ``R_world_imu``, 3 the gyroscope (IMU frame) [rad/s], 4-5 the
  F/T forces [N], 6-7 the F/T torques [N·m], in the sole axes.
* ``out`` (19, 3): 0-2 ``R_world_base``, 3-4 the wrenches ``[f_z, τ_x, τ_y]``, 5-6 the
  CoPs, 7-8 the sole positions, 9 the CoM, 10 its velocity, 11 the DCM, 12 the ZMP, 13
  the VRP, 14 the base position, 15 the anchor weights, 16 the tilt, 17 the tilt rate,
  18 the sole yaws (the last four in their first two entries).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

try:
    import numba
except ImportError:  # pragma: no cover - numba is optional
    numba = None  # type: ignore[assignment]

__all__ = ["OUT_ROWS", "estimate_state", "estimate_state_reference"]

#: Rows of the output array of :func:`estimate_state`.
OUT_ROWS = 19

_JIT = numba is not None and not getattr(numba.config, "DISABLE_JIT", False)


def _helper(fn: Callable[..., Any]) -> Any:
    """A helper of the law, inlined into it when compiled."""
    return numba.njit(inline="always", error_model="numpy")(fn) if _JIT else fn


@_helper
def _mul(A: Any, a: int, v0: float, v1: float, v2: float) -> tuple[float, float, float]:
    """``M v`` for the 3x3 ``M`` in rows ``a..a+2`` of ``A``."""
    return (
        A[a, 0] * v0 + A[a, 1] * v1 + A[a, 2] * v2,
        A[a + 1, 0] * v0 + A[a + 1, 1] * v1 + A[a + 1, 2] * v2,
        A[a + 2, 0] * v0 + A[a + 2, 1] * v1 + A[a + 2, 2] * v2,
    )


@_helper
def _wrenches(sensors: Any, lever: Any, out: Any) -> None:
    """``[f_z, τ_x, τ_y]`` per foot about the torque reference: ``τ + r × f``."""
    for i in range(2):
        fx, fy, fz = sensors[4 + i, 0], sensors[4 + i, 1], sensors[4 + i, 2]
        rx, ry, rz = lever[i, 0], lever[i, 1], lever[i, 2]
        out[3 + i, 0] = fz
        out[3 + i, 1] = sensors[6 + i, 0] + (ry * fz - rz * fy)
        out[3 + i, 2] = sensors[6 + i, 1] + (rz * fx - rx * fz)


@_helper
def _weights(f0: float, f1: float, planned: Any, contact_force: float) -> tuple[float, float]:
    """Anchor weights: the feet's vertical forces, else the planned contacts."""
    w0, w1 = max(f0, 0.0), max(f1, 0.0)
    if w0 + w1 >= contact_force:
        return w0 / (w0 + w1), w1 / (w0 + w1)
    n = planned[0] + planned[1]
    if n == 0.0:
        return 0.5, 0.5
    return planned[0] / n, planned[1] / n


@_helper
def _cop(frames: Any, sensors: Any, i: int, d: float, out: Any) -> None:
    """CoP of foot ``i`` on its sole plane, ``d`` below the sensor, in the world [m]."""
    fx, fy, fz = sensors[4 + i, 0], sensors[4 + i, 1], sensors[4 + i, 2]
    tx, ty = sensors[6 + i, 0], sensors[6 + i, 1]
    l0, l1, l2 = _mul(frames, 9 + 3 * i, (-ty - d * fx) / fz, (tx - d * fy) / fz, -d)
    g0 = frames[2 + i, 0] + l0
    g1 = frames[2 + i, 1] + l1
    g2 = frames[2 + i, 2] + l2
    c0, c1, c2 = _mul(out, 0, g0, g1, g2)
    out[5 + i, 0] = out[14, 0] + c0
    out[5 + i, 1] = out[14, 1] + c1
    out[5 + i, 2] = out[14, 2] + c2


@_helper
def _tilt(frames: Any, sensors: Any, out: Any, w0: float, w1: float) -> None:
    """Torso roll/pitch in the heading frame and their rates (``w0, w1`` world ω x, y)."""
    r00, r10, r20 = _mul(out, 0, frames[18, 0], frames[19, 0], frames[20, 0])
    _, _, r21 = _mul(out, 0, frames[18, 1], frames[19, 1], frames[20, 1])
    _, _, r22 = _mul(out, 0, frames[18, 2], frames[19, 2], frames[20, 2])
    yaw = math.atan2(r10, r00)
    cy, sy = math.cos(yaw), math.sin(yaw)
    out[16, 0] = math.atan2(r21, r22)
    out[16, 1] = math.atan2(-r20, math.sqrt(r21 * r21 + r22 * r22))
    out[17, 0] = cy * w0 + sy * w1
    out[17, 1] = -sy * w0 + cy * w1


def _estimate_state(
    frames: Any,
    sensors: Any,
    feet: Any,
    planned: Any,
    lever: Any,
    params: Any,
    out: Any,
    loaded: Any,
) -> float:
    """One tick of the estimate (see the module docstring and the estimator's).

    Args:
        frames: (21, 3) the kinematics of the tick.
        sensors: (8, 3) IMU and F/T readings.
        feet: (2, 3) sole centres where the plan puts them [m].
        planned: (2,) planned contacts as 0/1.
        lever: (2, 3) F/T sensor positions relative to the torque reference [m].
        params: ``[contact_force, support_force, b, com_height, d_left, d_right]`` [N, N,
            s, m, m, m] (``d``: the sensor heights above the soles).
        out: (19, 3) receives the estimate.
        loaded: (2,) bool, receives the feet above ``contact_force``.

    Returns:
        The total vertical force [N].
    """
    for i in range(3):  # R_world_base = R_world_imu R_base_imuᵀ
        for j in range(3):
            out[i, j] = sensors[i, 0] * frames[15 + j, 0] + sensors[i, 1] * frames[15 + j, 1]
            out[i, j] += sensors[i, 2] * frames[15 + j, 2]
    _wrenches(sensors, lever, out)
    f0, f1 = out[3, 0], out[4, 0]
    loaded[0], loaded[1] = f0 > params[0], f1 > params[0]
    w0, w1 = _weights(f0, f1, planned, params[0])
    out[15, 0], out[15, 1] = w0, w1
    # base position (stance-foot assumption), sole positions and headings, CoM
    pb = (w0 * frames[0, 0] + w1 * frames[1, 0], w0 * frames[0, 1] + w1 * frames[1, 1])
    pb2 = w0 * frames[0, 2] + w1 * frames[1, 2]
    plan = (w0 * feet[0, 0] + w1 * feet[1, 0], w0 * feet[0, 1] + w1 * feet[1, 1])
    plan2 = w0 * feet[0, 2] + w1 * feet[1, 2]
    s0, s1, s2 = _mul(out, 0, pb[0], pb[1], pb2)
    out[14, 0], out[14, 1], out[14, 2] = plan[0] - s0, plan[1] - s1, plan2 - s2
    for i in range(2):
        q0, q1, q2 = _mul(out, 0, frames[i, 0], frames[i, 1], frames[i, 2])
        out[7 + i, 0], out[7 + i, 1], out[7 + i, 2] = (
            q0 + out[14, 0],
            q1 + out[14, 1],
            q2 + out[14, 2],
        )
        x0, x1, _ = _mul(out, 0, frames[9 + 3 * i, 0], frames[10 + 3 * i, 0], frames[11 + 3 * i, 0])
        out[18, i] = math.atan2(x1, x0)
    r0, r1, r2 = _mul(out, 0, frames[6, 0] - pb[0], frames[6, 1] - pb[1], frames[6, 2] - pb2)
    out[9, 0], out[9, 1], out[9, 2] = plan[0] + r0, plan[1] + r1, plan2 + r2
    # CoM velocity: stance feet at rest, base rate = gyro minus the waist motion
    o0, o1, o2 = _mul(sensors, 0, sensors[3, 0], sensors[3, 1], sensors[3, 2])
    i0, i1, i2 = _mul(out, 0, frames[8, 0], frames[8, 1], frames[8, 2])
    e = [frames[7, j] - w0 * frames[4, j] - w1 * frames[5, j] for j in range(3)]
    u0, u1, u2 = _mul(out, 0, e[0], e[1], e[2])
    b0, b1, b2 = o0 - i0, o1 - i1, o2 - i2
    out[10, 0] = b1 * r2 - b2 * r1 + u0
    out[10, 1] = b2 * r0 - b0 * r2 + u1
    out[10, 2] = b0 * r1 - b1 * r0 + u2
    for j in range(3):
        out[11, j] = out[9, j] + params[2] * out[10, j]  # ξ = x_c + b ẋ_c, Eq. (24)
    # per-foot CoP and the ZMP (held when no foot is loaded), VRP = ZMP + z_c e_z
    fsum = 0.0
    z = [0.0, 0.0, 0.0]
    for i in range(2):
        if loaded[i]:
            _cop(frames, sensors, i, params[4 + i], out)
            fz = sensors[4 + i, 2]
            fsum += fz
            for j in range(3):
                z[j] += fz * out[5 + i, j]
    if fsum > 0.0:
        for j in range(3):
            out[12, j] = z[j] / fsum
    out[13, 0], out[13, 1], out[13, 2] = out[12, 0], out[12, 1], out[12, 2] + params[3]
    _tilt(frames, sensors, out, o0, o1)
    return f0 + f1


#: The law, compiled with numba when it is installed.
estimate_state: Any = (
    numba.njit(cache=True, error_model="numpy", nogil=True)(_estimate_state)
    if _JIT
    else _estimate_state
)
#: The plain-Python function (the same code, for tests of the compiled one).
estimate_state_reference = _estimate_state
