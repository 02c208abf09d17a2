"""Task-space targets of the whole-body IK, one small value per control tick."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..exceptions import ParameterError


@dataclass(frozen=True)
class IKTargets:
    """Targets for one IK solve, all expressed in the IK's world frame.

    Poses are 4×4 homogeneous matrices (``numpy`` arrays, not ``pin.SE3``): that is what
    PlaCo consumes, so no conversion happens per tick. Use :meth:`from_se3` to build them
    from ``pin.SE3`` values.

    The world frame is the motion generator's: the IK solves for the floating-base pose
    too, so targets need no knowledge of where the robot's pelvis is.

    Construction only checks shapes (it runs every tick): float64 arrays are kept as given,
    not copied, so do not modify them afterwards. Rotation blocks must be rotation matrices.
    Non-finite values make :meth:`WholeBodyIK.solve` fail explicitly (``IKError``).

    Attributes:
        T_world_lsole: Pose of the left sole frame (``robot.frames.l_sole``), (4, 4) [m].
        T_world_rsole: Pose of the right sole frame (``robot.frames.r_sole``), (4, 4) [m].
        com_world: Centre-of-mass position, (3,) [m].
        R_world_torso: Orientation of the torso frame (``robot.frames.torso``), (3, 3);
            ``None``: no torso orientation task this tick.
        q_arms: Arm joint targets, side (``"left"``/``"right"``) -> (3,) [rad] in
            ``robot.arm_joints[side]`` order (shoulder pitch, shoulder roll, elbow pitch);
            ``None`` or a missing side: no arm target for it (posture regularisation only).
    """

    T_world_lsole: np.ndarray
    T_world_rsole: np.ndarray
    com_world: np.ndarray
    R_world_torso: np.ndarray | None = None
    q_arms: Mapping[str, np.ndarray] | None = None

    def __post_init__(self) -> None:
        _set(self, "T_world_lsole", _pose(self.T_world_lsole, "T_world_lsole"))
        _set(self, "T_world_rsole", _pose(self.T_world_rsole, "T_world_rsole"))
        _set(self, "com_world", _array(self.com_world, (3,), "com_world"))
        if self.R_world_torso is not None:
            _set(self, "R_world_torso", _array(self.R_world_torso, (3, 3), "R_world_torso"))
        if self.q_arms is not None:
            if not isinstance(self.q_arms, Mapping):
                raise ParameterError("q_arms", self.q_arms, "must map side -> (3,) array")
            _set(
                self,
                "q_arms",
                {side: _array(q, (3,), f"q_arms[{side!r}]") for side, q in self.q_arms.items()},
            )

    @classmethod
    def trusted(
        cls,
        T_world_lsole: np.ndarray,
        T_world_rsole: np.ndarray,
        com_world: np.ndarray,
        R_world_torso: np.ndarray | None = None,
        q_arms: Mapping[str, np.ndarray] | None = None,
    ) -> IKTargets:
        """Targets from values already in the checked form, without the checks.

        For per-tick targets a controller builds itself: float64 arrays of shapes (4, 4),
        (4, 4), (3,), (3, 3) or ``None``, and a ``dict`` side -> (3,) float64 array or
        ``None``, kept as given (not copied). Anything else gives undefined results: use the
        validating constructor for values from users.
        """
        obj = object.__new__(cls)
        obj.__dict__.update(
            T_world_lsole=T_world_lsole,
            T_world_rsole=T_world_rsole,
            com_world=com_world,
            R_world_torso=R_world_torso,
            q_arms=q_arms,
        )
        return obj

    @classmethod
    def from_se3(
        cls,
        T_world_lsole: Any,
        T_world_rsole: Any,
        com_world: Any,
        R_world_torso: Any = None,
        q_arms: Mapping[str, Any] | None = None,
    ) -> IKTargets:
        """Targets from ``pin.SE3`` sole poses (or anything with ``.homogeneous``)."""
        return cls(
            T_world_lsole=_homogeneous(T_world_lsole),
            T_world_rsole=_homogeneous(T_world_rsole),
            com_world=com_world,
            R_world_torso=R_world_torso,
            q_arms=q_arms,
        )


def offset_sole_pose(
    T_world_sole: np.ndarray,
    roll: float,
    pitch: float,
    z: float,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """Sole pose with the ankle-compliance offsets applied, Eq. (21).

    ``θ*_r = θ^d_r + Δθ_r``, ``θ*_p = θ^d_p + Δθ_p``, ``p*_z = p^d_z + Δp_z``: the roll and
    pitch offsets rotate the sole about its own x then y axes (about the sole frame origin),
    the height offset moves it along the world z axis.

    Args:
        T_world_sole: Desired sole pose from the motion generator, (4, 4).
        roll: Roll offset Δθ_r [rad].
        pitch: Pitch offset Δθ_p [rad].
        z: Height offset Δp_z [m].
        out: Optional (4, 4) float64 array receiving the result (not ``T_world_sole``
            itself, nor overlapping it).

    Returns:
        The adjusted pose: ``out``, or a new (4, 4) array.
    """
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    # R_x(roll) @ R_y(pitch), written out
    R_offset = np.array([[cp, 0.0, sp], [sr * sp, cr, -sr * cp], [-cr * sp, sr, cr * cp]])
    if out is None:
        T = np.array(T_world_sole, dtype=float)  # copy
        T[:3, :3] = T[:3, :3] @ R_offset
    else:
        T = out
        T[...] = T_world_sole
        np.matmul(T_world_sole[:3, :3], R_offset, out=T[:3, :3])
    T[2, 3] += z
    return T


def offset_sole_poses(
    T_world_soles: np.ndarray, offsets: np.ndarray, out: np.ndarray | None = None
) -> np.ndarray:
    """:func:`offset_sole_pose` for several soles at once.

    Args:
        T_world_soles: Desired sole poses, (n, 4, 4).
        offsets: ``[Δp_z, Δθ_r, Δθ_p]`` per sole, (n, 3) [m, rad, rad] (the ankle
            compliance's offsets, :class:`~wbcomp.walking.ankle.AnkleCompliance`).
        out: Optional (n, 4, 4) float64 array receiving the result (not overlapping
            ``T_world_soles``).

    Returns:
        The adjusted poses: ``out``, or a new (n, 4, 4) array.
    """
    rows = []
    for _, roll, pitch in offsets.tolist():
        cr, sr = math.cos(roll), math.sin(roll)
        cp, sp = math.cos(pitch), math.sin(pitch)
        rows.append([[cp, 0.0, sp], [sr * sp, cr, -sr * cp], [-cr * sp, sr, cr * cp]])
    T = np.empty_like(T_world_soles, dtype=float) if out is None else out
    T[...] = T_world_soles
    np.matmul(T_world_soles[:, :3, :3], np.array(rows), out=T[:, :3, :3])
    T[:, 2, 3] += offsets[:, 0]
    return T


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _homogeneous(T: Any) -> np.ndarray:
    return np.asarray(T.homogeneous if hasattr(T, "homogeneous") else T, dtype=float)


def _array(value: Any, shape: tuple[int, ...], name: str) -> np.ndarray:
    # Fast path for what the controllers pass each tick: float64 arrays of the right shape.
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == shape:
        return value
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"must be an array of shape {shape}") from None
    if arr.shape != shape:
        raise ParameterError(name, value, f"must have shape {shape}, got {arr.shape}")
    return arr


def _pose(value: Any, name: str) -> np.ndarray:
    if hasattr(value, "homogeneous"):
        value = value.homogeneous
    return _array(value, (4, 4), name)
