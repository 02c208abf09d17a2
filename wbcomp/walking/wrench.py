"""Desired contact force and ankle torques per foot from the DCM/VRP pattern.

**Total force.** By Eq. (25) the VRP encodes the total force on the CoM,
F = m ẍ_c = m (x_c - γ) / b², gravity included. The contact force is what remains after
removing gravity, f = F - m g_vec = m (ẍ_c + g e_z); its vertical part is F_z = m (g + z̈_c).

**ZMP.** For the 3-D point-mass model the contact force points from the eCMP
γ - z_c e_z (= γ - b² g e_z) to the CoM, so with the VRP placed z_c above the ground
(:mod:`wbcomp.walking.dcm`) the desired ZMP / CoP on the ground is p = γ - z_c e_z. On flat
ground this is the exact ZMP of the pattern; for footholds at different heights it is the
eCMP, the natural generalisation.

**Split between the feet** (Kajita-style distribution). In single support the stance foot
carries everything. In double support the ZMP is projected on the segment from the right to
the left sole centre, α = clip((p - c_R)·(c_L - c_R) / |c_L - c_R|², 0, 1) (horizontal
components), the left foot takes α f and the right (1 - α) f, and each foot's CoP is its sole
centre shifted by the residual d = p - (c_R + α (c_L - c_R)) (horizontal). The two wrenches
then sum to the total force and their resultant moment about p is zero (on flat ground): the
net CoP is p.

**Ankle torques.** τ_j = (c_j^CoP - r_j) × f_j about a reference point r_j fixed to the sole
(the F/T sensor 0.03 m above the sole on BHR-6P, or the ankle). Sign convention: force and
torque exerted *by the ground on the foot*, expressed in the sole frame (rotated by the sole
yaw) as an ankle F/T sensor measures them; world-frame copies are computed on demand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exceptions import ParameterError


@dataclass(frozen=True, eq=False)
class ContactWrenches:
    """Desired contact wrenches on a time grid; foot axis 0 is left, 1 is right.

    Attributes:
        total_force: Total contact force f = m (ẍ_c + g e_z) (world), shape (n, 3) [N].
        zmp: Desired ZMP p = γ - z_c e_z (world), shape (n, 3) [m].
        left_ratio: Share α of the left foot, shape (n,) [-] (1 in left SS, 0 in right SS).
        cop: Centre of pressure of each foot (world), shape (n, 2, 3) [m]; the sole centre
            of an unloaded foot.
        force_local: Force on each foot in its sole frame, shape (n, 2, 3) [N].
        torque_local: Torque on each foot about its reference point, in its sole frame,
            shape (n, 2, 3) [N·m] (x: roll τ_r, y: pitch τ_p).
        force_local_rate: Time derivative of ``force_local`` (central differences on the
            grid, one-sided at the ends), shape (n, 2, 3) [N/s]; zeros if no ``dt`` was given.
        torque_local_rate: Time derivative of ``torque_local``, shape (n, 2, 3) [N·m/s].
        foot_yaw: Sole headings used for the local frames, shape (n, 2) [rad].
        reference_offset: Torque reference point in each sole frame, shape (2, 3) [m].
    """

    total_force: np.ndarray
    zmp: np.ndarray
    left_ratio: np.ndarray
    cop: np.ndarray
    force_local: np.ndarray
    torque_local: np.ndarray
    force_local_rate: np.ndarray
    torque_local_rate: np.ndarray
    foot_yaw: np.ndarray
    reference_offset: np.ndarray

    def __post_init__(self) -> None:
        for name in (
            "total_force",
            "zmp",
            "left_ratio",
            "cop",
            "force_local",
            "torque_local",
            "force_local_rate",
            "torque_local_rate",
            "foot_yaw",
            "reference_offset",
        ):
            getattr(self, name).flags.writeable = False

    def force_world(self) -> np.ndarray:
        """Force on each foot in the world frame, shape (n, 2, 3) [N]."""
        return _rotate_z(self.force_local, np.cos(self.foot_yaw), np.sin(self.foot_yaw))

    def torque_world(self) -> np.ndarray:
        """Torque on each foot about its reference point, world frame, (n, 2, 3) [N·m]."""
        return _rotate_z(self.torque_local, np.cos(self.foot_yaw), np.sin(self.foot_yaw))

    def reference_points(self, foot_position: np.ndarray) -> np.ndarray:
        """World position of the torque reference points given the sole centres (n, 2, 3)."""
        c, s = np.cos(self.foot_yaw), np.sin(self.foot_yaw)
        off = np.broadcast_to(self.reference_offset, np.shape(foot_position))
        return np.asarray(foot_position) + _rotate_z(off, c, s)


def _rotate_z(v: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Rotate (..., 3) vectors about z by the angle with cosine c and sine s (shape (...))."""
    out = np.empty(np.shape(v))
    out[..., 0] = c * v[..., 0] - s * v[..., 1]
    out[..., 1] = s * v[..., 0] + c * v[..., 1]
    out[..., 2] = v[..., 2]
    return out


def _rate(x: np.ndarray, dt: float) -> np.ndarray:
    """Time derivative on a uniform grid: central differences, one-sided at the ends."""
    r = np.empty_like(x)
    r[1:-1] = (x[2:] - x[:-2]) * (0.5 / dt)
    r[0] = (x[1] - x[0]) / dt
    r[-1] = (x[-1] - x[-2]) / dt
    return r


def _checked(
    com_acc: np.ndarray,
    vrp: np.ndarray,
    foot_position: np.ndarray,
    foot_yaw: np.ndarray,
    support: np.ndarray,
    mass: float,
    g: float,
    com_height: float,
    reference_offset: np.ndarray | tuple[float, float, float],
) -> tuple[np.ndarray, ...]:
    """The inputs of :func:`contact_wrenches` as float arrays of checked shapes."""
    for name, value in (("mass", mass), ("g", g), ("com_height", com_height)):
        if not math.isfinite(value) or value <= 0:
            raise ParameterError(name, value, "must be finite and > 0")
    acc = np.asarray(com_acc, dtype=float)
    gam = np.asarray(vrp, dtype=float)
    feet = np.asarray(foot_position, dtype=float)
    yaw = np.asarray(foot_yaw, dtype=float)
    sup = np.asarray(support)
    n = acc.shape[0]
    if acc.shape != (n, 3) or gam.shape != (n, 3):
        raise ParameterError("com_acc/vrp", (acc.shape, gam.shape), "must both be (n, 3)")
    if feet.shape != (n, 2, 3) or yaw.shape != (n, 2) or sup.shape != (n,):
        raise ParameterError(
            "foot_position/foot_yaw/support",
            (feet.shape, yaw.shape, sup.shape),
            "must be (n, 2, 3), (n, 2) and (n,)",
        )
    offset = np.array(np.broadcast_to(np.asarray(reference_offset, dtype=float), (2, 3)))
    if not np.all(np.isfinite(offset)):
        raise ParameterError("reference_offset", reference_offset, "must be finite [m]")
    return acc, gam, feet, yaw, sup, offset


def _left_ratio(
    zmp: np.ndarray, feet: np.ndarray, sup: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The left foot's share of the load and the ZMP's horizontal residual [-, m, m].

    Kajita-style: the ZMP projected on the segment from the right to the left sole
    centre (1 on the left sole, 0 on the right; the stance foot's in single support).
    """
    sx = feet[:, 0, 0] - feet[:, 1, 0]
    sy = feet[:, 0, 1] - feet[:, 1, 1]
    rx = zmp[:, 0] - feet[:, 1, 0]
    ry = zmp[:, 1] - feet[:, 1, 1]
    seg2 = sx * sx + sy * sy
    alpha = np.where(seg2 > 1e-12, (rx * sx + ry * sy) / np.maximum(seg2, 1e-12), 0.5)
    np.clip(alpha, 0.0, 1.0, out=alpha)
    alpha[sup == 0] = 1.0
    alpha[sup == 1] = 0.0
    return alpha, rx - alpha * sx, ry - alpha * sy


def contact_wrenches(
    com_acc: np.ndarray,
    vrp: np.ndarray,
    foot_position: np.ndarray,
    foot_yaw: np.ndarray,
    support: np.ndarray,
    *,
    mass: float,
    g: float,
    com_height: float,
    reference_offset: np.ndarray | tuple[float, float, float] = (0.0, 0.0, 0.03),
    dt: float | None = None,
) -> ContactWrenches:
    """Desired force, CoP and torques of both feet (see the module docstring).

    Args:
        com_acc: CoM acceleration ẍ_c, shape (n, 3) [m/s²].
        vrp: VRP γ, shape (n, 3) [m].
        foot_position: Sole centres, shape (n, 2, 3) [m].
        foot_yaw: Sole headings, shape (n, 2) [rad].
        support: Stance foot index in single support (0 left, 1 right), -1 when both feet
            are on the ground, shape (n,).
        mass: Robot mass m [kg] (> 0).
        g: Gravity [m/s²] (> 0).
        com_height: z_c, the VRP height above the ground [m] (> 0).
        reference_offset: Torque reference point in the sole frame, shape (3,) for both feet
            or (2, 3) per foot [m] (default: the F/T sensor 0.03 m above the sole centre).
        dt: Grid period [s] for the wrench rates; ``None`` leaves them zero.

    Returns:
        The wrenches.

    Raises:
        ParameterError: Bad shapes or constants.
    """
    acc, gam, feet, yaw, sup, offset = _checked(
        com_acc, vrp, foot_position, foot_yaw, support, mass, g, com_height, reference_offset
    )
    total = mass * acc  # Eq. (25), gravity removed: f = m (ẍ_c + g e_z)
    total[:, 2] += mass * g
    zmp = gam.copy()
    zmp[:, 2] -= com_height
    alpha, dx, dy = _left_ratio(zmp, feet, sup)
    ratio = np.stack((alpha, 1.0 - alpha), axis=1)  # (n, 2), foot axis last
    loaded = ratio > 0.0
    ddx = np.where(loaded, dx[:, None], 0.0)  # CoP - sole centre (world, horizontal)
    ddy = np.where(loaded, dy[:, None], 0.0)
    c, s = np.cos(yaw), np.sin(yaw)
    force_local = np.stack(  # R^T f, sole frame
        (
            ratio * (c * total[:, 0:1] + s * total[:, 1:2]),
            ratio * (c * total[:, 1:2] - s * total[:, 0:1]),
            ratio * total[:, 2:3],
        ),
        axis=2,
    )
    lever = np.stack(  # R^T (CoP - sole centre) - reference offset
        (c * ddx + s * ddy - offset[:, 0], c * ddy - s * ddx - offset[:, 1]), axis=2
    )
    lever = np.concatenate((lever, np.broadcast_to(-offset[:, 2], lever.shape[:2])[..., None]), 2)
    torque_local = np.cross(lever, force_local)
    cop = feet.copy()
    cop[:, :, 0] += ddx
    cop[:, :, 1] += ddy
    force_rate = np.zeros_like(force_local)
    torque_rate = np.zeros_like(torque_local)
    if dt is not None and acc.shape[0] > 2:
        if not math.isfinite(dt) or dt <= 0:
            raise ParameterError("dt", dt, "must be finite and > 0 [s]")
        force_rate, torque_rate = _rate(force_local, dt), _rate(torque_local, dt)
    return ContactWrenches(
        total_force=total,
        zmp=zmp,
        left_ratio=alpha,
        cop=cop,
        force_local=force_local,
        torque_local=torque_local,
        force_local_rate=force_rate,
        torque_local_rate=torque_rate,
        foot_yaw=yaw.copy(),
        reference_offset=offset,
    )
