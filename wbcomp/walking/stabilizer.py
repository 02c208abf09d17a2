"""CoM stabilizer: VRP/DCM tracking by jerk-level output feedback, Eqs. (27)-(29).

Per horizontal axis the stabilizer integrates a CoM offset Δx_c added to the pattern's CoM,
x_c* = x_c^d + Δx_c, from the jerk (Eq. (27); the first line of the paper's typeset Eq. (27)
is the jerk Δx⃛_c, a typo shows it as Δẍ_c)::

    Δx⃛_c = -K1 (γ - γ^d) - K2 (ξ - ξ^d) - K3 Δx_c - K4 Δẋ_c - K5 Δẍ_c
    Δẍ_c += T Δx⃛_c ;  Δẋ_c += T Δẍ_c ;  Δx_c += T Δẋ_c          (in this order)

γ is the measured VRP (F/T-sensor ZMP raised by z_c) and ξ the measured DCM (CoM from
kinematics and IMU, plus b times its velocity).

**Gains.** The model of Eqs. (28)-(29) has state X = [Δx_c, Δẋ_c, Δẍ_c], input U = Δx⃛_c,
Ẋ = A X + B U and outputs Y = C X = [γ, ξ, x_c, ẋ_c, ẍ_c] (deviations; γ = x_c - b² ẍ_c by
Eq. (22), ξ = x_c + b ẋ_c by Eq. (24)). :func:`design_stabilizer_gains` solves the
continuous LQR with the output weight of Table I, J = ∫ Yᵀ Q Y + R U² dt, i.e. state weight
Q_x = Cᵀ Q C, giving U = -K_x X. The output gains K = [K1..K5] must satisfy K C = K_x
(3 equations, 5 unknowns). The default mapping (``"q_weighted"``) is

    K = K_x (Cᵀ Q C)⁻¹ Cᵀ Q,

the minimiser of K Q⁻¹ Kᵀ subject to K C = K_x: equivalently U = -K_x X̂ where
X̂ = (Cᵀ Q C)⁻¹ Cᵀ Q Y is the Q-weighted least-squares reconstruction of the state from the
measured γ, ξ errors and the internal Δ states. When the robot tracks the commanded CoM the
two coincide (X̂ = X) and the loop is exactly the LQR loop; when a disturbance moves the
measured γ, ξ, they enter the feedback with the weight Q gives them. ``"min_norm"`` uses the
Moore-Penrose pseudo-inverse (K = K_x C⁺) instead.

**R.** The paper does not give R for the stabilizer; R = 0.01 (default) puts the closed-loop
poles at about -10 rad/s and -1.24 ± 0.97j rad/s (the slow pair is set by Q, almost
independent of R): the jerk loop reacts within 0.1 s, the offset returns to zero over about
one step. See :func:`rigid_closed_loop` and :func:`flexible_closed_loop` for the discrete
closed loops the tests check.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.linalg

from ..exceptions import ControlError, ParameterError
from ._kernels import stabilizer_step
from .config import StabilizerConfig


def state_matrices() -> tuple[np.ndarray, np.ndarray]:
    """A (3, 3) and B (3, 1) of Eq. (28): a triple integrator of the jerk."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    B = np.array([[0.0], [0.0], [1.0]])
    return A, B


def output_matrix(b: float) -> np.ndarray:
    """C (5, 3) of Eq. (29): Y = [γ, ξ, x_c, ẋ_c, ẍ_c] = C [x_c, ẋ_c, ẍ_c].

    Args:
        b: LIPM time constant sqrt(z_c / g) [s].
    """
    return np.array(
        [
            [1.0, 0.0, -b * b],
            [1.0, b, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ]
    )


def discrete_matrices(dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Ad (3, 3), Bd (3,) of the Eq. (27) update X+ = Ad X + Bd U (jerk, acc, vel, pos order).

    With a+ = a + T u, v+ = v + T a+, x+ = x + T v+:
    Ad = [[1, T, T²], [0, 1, T], [0, 0, 1]], Bd = [T³, T², T].
    """
    T = float(dt)
    Ad = np.array([[1.0, T, T * T], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    Bd = np.array([T**3, T * T, T])
    return Ad, Bd


@dataclass(frozen=True, eq=False)
class StabilizerGains:
    """Gains of the CoM stabilizer.

    Attributes:
        k1: Gain on the VRP error γ - γ^d [1/s³].
        k2: Gain on the DCM error ξ - ξ^d [1/s³].
        k3: Gain on Δx_c [1/s³].
        k4: Gain on Δẋ_c [1/s²].
        k5: Gain on Δẍ_c [1/s].
        k_state: LQR state feedback K_x on [Δx_c, Δẋ_c, Δẍ_c], shape (3,).
        b: LIPM time constant sqrt(z_c / g) [s].
        poles: Continuous closed-loop poles of A - B K_x, shape (3,) [rad/s].
        mapping: How K1..K5 were obtained from K_x.
    """

    k1: float
    k2: float
    k3: float
    k4: float
    k5: float
    k_state: np.ndarray
    b: float
    poles: np.ndarray
    mapping: str

    def __post_init__(self) -> None:
        self.k_state.flags.writeable = False
        self.poles.flags.writeable = False

    @property
    def output_gains(self) -> np.ndarray:
        """[K1, K2, K3, K4, K5], shape (5,)."""
        return np.array([self.k1, self.k2, self.k3, self.k4, self.k5])


def design_stabilizer_gains(
    com_height: float,
    g: float = 9.81,
    q_weights: tuple[float, ...] | np.ndarray = (1.0, 1.0, 4.0, 1.0, 1.0),
    r: float = 0.01,
    mapping: str = "q_weighted",
) -> StabilizerGains:
    """LQR design of K1..K5 from the output model, Eqs. (28)-(29) (see the module docstring).

    Args:
        com_height: z_c [m] (> 0).
        g: Gravity [m/s²] (> 0).
        q_weights: Diagonal of Q on Y = [γ, ξ, x_c, ẋ_c, ẍ_c] (Table I: 1, 1, 4, 1, 1).
        r: Input weight R on the jerk (> 0).
        mapping: ``"q_weighted"`` (K = K_x (CᵀQC)⁻¹CᵀQ) or ``"min_norm"`` (K = K_x C⁺).

    Returns:
        The gains.

    Raises:
        ParameterError: Invalid heights, weights or mapping.
        ControlError: The weights leave a state undamped (no stabilising Riccati solution),
            or ``"q_weighted"`` is asked with a singular Cᵀ Q C.
    """
    for name, value in (("com_height", com_height), ("g", g), ("r", r)):
        if not math.isfinite(value) or value <= 0:
            raise ParameterError(name, value, "must be finite and > 0")
    q = np.asarray(q_weights, dtype=float).reshape(-1)
    if q.shape != (5,) or not np.all(np.isfinite(q)) or np.any(q < 0):
        raise ParameterError("q_weights", q_weights, "must be 5 finite numbers >= 0")
    if mapping not in ("q_weighted", "min_norm"):
        raise ParameterError("mapping", mapping, "must be 'q_weighted' or 'min_norm'")
    b = math.sqrt(com_height / g)
    A, B = state_matrices()
    C = output_matrix(b)
    Q = np.diag(q)
    Qx = C.T @ Q @ C
    try:
        P = scipy.linalg.solve_continuous_are(A, B, Qx, np.array([[r]]))
    except (np.linalg.LinAlgError, ValueError) as err:
        raise ControlError(f"stabilizer LQR failed for q_weights={q.tolist()}: {err}") from err
    Kx = (B.T @ P / r).reshape(3)
    poles = np.linalg.eigvals(A - B @ Kx[None, :])
    if not np.all(np.isfinite(poles)) or np.any(poles.real > -1e-6):
        raise ControlError(
            f"q_weights={q.tolist()} leave a closed-loop pole at {poles.real.max():.3g} rad/s "
            "(a state is not weighted: (A, CᵀQC) is not detectable)"
        )
    if mapping == "q_weighted":
        if np.linalg.matrix_rank(Qx) < 3:
            raise ControlError(
                f"mapping 'q_weighted' needs CᵀQC invertible, q_weights={q.tolist()}; "
                "use 'min_norm'"
            )
        K = Kx @ np.linalg.solve(Qx, C.T @ Q)
    else:
        K = Kx @ np.linalg.pinv(C)
    return StabilizerGains(
        k1=float(K[0]),
        k2=float(K[1]),
        k3=float(K[2]),
        k4=float(K[3]),
        k5=float(K[4]),
        k_state=Kx,
        b=b,
        poles=poles,
        mapping=mapping,
    )


def rigid_closed_loop(gains: StabilizerGains, dt: float) -> np.ndarray:
    """Discrete closed loop (3, 3) of Eq. (27) on a robot that tracks the commanded CoM.

    The measured errors are then the LIPM outputs of the offset itself,
    γ - γ^d = Δx_c - b² Δẍ_c and ξ - ξ^d = Δx_c + b Δẋ_c, so X+ = (Ad - Bd K C) X.
    """
    Ad, Bd = discrete_matrices(dt)
    KC = gains.output_gains @ output_matrix(gains.b)
    return Ad - np.outer(Bd, KC)


def flexible_closed_loop(
    gains: StabilizerGains,
    dt: float,
    *,
    stiffness: float,
    damping: float,
    mass: float,
    com_height: float,
    g: float = 9.81,
) -> np.ndarray:
    """Discrete closed loop (5, 5) of Eq. (27) on a flexible inverted-pendulum robot.

    Plant: the position-controlled robot realises the commanded CoM offset Δx_c relative to
    its feet, but the whole body can tilt by ψ about the ankle against a rotational spring
    and damper (structural or compliance-controller stiffness). The actual CoM deviation is
    Δx_c + z_c ψ, the measured VRP error the ankle-torque ZMP shift (k ψ + d ψ̇) / (m g) and
    the actual CoM obeys the LIPM, Eq. (22)::

        z_c ψ̈ = (Δx_c + z_c ψ - (k ψ + d ψ̇) / (m g)) / b² - Δẍ_c,
        γ - γ^d = (k ψ + d ψ̇) / (m g),   ξ - ξ^d = Δx_c + z_c ψ + b (Δẋ_c + z_c ψ̇).

    The controller runs Eq. (27) every ``dt``; the plant is integrated exactly with the new
    command held over the period. State [Δx_c, Δẋ_c, Δẍ_c, ψ, ψ̇].

    Args:
        gains: Stabilizer gains.
        dt: Control period [s].
        stiffness: Rotational stiffness k about the ankle [N·m/rad].
        damping: Rotational damping d [N·m·s/rad].
        mass: Robot mass m [kg].
        com_height: z_c [m].
        g: Gravity [m/s²].
    """
    b = gains.b
    z = com_height
    mg = mass * g
    kap, dmp = stiffness / mg, damping / mg
    K1, K2, K3, K4, K5 = gains.output_gains
    # Measured errors as rows over the full state.
    c_gam = np.array([0.0, 0.0, 0.0, kap, dmp])
    c_xi = np.array([1.0, b, 0.0, z, b * z])
    Ad, Bd = discrete_matrices(dt)
    jerk_row = -(K1 * c_gam + K2 * c_xi + np.array([K3, K4, K5, 0.0, 0.0]))
    ctrl = np.zeros((3, 5))
    ctrl[:, :3] = Ad
    ctrl += np.outer(Bd, jerk_row)  # Δ+ as a function of the full state
    # Plant w = [ψ, ψ̇], input u = [Δx_c, Δẍ_c] held over the period (exact ZOH).
    F = np.array([[0.0, 1.0], [(z - kap) / (b * b * z), -dmp / (b * b * z)]])
    G = np.array([[0.0, 0.0], [1.0 / (b * b * z), -1.0 / z]])
    aug = np.zeros((4, 4))
    aug[:2, :2] = F
    aug[:2, 2:] = G
    e = scipy.linalg.expm(aug * dt)
    Fd, Gd = e[:2, :2], e[:2, 2:]
    sel = np.zeros((2, 3))
    sel[0, 0] = 1.0
    sel[1, 2] = 1.0
    M = np.zeros((5, 5))
    M[:3] = ctrl
    M[3:, 3:] = Fd
    M[3:] += Gd @ sel @ ctrl
    return M


class StabilizerOutput(NamedTuple):
    """Result of one stabilizer update; arrays have one entry per axis.

    Attributes:
        offset: CoM offset Δx_c to add to the pattern CoM [m].
        velocity: Δẋ_c [m/s].
        acceleration: Δẍ_c [m/s²].
        jerk: Δx⃛_c applied on this tick (after clamping) [m/s³].
        saturated: True if a limit clamped the state on this tick.
        fault: True if an input was non-finite (the last valid one was used).
    """

    offset: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    saturated: bool
    fault: bool


class CoMStabilizer:
    """Eq. (27) on several axes at once (x, y by default; z shares the gains if added).

    Example::

        stab = CoMStabilizer(StabilizerConfig(), com_height=0.8, dt=0.004)
        out = stab.update(vrp_meas[:2] - vrp_des[:2], dcm_meas[:2] - dcm_des[:2])
        com_cmd[:2] = com_des[:2] + out.offset

    Non-finite measured errors are rejected like in
    :class:`~wbcomp.control.compliance.ComplianceController`: that entry uses its last valid
    value (zero before the first one), the axis' :attr:`fault_count` increases, the output's
    ``fault`` flag is set and :attr:`fault` latches until :meth:`reset`.
    The offset, its rate and acceleration are clamped to the configured limits; when the
    offset hits its limit, rate and acceleration pushing further out are zeroed (anti-windup).

    Args:
        config: Gain design and limits.
        com_height: z_c [m].
        g: Gravity [m/s²].
        dt: Control period T [s].
        n_axes: Number of axes (2: x, y).
        gains: Pre-computed gains (overrides the design from ``config``).
    """

    def __init__(
        self,
        config: StabilizerConfig | None = None,
        *,
        com_height: float,
        g: float = 9.81,
        dt: float = 0.004,
        n_axes: int = 2,
        gains: StabilizerGains | None = None,
    ) -> None:
        cfg = config if config is not None else StabilizerConfig()
        if not math.isfinite(dt) or dt <= 0:
            raise ParameterError("dt", dt, "must be finite and > 0 [s]")
        if isinstance(n_axes, bool) or not isinstance(n_axes, int) or n_axes < 1:
            raise ParameterError("n_axes", n_axes, "must be an integer >= 1")
        self.config = cfg
        self.dt = float(dt)
        self.n_axes = n_axes
        self.gains = (
            gains
            if gains is not None
            else design_stabilizer_gains(com_height, g, cfg.q_weights, cfg.r, cfg.gain_mapping)
        )
        Ad, Bd = discrete_matrices(dt)
        k = self.gains.output_gains
        # X+ = M X + N E with E = [γ - γ^d; ξ - ξ^d] (rows) and X = [Δx; Δẋ; Δẍ] (rows).
        self._M = Ad - np.outer(Bd, k[2:])
        self._N = -np.outer(Bd, k[:2])
        limits = [cfg.offset_limit, cfg.velocity_limit, cfg.acceleration_limit]
        self._limits = np.array(limits)
        self._state = np.zeros((3, n_axes))
        self._last = np.zeros((2, n_axes))
        self._fault_count = np.zeros(n_axes, dtype=np.int64)

    @property
    def offset(self) -> np.ndarray:
        """Current CoM offset Δx_c per axis (copy) [m]."""
        return self._state[0].copy()

    @property
    def state(self) -> np.ndarray:
        """Current [Δx_c; Δẋ_c; Δẍ_c], shape (3, n_axes) (copy) [m, m/s, m/s²]."""
        return self._state.copy()

    @property
    def fault(self) -> bool:
        """Whether any input was rejected since construction or :meth:`reset`."""
        return bool(self._fault_count.any())

    @property
    def fault_count(self) -> np.ndarray:
        """Number of ticks with a rejected input, per axis (copy)."""
        return self._fault_count.copy()

    def reset(self) -> None:
        """Zero the offsets, the held inputs and the fault counters."""
        self._state[:] = 0.0
        self._last[:] = 0.0
        self._fault_count[:] = 0

    def update(self, vrp_error: np.ndarray, dcm_error: np.ndarray) -> StabilizerOutput:
        """One control tick of Eq. (27).

        Args:
            vrp_error: Measured minus desired VRP γ - γ^d per axis, shape (n_axes,) [m].
            dcm_error: Measured minus desired DCM ξ - ξ^d per axis, shape (n_axes,) [m].

        Returns:
            The new offset, its derivatives and status flags.

        Raises:
            ParameterError: Wrong input shape.
        """
        e = np.array((vrp_error, dcm_error), dtype=float)
        if e.shape != self._last.shape:
            raise ParameterError(
                "vrp_error/dcm_error", e.shape, f"must both have shape ({self.n_axes},)"
            )
        x, new = self._state, np.empty_like(self._state)
        code = stabilizer_step(
            e, self._last, self._M, self._N, x, self._limits, new, self._fault_count
        )
        jerk = (new[2] - x[2]) / self.dt
        x[:] = new
        saturated, fault = bool(code & 1), bool(code & 2)
        # Rows of `new`, a fresh array (the state keeps its own copy).
        return StabilizerOutput(new[0], new[1], new[2], jerk, saturated, fault)
