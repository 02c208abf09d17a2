"""Multi-body correction of the CoM reference (a "dynamics filter", paper ref. [7]).

The DCM/VRP pattern (Eqs. (22)-(26)) treats the robot as a point mass. On BHR-6P each leg is
about 11 kg (22 % of the robot): swinging it 0.6 m in 0.64 s changes the centroidal angular
momentum L so fast that the real ZMP,

    p = x_c - z_c ẍ_c / (g + z̈_c) - e_z × L̇ / (m (g + z̈_c))     (horizontal parts),

leaves the desired one by up to ~0.1 m — most of the half-length of the foot — and a
position-controlled robot following the point-mass CoM tips over its toes or heel within
three steps. This module computes, before walking, the CoM correction Δx_c that cancels the
ZMP error of the *whole-body* motion the IK will produce:

1. roll the pattern out kinematically through the same :class:`~wbcomp.ik.WholeBodyIK`
   the controller uses (planned soles, CoM reference, upright torso, fixed arms);
2. compute the centroidal momentum along it (``pinocchio.computeCentroidalMomentum``) and
   the multi-body ZMP p above; its error to the desired ZMP is e = p - p^d;
3. shift the ZMP reference by Δγ = -e and find the CoM motion producing that shift under
   Eqs. (23)-(24): the DCM correction is integrated *backward* from Δξ(T) = 0,
   Δξ(t) = Δγ + e^{-T/b} (Δξ(t + T) - Δγ), the CoM correction forward from Δx_c(0) = 0,
   Δx_c(t + T) = Δξ + e^{-T/b} (Δx_c(t) - Δξ) (the stable/unstable split of the LIPM);
4. repeat with the corrected reference (the correction changes the motion a little).

The controller then tracks x_c^d + Δx_c, compares the measured DCM with ξ^d + Δξ, and keeps
the pattern's VRP, ZMP and contact wrenches (the correction makes the real ZMP follow them).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np
import pinocchio as pin

from ..config import ConfigBase, NonNegative, Range
from ..exceptions import ParameterError
from ..ik import IKConfig, IKTargets, WholeBodyIK

__all__ = ["CoMCorrection", "DynamicsFilterConfig", "multibody_correction"]


@dataclass(frozen=True)
class DynamicsFilterConfig(ConfigBase):
    """Settings of :func:`multibody_correction`.

    Not in the paper (its CoM reference is the point-mass one of Eq. (24)): an addition;
    every number here is wbcomp's estimate.

    Attributes:
        enabled: Correct the CoM reference (``False``: the point-mass pattern as is).
        iterations: Rollout/correction passes (>= 1 when enabled).
        gain: Fraction of the ZMP error removed per pass, in (0, 1].
        smoothing: [s] time constant of a zero-phase (forward-backward) first-order filter
            on the ZMP error before the correction (0: none); removes the tick-level noise of
            the twice-differentiated momentum.
    """

    enabled: bool = True
    iterations: Annotated[int, Range(1, 10)] = 2
    gain: Annotated[float, Range(0.0, 1.0, lo_open=True)] = 1.0
    smoothing: Annotated[float, NonNegative] = 0.01


@dataclass(frozen=True, eq=False)
class CoMCorrection:
    """The correction of a pattern's CoM reference, on the pattern's time grid.

    Attributes:
        com: Δx_c, shape (n, 3) [m] (z is zero).
        com_vel: Δẋ_c, shape (n, 3) [m/s].
        dcm: Δξ = Δx_c + b Δẋ_c, shape (n, 3) [m].
        zmp_error: Multi-body ZMP error of the last rollout *before* its correction,
            shape (n, 2) [m].
        residual: Multi-body ZMP error predicted after the correction of the last pass
            (error of the last rollout minus the ZMP shift it asked for), shape (n, 2) [m].
    """

    com: np.ndarray
    com_vel: np.ndarray
    dcm: np.ndarray
    zmp_error: np.ndarray
    residual: np.ndarray

    @classmethod
    def zero(cls, n: int) -> CoMCorrection:
        """No correction on a grid of ``n`` samples."""
        z3, z2 = np.zeros((n, 3)), np.zeros((n, 2))
        return cls(z3, z3.copy(), z3.copy(), z2, z2.copy())


def _first_order_pass(x: np.ndarray, a: float) -> np.ndarray:
    """Causal first-order low-pass ``y[k] = a x[k] + (1 - a) y[k-1]``, ``y[0] = x[0]``, axis 0.

    The recursion of ``scipy.signal.lfilter([a], [1, a - 1], x, zi=(1 - a) x[0])`` on Python
    floats (a few ms for a whole pattern, without importing scipy).
    """
    c = 1.0 - a
    cols = np.ascontiguousarray(x.T).tolist()
    out = np.empty((len(cols), x.shape[0]))
    for j, col in enumerate(cols):
        prev = col[0]
        ys: list[float] = []
        append = ys.append
        for v in col:
            prev = a * v + c * prev
            append(prev)
        out[j] = ys
    return out.T


def _zero_phase_lowpass(x: np.ndarray, tau: float, dt: float) -> np.ndarray:
    """Forward-backward first-order low-pass of time constant ``tau`` [s] along axis 0."""
    if tau <= 0 or x.shape[0] == 0:
        return x
    a = -math.expm1(-dt / tau)
    y = _first_order_pass(x, a)
    z = _first_order_pass(y[::-1], a)
    return np.ascontiguousarray(z[::-1])


def _lipm_split(dgamma: np.ndarray, decay: float) -> tuple[np.ndarray, np.ndarray]:
    """Δξ backward from Δξ(T) = 0 and Δx_c forward from Δx_c(0) = 0, Eqs. (23)-(24).

    ``Δξ[k] = Δγ[k] + decay (Δξ[k+1] - Δγ[k])``, ``Δx_c[k+1] = Δξ[k] + decay (Δx_c[k] -
    Δξ[k])`` for ``dgamma`` of shape (n, 2), on Python floats.

    Returns:
        ``(Δξ (n, 2), Δx_c (n, 2))``.
    """
    n = dgamma.shape[0]
    gx, gy = np.ascontiguousarray(dgamma.T).tolist()
    xi_x, xi_y = [0.0] * n, [0.0] * n
    px = py = 0.0
    for k in range(n - 2, -1, -1):
        px = gx[k] + decay * (px - gx[k])
        py = gy[k] + decay * (py - gy[k])
        xi_x[k], xi_y[k] = px, py
    c_x, c_y = [0.0] * n, [0.0] * n
    px = py = 0.0
    for k in range(n - 1):
        px = xi_x[k] + decay * (px - xi_x[k])
        py = xi_y[k] + decay * (py - xi_y[k])
        c_x[k + 1], c_y[k + 1] = px, py
    return np.array([xi_x, xi_y]).T, np.array([c_x, c_y]).T


def _multibody_zmp(
    model: Any,
    data: Any,
    qs: np.ndarray,
    dt: float,
    g: float,
    mass: float,
    ground: np.ndarray,
) -> np.ndarray:
    """The ZMP of a rollout ``qs`` (n, nq) with its centroidal momentum (n, 2) [m].

    ``p = x_c - (z_c - z_ground) ẍ_c / (g + z̈_c) ∓ L̇ / (m (g + z̈_c))`` per axis, the
    CoM and the angular momentum L about it by Pinocchio, their rates by finite
    differences [m, m/s², kg·m²/s²].
    """
    n = qs.shape[0]
    com = np.zeros((n, 3))
    ang = np.zeros((n, 3))
    for k in range(n):
        k1 = min(k + 1, n - 1)
        k0 = max(k - 1, 0)
        v = pin.difference(model, qs[k0], qs[k1]) / (dt * max(k1 - k0, 1))
        pin.computeCentroidalMomentum(model, data, qs[k], v)
        ang[k] = data.hg.angular
        com[k] = data.com[0]
    acc = np.gradient(np.gradient(com, dt, axis=0), dt, axis=0)
    ldot = np.gradient(ang, dt, axis=0)
    gz = g + acc[:, 2]
    height = com[:, 2] - ground
    p = np.empty((n, 2))
    p[:, 0] = com[:, 0] - height * acc[:, 0] / gz - ldot[:, 1] / (mass * gz)
    p[:, 1] = com[:, 1] - height * acc[:, 1] / gz + ldot[:, 0] / (mass * gz)
    return p


def multibody_correction(
    robot: Any,
    pattern: Any,
    q_init: np.ndarray,
    ik_config: IKConfig,
    q_arms: Mapping[str, np.ndarray],
    config: DynamicsFilterConfig | None = None,
    sole_transforms: np.ndarray | None = None,
) -> CoMCorrection:
    """CoM correction cancelling the multi-body ZMP error of a pattern (module docstring).

    Args:
        robot: The robot (:class:`wbcomp.Robot`).
        pattern: The :class:`~wbcomp.walking.pattern.WalkingPattern`.
        q_init: Initial configuration (nq,), where the IK starts (the pattern's start).
        ik_config: IK configuration (the controller's).
        q_arms: Arm joint targets per side [rad].
        config: Iterations, gain, smoothing.
        sole_transforms: The pattern's ``[pattern.sole_transforms(k) for k]`` as one
            (n_samples, 2, 4, 4) array, if the caller has it already (saves rebuilding it);
            ``None``: built here.

    Returns:
        The correction (zero when disabled or for a pattern without steps).

    Raises:
        ParameterError: ``sole_transforms`` of the wrong shape.
    """
    cfg = config if config is not None else DynamicsFilterConfig()
    n = pattern.n_samples
    if not cfg.enabled or pattern.plan.n_steps == 0:
        return CoMCorrection.zero(n)
    dt = pattern.dt
    wc = pattern.config
    b = wc.b
    g, mass = wc.g, wc.mass
    model = robot.model
    data = model.createData()
    ik = WholeBodyIK(robot, ik_config.replace(on_failure="hold"))
    yaw = 0.5 * (pattern.feet.yaw[:, 0] + pattern.feet.yaw[:, 1])
    cy, sy = np.cos(yaw), np.sin(yaw)
    decay = math.exp(-dt / b)
    dgamma = np.zeros((n, 2))
    dcom = np.zeros((n, 3))
    dcom_vel = np.zeros((n, 3))
    ddcm = np.zeros((n, 3))
    err = np.zeros((n, 2))
    qs = np.zeros((n, model.nq))
    com_target = np.zeros(3)
    # validated once, then the per-sample targets are built in the checked form, once for
    # all passes (only the CoM target changes from one pass to the next)
    first = pattern.sole_transforms(0)
    arms = IKTargets(first[0], first[1], com_target, np.eye(3), q_arms).q_arms
    if sole_transforms is None:
        soles = [np.asarray(pattern.sole_transforms(k), dtype=float) for k in range(n)]
    else:
        given = np.asarray(sole_transforms, dtype=float)
        if given.shape != (n, 2, 4, 4):
            raise ParameterError("sole_transforms", given.shape, f"must have shape ({n}, 2, 4, 4)")
        soles = list(given)
    rotations = [
        np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        for c, s in zip(cy.tolist(), sy.tolist(), strict=True)
    ]
    com_ref = pattern.com
    qs_ik = np.zeros((n, ik.nq))  # the IK's configurations (PlaCo layout)
    for _ in range(cfg.iterations):
        ik.reset(q_init)
        for k in range(n):
            T = soles[k]
            np.add(com_ref[k], dcom[k], out=com_target)
            ik.solve(IKTargets.trusted(T[0], T[1], com_target, rotations[k], arms))
            ik.copy_configuration(qs_ik[k])
        ik.to_pinocchio(qs_ik, out=qs)
        p = _multibody_zmp(model, data, qs, dt, g, mass, pattern.zmp[:, 2])
        err = _zero_phase_lowpass(p - pattern.zmp[:, :2], cfg.smoothing, dt)
        dgamma -= cfg.gain * err
        # DCM backward from Δξ(T) = 0, CoM forward from Δx_c(0) = 0 (Eqs. (23)-(24))
        xi, c = _lipm_split(dgamma, decay)
        dcom[:, :2] = c
        dcom_vel[:, :2] = (xi - c) / b
        ddcm[:, :2] = xi
    residual = err * (1.0 - cfg.gain)
    return CoMCorrection(dcom, dcom_vel, ddcm, err, residual)
