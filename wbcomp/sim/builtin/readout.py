"""What the built-in simulator reports: the observation (sensor model) and the ground truth.

Sensors are sampled once per control period (:func:`observe`); the ground truth
(:func:`ground_truth`) is the true state at the time of the last observation.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...interfaces import GroundTruth, ImuReading, Observation, Wrench, frozen_array
from .. import _kernels as _k

#: Which contact body lies below which F/T sensor role.
FT_BODIES = {"l_ft": "l_sole", "r_ft": "r_sole"}

if TYPE_CHECKING:
    from ..simulator import ContactSimulator


def setup_readout(sim: ContactSimulator) -> None:
    """The role frames and F/T sensors the observation and the ground truth read."""
    model, roles = sim.model, sim._roles
    frames = [model.frames[sim._role_fids[r]] for r in roles]
    sim._role_joint = np.array([int(f.parentJoint) for f in frames], dtype=np.int64)
    sim._role_rot_local = np.array([f.placement.rotation for f in frames])
    sim._role_trans_local = np.array([f.placement.translation for f in frames])
    sim._role_rot = np.zeros((len(roles), 3, 3))
    sim._role_pos = np.zeros((3, len(roles)))
    sim._ft_names = tuple(FT_BODIES)
    sim._ft_body = np.array([sim._body_names.index(FT_BODIES[s]) for s in FT_BODIES])
    sim._ft_role = np.array([roles.index(s) for s in FT_BODIES])
    sim._imu = roles.index("imu")
    sim._torso = roles.index("torso")
    sim._obs_size = 2 * sim.nj + 6 * len(FT_BODIES) + 15
    sim._gt_size = sim.nq + sim.nv + 36 + sim.nj + 7 * sim._n_b + 3 * len(roles)


def observe(sim: ContactSimulator) -> Observation:
    """The observation now: one fresh buffer filled by the kernel, read-only views."""
    kin = sim.kin
    buf = np.empty(sim._obs_size)
    _k.observe(
        kin.KM, kin.oR, kin.op, kin.JO, sim._imu_joint, sim._role_joint, sim._role_rot_local,
        sim._role_trans_local, sim._role_pos, sim._role_rot, sim._body_force,
        sim._body_moment, sim._kST, sim._ft_body, sim._ft_role, sim._imu, sim._q,
        sim._v, buf,
    )  # fmt: skip
    buf.flags.writeable = False  # (the views below inherit it)
    nj = sim.nj
    o = 2 * nj
    ft = {}
    for name in sim._ft_names:
        ft[name] = (buf[o : o + 3], buf[o + 3 : o + 6])
        o += 6
    rot, gyro, specific = buf[o : o + 9].reshape(3, 3), buf[o + 9 : o + 12], buf[o + 12 :]
    if sim.sensors.enabled:
        return sim.sensors.observe(sim.t, buf[:nj], buf[nj : 2 * nj], ft, rot, gyro, specific)
    return Observation(
        t=sim.t,
        q_joints=buf[:nj],
        v_joints=buf[nj : 2 * nj],
        ft={k: Wrench(f, m) for k, (f, m) in ft.items()},
        imu=ImuReading(rot, gyro, specific),
    )


def ground_truth(sim: ContactSimulator) -> GroundTruth:
    """The true state at the time of the last observation (one read-only buffer).

    ``contact_forces`` are the period's mean contact force per body (its contact
    impulse over the period divided by ``dt``), like a force plate read through an
    anti-aliasing filter: a sample of the last substep alone would catch a stiff
    impact at a random phase, and its peaks would depend on the substep. The CoPs,
    penetrations and the F/T readings are those of the last substep.
    """
    nq, nv, nj, n_b = sim.nq, sim.nv, sim.nj, sim._n_b
    buf = np.empty(sim._gt_size)
    _k.ground_truth(
        sim._kP, sim._f, sim._body_starts, sim._flat, sim._impulse / sim.dt, sim._kST,
        sim.kin.oR[1], sim._role_rot[sim._torso], sim._role_pos, sim._q, sim._v,
        sim._tau, buf,
    )  # fmt: skip
    buf.flags.writeable = False
    o = nq + nv
    b = o + 36 + nj  # per-body blocks
    names = sim._body_names
    depth_body = sim._with_plates(buf[b + 6 * n_b : b + 7 * n_b].tolist())
    return GroundTruth(
        t=sim.t,
        q=buf[:nq],
        v=buf[nq:o],
        base_position=buf[:3],
        base_orientation=buf[o + 18 + nj : o + 27 + nj].reshape(3, 3),
        base_linear_velocity=buf[o : o + 3],
        base_angular_velocity=buf[o + 3 : o + 6],
        com=buf[o + 6 : o + 9],
        com_velocity=buf[o + 9 : o + 12],
        momentum=buf[o + 12 : o + 18],
        torso_orientation=buf[o + 27 + nj : o + 36 + nj].reshape(3, 3),
        contact_forces=dict(zip(names, buf[b : b + 3 * n_b].reshape(n_b, 3), strict=True)),
        contact_cops=dict(zip(names, buf[b + 3 * n_b : b + 6 * n_b].reshape(n_b, 3), strict=True)),
        penetration=max(depth_body),
        penetration_by_body=dict(zip(names, depth_body, strict=True)),
        joint_torques=buf[o + 18 : o + 18 + nj],
        frames=dict(zip(sim._roles, buf[b + 7 * n_b :].reshape(-1, 3), strict=True)),
        action_forces={k: frozen_array(f) for k, f in sim._action_force.items()},
    )
