"""The rigid-body model of the kernels and its kinematic state (placements, Jacobians, A_G).

The kernels compute the kinematics themselves (:func:`wbcomp.sim._kernels.kinematics`,
:func:`~wbcomp.sim._kernels.rnea`) from one per-joint model array, so a whole control
period runs in one compiled call; they give Pinocchio's ``computeJointJacobians``,
``ccrba`` and ``rnea`` (with the joints' ``armature``) to rounding
(tests/sim/test_kinematics.py).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...exceptions import ParameterError
from .. import _kernels as _k

__all__ = ["Kinematics", "model_array"]

_AXES = {
    "JointModelRX": (1.0, 0.0, 0.0),
    "JointModelRY": (0.0, 1.0, 0.0),
    "JointModelRZ": (0.0, 0.0, 1.0),
}


def _axis(joint: Any) -> tuple[float, ...]:
    """The unit axis of a revolute joint model (aligned or not)."""
    name = joint.shortname()
    if name in _AXES:
        return _AXES[name]
    if name == "JointModelRevoluteUnaligned":
        axis = np.asarray(joint.extract().axis, dtype=float)
        return tuple(axis / np.linalg.norm(axis))
    raise ParameterError("robot.model", name, "joints must be revolute (a free flyer at the root)")


def model_array(model: Any) -> np.ndarray:
    """The kernels' per-joint model array ``KM`` (n_joints, N_KCOLS) of a Pinocchio model.

    A revolute joint's rotor inertia and viscous friction are the model's ``armature``
    [kg·m²] and ``damping`` [N·m·s/rad] (the free flyer's are not used).

    Raises:
        ParameterError: A joint other than a root free flyer or a revolute joint.
    """
    KM = np.zeros((model.njoints, _k.N_KCOLS))
    for j in range(1, model.njoints):
        joint, placement, body = model.joints[j], model.jointPlacements[j], model.inertias[j]
        free = joint.shortname() == "JointModelFreeFlyer"
        if free != (j == 1):
            raise ParameterError("robot.model", joint.shortname(), "needs one free flyer, the root")
        KM[j, _k.KM_PARENT] = model.parents[j]
        KM[j, _k.KM_TYPE] = _k.J_FREE if free else _k.J_REVOLUTE
        KM[j, _k.KM_IQ], KM[j, _k.KM_IV] = joint.idx_q, joint.idx_v
        KM[j, _k.KM_ROT : _k.KM_ROT + 9] = placement.rotation.ravel()
        KM[j, _k.KM_POS : _k.KM_POS + 3] = placement.translation
        KM[j, _k.KM_ALIGNED] = -1.0
        if not free:
            axis = _axis(joint)
            KM[j, _k.KM_AXIS : _k.KM_AXIS + 3] = axis
            if joint.shortname() in _AXES and np.array_equal(placement.rotation, np.eye(3)):
                KM[j, _k.KM_ALIGNED] = float(np.argmax(axis))
            KM[j, _k.KM_ARMATURE] = model.armature[joint.idx_v]
            KM[j, _k.KM_DAMPING] = model.damping[joint.idx_v]
        KM[j, _k.KM_MASS] = body.mass
        KM[j, _k.KM_LEVER : _k.KM_LEVER + 3] = body.lever
        KM[j, _k.KM_INERTIA : _k.KM_INERTIA + 9] = body.inertia.ravel()
    return KM


class Kinematics:
    """The kinematic state of the robot at one configuration (arrays the kernels fill).

    Attributes:
        KM: Model array (:func:`model_array`).
        oR: (n_joints, 3, 3) ``R_world_joint``.
        op: (n_joints, 3) [m] joint origins in the world.
        JO: (6, nv) joint motion columns at the base origin, world axes.
        jac: (6, nv) the same at the world origin (Pinocchio's ``data.J``).
        KW: Per-joint work array (bodies, subtrees, twists, accelerations, forces).
        ag: (6, nv) centroidal momentum map ``A_G``.
        com: (3,) [m] centre of mass.
        inertia: (3, 3) [kg·m²] locked rotational inertia about the CoM.
        gravity: (3,) [m/s²] gravity vector.
    """

    def __init__(self, model: Any) -> None:
        self.KM = model_array(model)
        n, nv = model.njoints, model.nv
        self.oR = np.zeros((n, 3, 3))
        self.op = np.zeros((n, 3))
        self.JO = np.zeros((6, nv))
        self.jac = np.zeros((6, nv))
        self.KW = np.zeros((n, _k.N_WCOLS))
        self.ag = np.zeros((6, nv))
        self.com = np.zeros(3)
        self.inertia = np.zeros((3, 3))
        self.gravity = np.array(model.gravity.linear, dtype=float)

    @property
    def arrays(self) -> tuple[np.ndarray, ...]:
        """``(KM, oR, op, JO, jac, KW, ag, com, inertia)``: the kernels' arguments, in order."""
        return (
            self.KM,
            self.oR,
            self.op,
            self.JO,
            self.jac,
            self.KW,
            self.ag,
            self.com,
            self.inertia,
        )

    def update(self, q: np.ndarray) -> None:
        """Everything at configuration ``q`` (nq,)."""
        KM, oR, op, JO, jac, KW, ag, com, inertia = self.arrays
        _k.kinematics(KM, q, oR, op, JO, jac, KW, ag, com, inertia)

    def rnea(self, v: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Inverse dynamics (nv,) [N, N·m] at the configuration of the last :meth:`update`."""
        out = np.empty(v.shape[0])
        _k.rnea(self.KM, self.JO, self.KW, self.gravity, v, a, out)
        return out

    def joint_twist(self, v: np.ndarray, joint: int) -> tuple[np.ndarray, np.ndarray]:
        """Joint ``joint``'s twist in its own frame ``(linear [m/s], angular [rad/s])``."""
        lin, ang = np.empty(3), np.empty(3)
        _k.local_twist(self.KM, self.oR, self.op, self.JO, v, joint, lin, ang)
        return lin, ang

    def frame(self, joint: int, placement: Any) -> tuple[np.ndarray, np.ndarray]:
        """``(R_world_frame, p_world_frame [m])`` of a frame on ``joint`` (its ``placement``)."""
        rot = self.oR[joint]
        return rot @ placement.rotation, self.op[joint] + rot @ placement.translation
