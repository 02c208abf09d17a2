"""The kernels' state arrays: joint rows, state vector, flags, matrices and buffers."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .. import _kernels as _k

if TYPE_CHECKING:
    from ..simulator import ContactSimulator


def setup_state_arrays(sim: ContactSimulator) -> None:
    """Joint rows ``JA``, state ``ST``, boxes ``BX``, flags ``FL``, matrices, buffers."""
    cfg, servo, contact, terrain = sim.config, sim.servo, sim.contact, sim.terrain
    JA = np.zeros((_k.N_JROWS, sim.nj))
    JA[_k.QMIN], JA[_k.QMAX], JA[_k.VMAX] = servo.q_min, servo.q_max, servo.v_max
    ST = np.zeros(_k.N_STATE)
    ST[_k.S_WEIGHT : _k.S_WEIGHT + 3] = sim.mass * sim._g
    ST[_k.S_GRAV : _k.S_GRAV + 3] = sim._g
    ST[_k.S_H] = cfg.substep
    ST[_k.S_GROUND] = terrain.config.ground_height
    ST[_k.S_VEPS] = contact.config.slip_velocity
    ST[_k.S_KP], ST[_k.S_KD], ST[_k.S_FF] = servo.kp, servo.kd, servo.ff
    ST[_k.S_DT] = cfg.dt
    ST[_k.S_MASS] = sim.mass
    FL = np.zeros(_k.N_FLAGS, dtype=np.int64)
    FL[_k.F_FLAT] = sim._flat
    FL[_k.F_ANCHOR] = contact.config.friction_model == "anchor"
    FL[_k.F_PROJECT] = sim._project_cone
    FL[_k.F_LIMIT_VEL] = servo.limit_velocity
    FL[_k.F_SIDE] = terrain.config.side_faces
    sim._mats = np.zeros((_k.N_MATS, 6, 6))
    sim._mats[_k.M_LAM, :3, :3] = sim.mass * np.eye(3)
    sim._mats[_k.M_XC] = np.eye(6)
    n, n_f = sim.contact.n_points, sim._mask.shape[1]
    sim._g3 = np.zeros((6, 3, n))
    sim._gf = sim._g3.reshape(6, 3 * n)
    sim._jc = np.zeros((6, sim.nv))
    sim._twists = np.zeros((6, n_f))
    sim._kJA, sim._kST, sim._kFL = JA, ST, FL
    sim._momentum = ST[_k.S_MOM : _k.S_MOM + 6]
    sim._com = ST[_k.S_COM : _k.S_COM + 3]
    sim._wrenches = np.zeros((6, n_f))
    sim._action_wrench_com = np.zeros((6, len(sim.actions)))
    sim._body_force = np.zeros((3, sim._n_b))
    sim._impulse = np.zeros((3, sim._n_b))  # contact impulse of the period [N·s]
    sim._body_moment = np.zeros((3, sim._n_b))
    sim._body_com = ST[_k.S_BCOM : _k.S_BCOM + 3]
    sim._gen_force = np.zeros(sim.nv)
    sim._vbufs = (np.zeros(sim.nv), np.zeros(sim.nv))
    sim._TQ = np.zeros((_k.N_TROWS, sim.nj))
    sim._TQ[_k.T_MAX], sim._TQ[_k.T_WATCH] = sim.servo.tau_max, sim._tau_watch
    # The kernels' leading arguments: the same objects every substep.
    sim._kargs = (
        sim._kP, sim._kPI, sim._g3, sim._jc, sim._twists, sim._mask, JA, ST,
        sim._mats, sim.kin.oR, sim.kin.op, sim.kin.jac, sim._ag, terrain.boxes, FL,
        sim._kPL, sim._impulse, sim._body_starts, sim._threshold,
    )  # fmt: skip
    sim._wrench = ST[_k.S_WRENCH : _k.S_WRENCH + 6]
    # The period kernel's leading arguments (no placements, Jacobians, A_G: in sim.kin).
    readout = (sim._body_force, sim._body_moment, sim._wrenches, sim._gen_force)
    k = sim._kargs
    sim._pargs = (*k[:9], *k[13:19], sim.kin.arrays, readout, sim._TQ)
    sim._trial = (np.empty(sim.nq), np.empty(sim.nv))  # a substep's trial q, v
