"""Compiled (numba) kernels of the contact simulator: the one implementation of its laws.

Each kernel is a plain Python function on preallocated arrays, compiled with
``numba.njit`` when numba is available and run as Python otherwise (or with
``NUMBA_DISABLE_JIT=1``): the compiled function is the reference. The simulator
(:class:`~wbcomp.sim.ContactSimulator`, its parts in :mod:`wbcomp.sim.builtin`) calls:

* :func:`period`: the substeps of a control period in one call (stops at a substep whose
  torques exceed a limit), each one :func:`substep`, the torque check
  (:func:`substep_torques`) and :func:`commit`;
* :func:`substep`: the servo law and its limits (:func:`_servo`), the contact points
  from the joint placements, ``G_i = [I; [r_i]x]``, the frame twists and point
  velocities from the joint Jacobians, the terrain penetration (flat ground or yawed,
  tilted boxes) and the soles' plate contacts (:func:`plate_slots`), the penalty forces with
  anchor or viscous friction and the contact wrench (:func:`contact_forces`, phase 1);
  the linearly implicit 6×6 momentum step, the force correction, the release of pulling
  points (and the optional cone projection), the base velocity and the free-flyer
  integration (:func:`_implicit_step`, phase 2);
* :func:`kinematics`: joint placements, Jacobians, the centroidal map ``A_G``, CoM and
  locked inertia (Pinocchio's ``computeJointJacobians`` and ``ccrba``, to rounding);
  :func:`rnea`: inverse dynamics; :func:`local_twist`: a joint's twist;
* :func:`commit`: the kinematics at the new configuration, then :func:`finish` (the
  centroidal quantities, Λ, CoM, X_c, and the base velocity consistent with the momentum);
* :func:`aggregate`: per-body wrenches and the generalized contact forces ``Jᵀ w``;
* :func:`base_coupling`: the joint torques of a base-acceleration correction (the
  velocity-product terms the momentum form of the base rows leaves out);
* :func:`update_active`: all contact points, and the bodies near the terrain;
* :func:`begin_period`, :func:`end_period`: the commanded line and the servo's position
  limit check; the torque watch and the divergence checks;
* :func:`observe`: the role frames, F/T wrenches and IMU readings of the observation;
* :func:`ground_truth`: the ground-truth vectors, per-body CoPs and penetrations.

Joint placements are the kernels' own arrays ``oR`` (n_joints, 3, 3) and ``op``
(n_joints, 3), indexed by Pinocchio's joint id (:func:`kinematics` fills them).
Everything else is passed in arrays laid out by the row constants below. Every kernel
and every helper it calls live in this file, so numba's on-disk cache (``cache=True``,
keyed on this file) cannot go stale.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

numba: Any
try:
    import numba
except ImportError:  # pragma: no cover - numba is a dependency
    numba = None

__all__ = [
    "aggregate",
    "base_coupling",
    "begin_period",
    "centroidal",
    "contact_forces",
    "end_period",
    "finish",
    "ground_truth",
    "hard_stops",
    "integrate",
    "joint_torques",
    "observe",
    "penetration",
    "plate_penetration",
    "plate_slots",
    "plate_vertices",
    "point_forces",
    "project_cone",
    "substep",
    "update_active",
]

# Rows of the per-point float array P (n_rows, n_points).
K_N, C_N, K_T, C_T, MU, INV_KT, GAIN_N, GAIN_T = range(8)
LOC = 8  # 8..10: the point in its parent joint's frame [m]
PTS = 11  # 11..13: world position [m]
VEL = 14  # 14..16: world velocity [m/s]
ANC = 17  # 17..19: stick anchor [m]
FSTAR = 20  # 20..22: trial (uncorrected) force [N]
FORCE = 23  # 23..25: corrected force [N]
GAINS = 26  # 26..28: velocity gains (b, b, a) [N·s/m]
FN = 29  # normal force [N]
DEPTH = 30  # penetration [m]
NORMAL = 31  # 31..33: outward unit normal
FEAT = 34  # plate slot: the terrain feature it holds (box * 24 + vertex kind), -1: none
N_PROWS = 35
# Columns of the plate array PL (n_plates, N_PLCOLS): the soles' plate slots.
PL_JOINT, PL_LO, PL_HI = range(3)  # placement index; the plate's slot columns lo..hi-1
PL_CORNERS = 3  # 3..14: the (4, 3) sole corners [m] in the joint frame
PL_DMAX = 15  # [m] deepest feature a slot takes (deeper: a side face's business)
PL_DRIFT = 16  # [m] slip of a slot's material point from its feature before it re-seats
PL_KLINE = 17  # [N/m²] stiffness per metre of terrain edge under the plate (plates.py)
PL_KPOINT = 18  # [N/m] stiffness of a slot apart from its edges' (plates.py)
PL_TAU = 19  # [s] normal damping / normal stiffness of a slot or a shared own point
PL_KT = 20  # tangential / normal stiffness of a slot
PL_CT = 21  # tangential / normal damping of a slot
PL_H = 22  # [s] integration step of the slots' velocity gains
PL_OWN = 23  # first column of the sole's own points (they end at PL_LO)
PL_KFLAT = 24  # [N/m] the sole's flat stiffness, shared by its own points in contact
PL_KMAX = 25  # [N/m] the most of it one contact takes
PL_COWN = 26  # [N·s/m] one own point's normal damper (a shared contact's, in √ of its share)
N_PLCOLS = 27
# Rows of the per-point int array PI (3, n_points): body, placement (index into rots), active.
BODY, JOINT, ACTIVE = range(3)
# Rows of the per-joint array JA (n_rows, n_joints).
QMIN, QMAX, VMAX, PREV, SLOPE, QJ, VJ, CMD = range(8)
N_JROWS = 8
# Entries of the state vector ST.
S_MOM = 0  # 0..5 centroidal momentum (committed)
S_MOMNEW = 6  # 6..11 momentum after this substep's implicit step
S_WRENCH = 12  # 12..17 contact wrench about the CoM + weight (+ actions)
S_AGJDVJ = 18  # 18..23 A_Gj Δv_j
S_COM = 24  # 24..26 CoM
S_BCOM = 27  # 27..29 CoM the body moments are taken about
S_WEIGHT = 30  # 30..32 m g
S_H = 33  # substep [s]
S_GROUND = 34  # ground height [m]
S_VEPS = 35  # viscous slip velocity [m/s]
S_KP, S_KD, S_FF = 36, 37, 38  # servo gains
S_GRAV = 39  # 39..41 gravity vector (for the IMU)
S_IMUV = 42  # 42..44 IMU velocity at the last observation (world) [m/s]
S_HASPREV = 45  # 1.0 once S_IMUV holds a velocity
S_DT = 46  # control period [s]
S_MASS = 47  # total mass [kg]
N_STATE = 48
# Matrices MATS (n, 6, 6).
M_LAM, M_XC, M_WORK = range(3)
N_MATS = 3
# Flags FL (int).
F_FLAT, F_ANCHOR, F_PROJECT, F_LIMIT_VEL, F_SIDE = range(5)
N_FLAGS = 5
# Boxes BX (9, n_boxes): footprint centre and half sizes, top height at the centre,
# cosine and sine of the yaw, cosine and sine of the slope (the tilt about the box's y axis).
B_CX, B_CY, B_HX, B_HY, B_TOP, B_COS, B_SIN, B_PCOS, B_PSIN = range(9)
N_BROWS = 9


def _njit(fn: Any) -> Any:
    if numba is None:  # pragma: no cover
        return fn
    return numba.njit(cache=True, fastmath=False, error_model="numpy")(fn)


@_njit
def _solve6(a: np.ndarray, b: np.ndarray, x: np.ndarray) -> None:  # pragma: no cover
    """Solve ``a x = b`` (6×6, Gaussian elimination with partial pivoting; a, b destroyed)."""
    for k in range(6):
        p = k
        m = abs(a[k, k])
        for i in range(k + 1, 6):
            if abs(a[i, k]) > m:
                m = abs(a[i, k])
                p = i
        if p != k:
            for j in range(6):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
        piv = a[k, k]
        for i in range(k + 1, 6):
            lk = a[i, k] / piv
            if lk != 0.0:
                for j in range(k + 1, 6):
                    a[i, j] -= lk * a[k, j]
                b[i] -= lk * b[k]
    for i in range(5, -1, -1):
        s = b[i]
        for j in range(i + 1, 6):
            s -= a[i, j] * x[j]
        x[i] = s / a[i, i]


@_njit
def _base_velocity(
    ag: np.ndarray, mom: np.ndarray, vnew: np.ndarray, work: np.ndarray
) -> None:  # pragma: no cover
    """``vnew[:6] = A_Gb⁻¹ (h_G − A_Gj vnew[6:])``."""
    nv = vnew.shape[0]
    rhs = np.empty(6)
    x = np.empty(6)
    for r in range(6):
        s = 0.0
        for k in range(6, nv):
            s += ag[r, k] * vnew[k]
        rhs[r] = mom[r] - s
        for c in range(6):
            work[r, c] = ag[r, c]
    _solve6(work, rhs, x)
    for r in range(6):
        vnew[r] = x[r]


@_njit
def base_coupling(
    rot: np.ndarray,
    pos: np.ndarray,
    com: np.ndarray,
    ag: np.ndarray,
    r_b: np.ndarray,
    work: np.ndarray,
    out: np.ndarray,
) -> None:  # pragma: no cover
    """``out = M_jb M_bb⁻¹ r_b`` from the centroidal map (ContactSimulator._base_coupling).

    ``u = X* r_b`` (the base-frame wrench ``r_b`` at the CoM, world axes), ``δ = A_Gb⁻¹ u``,
    the twist ``δ`` carried to the CoM in world axes, then ``A_Gjᵀ`` of it. ``rot``, ``pos``:
    the base placement ``R_world_base`` and its origin [m].
    """
    a0 = pos[0] - com[0]
    a1 = pos[1] - com[1]
    a2 = pos[2] - com[2]
    u = np.empty(6)
    for r in range(3):
        u[r] = rot[r, 0] * r_b[0] + rot[r, 1] * r_b[1] + rot[r, 2] * r_b[2]
        u[3 + r] = rot[r, 0] * r_b[3] + rot[r, 1] * r_b[4] + rot[r, 2] * r_b[5]
    u[3] += a1 * u[2] - a2 * u[1]
    u[4] += a2 * u[0] - a0 * u[2]
    u[5] += a0 * u[1] - a1 * u[0]
    for r in range(6):
        for c in range(6):
            work[r, c] = ag[r, c]
    delta = np.empty(6)
    _solve6(work, u, delta)
    tw = np.empty(6)
    for r in range(3):
        tw[r] = rot[r, 0] * delta[0] + rot[r, 1] * delta[1] + rot[r, 2] * delta[2]
        tw[3 + r] = rot[r, 0] * delta[3] + rot[r, 1] * delta[4] + rot[r, 2] * delta[5]
    tw[0] += a1 * tw[5] - a2 * tw[4]
    tw[1] += a2 * tw[3] - a0 * tw[5]
    tw[2] += a0 * tw[4] - a1 * tw[3]
    nv = ag.shape[1]
    for k in range(6, nv):
        s = 0.0
        for r in range(6):
            s += ag[r, k] * tw[r]
        out[k - 6] = s


@_njit
def _points(
    P: np.ndarray, PI: np.ndarray, rots: Any, trans: Any, all_points: bool
) -> None:  # pragma: no cover
    """World positions of the active (or all) points from their joints' placements."""
    rot = rots[0]
    pos = trans[0]
    for i in range(P.shape[1]):
        if i == 0 or PI[JOINT, i] != PI[JOINT, i - 1]:  # (points are stacked by body)
            rot = rots[PI[JOINT, i]]
            pos = trans[PI[JOINT, i]]
        if all_points or PI[ACTIVE, i]:
            lx = P[LOC, i]
            ly = P[LOC + 1, i]
            lz = P[LOC + 2, i]
            for r in range(3):
                P[PTS + r, i] = rot[r, 0] * lx + rot[r, 1] * ly + rot[r, 2] * lz + pos[r]


@_njit
def update_active(
    P: np.ndarray, PI: np.ndarray, rots: Any, trans: Any, starts: np.ndarray, threshold: float
) -> None:  # pragma: no cover
    """Every point from the placements; bodies whose lowest point is below ``threshold`` active."""
    _points(P, PI, rots, trans, True)
    n = P.shape[1]
    nb = starts.shape[0]
    for b in range(nb):
        lo = starts[b]
        hi = starts[b + 1] if b + 1 < nb else n
        z = P[PTS + 2, lo]
        for i in range(lo + 1, hi):
            zi = P[PTS + 2, i]
            if zi < z or zi != zi:
                z = zi
            if z != z:
                break
        near = 1 if z < threshold else 0
        for i in range(lo, hi):
            PI[ACTIVE, i] = near


@_njit
def _box_local(
    BX: np.ndarray, j: int, x: float, y: float
) -> tuple[float, float]:  # pragma: no cover
    """The point ``(x, y)`` [m] in box ``j``'s frame (centre origin, yawed axes)."""
    dx = x - BX[B_CX, j]
    dy = y - BX[B_CY, j]
    c = BX[B_COS, j]
    s = BX[B_SIN, j]
    return c * dx + s * dy, c * dy - s * dx


@_njit
def _box_faces(
    BX: np.ndarray, j: int, x: float, y: float, z: float
) -> tuple[float, float, float, float, float]:  # pragma: no cover
    """The point ``(x, y, z)`` [m] against box ``j`` (yawed, tilted by its slope).

    Returns ``(tp, sx, sy, u, w)`` [m]: its depths below the top face, inside the end faces
    and inside the long sides (> 0: inside), and its coordinates along the box's tilted x
    axis and its y axis, from the top face's centre.
    """
    dx, w = _box_local(BX, j, x, y)
    pc = BX[B_PCOS, j]
    ps = BX[B_PSIN, j]
    h = z - BX[B_TOP, j]
    u = pc * dx + ps * h
    tp = ps * dx - pc * h
    return tp, BX[B_HX, j] / pc - abs(u), BX[B_HY, j] - abs(w), u, w


@_njit
def _box_normal(
    BX: np.ndarray, j: int, x: float, y: float, z: float, side: bool
) -> tuple[float, float, float]:  # pragma: no cover
    """World outward normal of box ``j``'s face nearest the point inside it.

    Without ``side`` faces, the top face's normal.
    """
    tp, sx, sy, u, w = _box_faces(BX, j, x, y, z)
    pc = BX[B_PCOS, j]
    ps = BX[B_PSIN, j]
    lx = -ps  # the top face's normal, in the box's (x, y) axes and z
    ly = 0.0
    nz = pc
    if side and sx < tp and sx <= sy:  # an end face, leaning with the slope
        sg = 1.0 if u > 0.0 else (-1.0 if u < 0.0 else 0.0)
        lx = pc * sg
        nz = ps * sg
    elif side and sy < tp and sy < sx:
        lx = 0.0
        ly = 1.0 if w > 0.0 else (-1.0 if w < 0.0 else 0.0)
        nz = 0.0
    return BX[B_COS, j] * lx - BX[B_SIN, j] * ly, BX[B_SIN, j] * lx + BX[B_COS, j] * ly, nz


@_njit
def _terrain(P: np.ndarray, BX: np.ndarray, ground: float, side: bool) -> None:  # pragma: no cover
    """Depth and outward normal of every point (ground and boxes, Terrain.penetration)."""
    n = P.shape[1]
    nbox = BX.shape[1]
    for i in range(n):
        x = P[PTS, i]
        y = P[PTS + 1, i]
        z = P[PTS + 2, i]
        depth = ground - z
        nx = 0.0
        ny = 0.0
        nz = 1.0
        best = -1
        d_best = -np.inf
        for j in range(nbox):
            tp, sx, sy, _, _ = _box_faces(BX, j, x, y, z)
            if not (sx > 0.0 and sy > 0.0 and tp > 0.0):
                continue
            if side:
                m = sx if sx < sy else sy
                d = tp if tp < m else m
            else:
                d = tp
            if best < 0 or d > d_best:
                best = j
                d_best = d
        if best >= 0 and d_best > depth:
            depth = d_best
            nx, ny, nz = _box_normal(BX, best, x, y, z, side)
        P[DEPTH, i] = depth
        P[NORMAL, i] = nx
        P[NORMAL + 1, i] = ny
        P[NORMAL + 2, i] = nz


@_njit
def _box_top(BX: np.ndarray, j: int, x: float, y: float) -> float:  # pragma: no cover
    """Height [m] of box ``j``'s (tilted) top face above the point ``(x, y)`` [m]."""
    u, _ = _box_local(BX, j, x, y)
    return BX[B_TOP, j] + u * BX[B_PSIN, j] / BX[B_PCOS, j]


@_njit
def _box_corners(BX: np.ndarray, j: int, out: np.ndarray) -> None:  # pragma: no cover
    """The (4, 2) [m] world xy of box ``j``'s top corners, counter-clockwise."""
    c = BX[B_COS, j]
    s = BX[B_SIN, j]
    hx = BX[B_HX, j]
    hy = BX[B_HY, j]
    for k in range(4):
        u = hx if k == 0 or k == 3 else -hx
        w = hy if k < 2 else -hy
        out[k, 0] = BX[B_CX, j] + c * u - s * w
        out[k, 1] = BX[B_CY, j] + s * u + c * w


@_njit
def _inside_quad(Q: np.ndarray, x: float, y: float) -> bool:  # pragma: no cover
    """Whether ``(x, y)`` lies strictly inside the convex quadrilateral ``Q`` (4, ≥2)."""
    sign = 0.0
    for k in range(4):
        a = Q[k]
        b = Q[(k + 1) % 4]
        cr = (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0])
        if cr == 0.0 or (sign != 0.0 and cr * sign < 0.0):
            return False
        sign = cr
    return True


@_njit
def _crossing(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray
) -> tuple[bool, float, float]:  # pragma: no cover
    """Whether the xy segments ``ab`` and ``cd`` cross, and where [m]."""
    rx = b[0] - a[0]
    ry = b[1] - a[1]
    sx = d[0] - c[0]
    sy = d[1] - c[1]
    den = rx * sy - ry * sx
    if den == 0.0:
        return False, 0.0, 0.0
    qx = c[0] - a[0]
    qy = c[1] - a[1]
    t = (qx * sy - qy * sx) / den
    u = (qx * ry - qy * rx) / den
    if t < 0.0 or t > 1.0 or u < 0.0 or u > 1.0:
        return False, 0.0, 0.0
    return True, a[0] + t * rx, a[1] + t * ry


@_njit
def plate_vertices(C: np.ndarray, BX: np.ndarray, j: int, V: np.ndarray) -> int:  # pragma: no cover
    """Vertices of box ``j``'s top face over the plate ``C`` and their depths.

    The plate is the flat quadrilateral of the world corners ``C`` (4, 3) [m] (in
    order around it); the box top face and the plate, seen from above, overlap in a
    convex polygon whose vertices are the box's top corners inside the plate, the plate's
    corners inside the box and the crossings of their edges. The depth of the box top
    through the plate is affine over the overlap, so its largest value is at one of them.

    Args:
        C: (4, 3) [m] plate corners.
        BX: The boxes (:class:`~wbcomp.sim.terrain.Terrain`).
        j: Box index.
        V: (24, 4) output rows: x, y [m], depth [m] (box top above the plate face,
            vertically; > 0: through it), kind (0-3 box corner, 4-7 plate corner,
            8-23 edge crossing).

    Returns:
        The number of rows of ``V`` filled.
    """
    e0 = C[1] - C[0]
    e1 = C[3] - C[0]
    nx = e0[1] * e1[2] - e0[2] * e1[1]
    ny = e0[2] * e1[0] - e0[0] * e1[2]
    nz = e0[0] * e1[1] - e0[1] * e1[0]
    norm = math.sqrt(nx * nx + ny * ny + nz * nz)
    if norm == 0.0 or abs(nz) < 0.2 * norm:  # a plate on its side has no top view
        return 0
    B = np.empty((4, 2))
    _box_corners(BX, j, B)
    m = 0
    for k in range(4):
        if _inside_quad(C, B[k, 0], B[k, 1]):
            V[m, 0] = B[k, 0]
            V[m, 1] = B[k, 1]
            V[m, 3] = k
            m += 1
    for k in range(4):
        u, w = _box_local(BX, j, C[k, 0], C[k, 1])
        if abs(u) < BX[B_HX, j] and abs(w) < BX[B_HY, j]:
            V[m, 0] = C[k, 0]
            V[m, 1] = C[k, 1]
            V[m, 3] = 4 + k
            m += 1
    for k in range(4):
        for e in range(4):
            hit, x, y = _crossing(B[k], B[(k + 1) % 4], C[e], C[(e + 1) % 4])
            if hit:
                V[m, 0] = x
                V[m, 1] = y
                V[m, 3] = 8 + 4 * k + e
                m += 1
    for i in range(m):
        face = C[0, 2] - (nx * (V[i, 0] - C[0, 0]) + ny * (V[i, 1] - C[0, 1])) / nz
        V[i, 2] = _box_top(BX, j, V[i, 0], V[i, 1]) - face
    return m


@_njit
def _footprint_overlap(C: np.ndarray, BX: np.ndarray, j: int) -> float:  # pragma: no cover
    """Least horizontal shift [m] separating plate ``C``'s top view from box ``j``'s footprint.

    The separating-axis test on the two parallelograms' edge normals (the box's axes and
    the plate's projected edges): the smallest overlap of their projections (<= 0: apart).
    """
    B = np.empty((4, 2))
    _box_corners(BX, j, B)
    axes = np.empty((4, 2))
    axes[0, 0], axes[0, 1] = BX[B_COS, j], BX[B_SIN, j]
    axes[1, 0], axes[1, 1] = -BX[B_SIN, j], BX[B_COS, j]
    for a, e in ((2, 1), (3, 3)):
        ex = C[e, 0] - C[0, 0]
        ey = C[e, 1] - C[0, 1]
        norm = math.hypot(ex, ey)
        axes[a, 0] = -ey / norm if norm > 0.0 else 0.0
        axes[a, 1] = ex / norm if norm > 0.0 else 0.0
    least = np.inf
    for a in range(4):
        lo_c = np.inf
        hi_c = -np.inf
        lo_b = np.inf
        hi_b = -np.inf
        for k in range(4):
            pc = axes[a, 0] * C[k, 0] + axes[a, 1] * C[k, 1]
            pb = axes[a, 0] * B[k, 0] + axes[a, 1] * B[k, 1]
            lo_c, hi_c = min(lo_c, pc), max(hi_c, pc)
            lo_b, hi_b = min(lo_b, pb), max(hi_b, pb)
        overlap = min(hi_c - lo_b, hi_b - lo_c)
        least = min(least, overlap)
    return least


@_njit
def plate_penetration(C: np.ndarray, BX: np.ndarray, ground: float) -> float:  # pragma: no cover
    """Largest depth [m] of the terrain through the plate of corners ``C`` (4, 3) [m].

    The ground against the plate's corners; every box against the plate: the least of
    the box top's largest height over the plate's face (:func:`plate_vertices`) and the
    horizontal shift that clears the box's footprint (:func:`_footprint_overlap`), so a
    plate pressed against a box's side over a sliver of its top view counts that sliver,
    as the box's side face does; 0 when nothing reaches through the plate's face.
    """
    depth = 0.0
    for k in range(4):
        d = ground - C[k, 2]
        if d > depth:
            depth = d
    V = np.empty((24, 4))
    for j in range(BX.shape[1]):
        m = plate_vertices(C, BX, j, V)
        top = 0.0
        for i in range(m):
            if V[i, 2] > top:
                top = V[i, 2]
        if top > depth:
            top = min(top, _footprint_overlap(C, BX, j))
            depth = max(depth, top)
    return depth


@_njit
def _plate_pose(
    PL: np.ndarray, p: int, rots: Any, trans: Any, C: np.ndarray
) -> np.ndarray:  # pragma: no cover
    """World corners ``C`` (4, 3) [m] of plate ``p``; returns its unit normal (into the foot)."""
    rot = rots[int(PL[p, PL_JOINT])]
    pos = trans[int(PL[p, PL_JOINT])]
    for k in range(4):
        o = PL_CORNERS + 3 * k
        for r in range(3):
            C[k, r] = (
                pos[r] + rot[r, 0] * PL[p, o] + rot[r, 1] * PL[p, o + 1] + rot[r, 2] * PL[p, o + 2]
            )
    e0 = C[1] - C[0]
    e1 = C[3] - C[0]
    n = np.array(
        [
            e0[1] * e1[2] - e0[2] * e1[1],
            e0[2] * e1[0] - e0[0] * e1[2],
            e0[0] * e1[1] - e0[1] * e1[0],
        ]
    )
    return n / math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])


@_njit
def _edge_shares(
    BX: np.ndarray, j: int, V: np.ndarray, m: int, S: np.ndarray
) -> None:  # pragma: no cover
    """Length [m] of box ``j``'s top edges under the plate lumped at each vertex of ``V``.

    Each box top edge runs under the plate between two vertices of :func:`plate_vertices`
    (box corners inside the plate, crossings with the plate's edges). Of the part of it
    that reaches through the plate (depth > 0, affine along the edge), each end takes
    half: ``S[i]`` sums the halves at vertex ``i`` (0 at the plate's own corners), so
    that springs ``k_l S[i]`` at the ends give the force of a line foundation of
    stiffness ``k_l`` [N/m²] along the edges (the trapezoidal rule, exact for the force).
    """
    B = np.empty((4, 2))
    _box_corners(BX, j, B)
    for i in range(m):
        S[i] = 0.0
    for k in range(4):
        ex = B[(k + 1) % 4, 0] - B[k, 0]
        ey = B[(k + 1) % 4, 1] - B[k, 1]
        lo = -1
        hi = -1
        for i in range(m):
            kind = int(V[i, 3])
            on = kind == k or kind == (k + 1) % 4 or (kind >= 8 + 4 * k and kind < 12 + 4 * k)
            if not on:
                continue
            t = ex * V[i, 0] + ey * V[i, 1]
            if lo < 0 or t < ex * V[lo, 0] + ey * V[lo, 1]:
                lo = i
            if hi < 0 or t > ex * V[hi, 0] + ey * V[hi, 1]:
                hi = i
        if lo < 0 or lo == hi:
            continue
        length = math.hypot(V[hi, 0] - V[lo, 0], V[hi, 1] - V[lo, 1])
        da = V[lo, 2]
        db = V[hi, 2]
        if da > 0.0 and db > 0.0:
            S[lo] += 0.5 * length
            S[hi] += 0.5 * length
        elif da > 0.0:
            S[lo] += 0.5 * length * da / (da - db)
        elif db > 0.0:
            S[hi] += 0.5 * length * db / (db - da)


@_njit
def _plate_candidates(
    C: np.ndarray, BX: np.ndarray, dmax: float, nz: float, CAND: np.ndarray
) -> int:  # pragma: no cover
    """Box-top features reaching through plate ``C``: x, y [m], depth [m], feature id, share [m].

    The box top corners over the plate and the crossings of the box top edges with the
    plate's edges (its own corners are contact points already), ``0 < depth < dmax``
    along the plate's normal and no deeper than the plate overlaps the box's footprint
    (deeper, the box's side face is nearer, as in :func:`plate_penetration`), each with
    its share of the edge length under the plate (:func:`_edge_shares`).
    """
    V = np.empty((24, 4))
    S = np.empty(24)
    cx = 0.25 * (C[0, 0] + C[1, 0] + C[2, 0] + C[3, 0])
    cy = 0.25 * (C[0, 1] + C[1, 1] + C[2, 1] + C[3, 1])
    reach = 0.0
    for k in range(4):
        d = math.hypot(C[k, 0] - cx, C[k, 1] - cy)
        reach = d if d > reach else reach
    nc = 0
    for j in range(BX.shape[1]):
        if math.hypot(BX[B_CX, j] - cx, BX[B_CY, j] - cy) > reach + BX[B_HX, j] + BX[B_HY, j]:
            continue
        m = plate_vertices(C, BX, j, V)
        _edge_shares(BX, j, V, m, S)
        side = _footprint_overlap(C, BX, j)
        for i in range(m):
            kind = V[i, 3]
            d = V[i, 2] * nz
            if (kind >= 4.0 and kind < 8.0) or not (d > 0.0 and d < dmax and S[i] > 0.0):
                continue
            if d > side:  # a sliver of the box's top view: its side face's business
                continue
            if nc >= CAND.shape[0]:
                continue
            CAND[nc, 0] = V[i, 0]
            CAND[nc, 1] = V[i, 1]
            CAND[nc, 2] = d
            CAND[nc, 3] = 24.0 * j + kind
            CAND[nc, 4] = S[i]
            nc += 1
    return nc


@_njit
def _share(P: np.ndarray, PL: np.ndarray, p: int) -> None:  # pragma: no cover
    """Every contact of the sole (own points and slots) shares its flat stiffness by depth.

    Contact ``i`` of depth ``d_i > 0`` gets ``k_i = min(K d_i / Σ d_j, PL_KMAX)``
    (``K = PL_KFLAT``, its force ``K d_i² / Σ d_j`` below the cap), its stick spring in
    the sole's ratio, and a damper that keeps an own point's damping ratio,
    ``c_i = c (k_i / k)^½`` (``c = PL_COWN``, ``k = K / n`` of the n own points): flat on
    a face each own point has the robot's own values; on one edge, a block or a corner
    the contacts there carry the whole plate's ``K``, continuously as contacts come and
    go.
    """
    lo = int(PL[p, PL_OWN])
    hi = int(PL[p, PL_HI])
    total = 0.0
    for i in range(lo, hi):
        if P[DEPTH, i] > 0.0:
            total += P[DEPTH, i]
    if not total > 0.0:
        return
    k_own = PL[p, PL_KFLAT] / (PL[p, PL_LO] - PL[p, PL_OWN])
    for i in range(lo, hi):
        if P[DEPTH, i] > 0.0:
            k = min(PL[p, PL_KFLAT] * P[DEPTH, i] / total, PL[p, PL_KMAX])
            _point_stiffness(P, i, PL, p, k, PL[p, PL_COWN] * math.sqrt(k / k_own))


@_njit
def _point_stiffness(
    P: np.ndarray, c: int, PL: np.ndarray, p: int, k: float, cn: float
) -> None:  # pragma: no cover
    """Point ``c``'s spring ``k`` [N/m] and damper ``cn`` [N·s/m]; its stick spring, damper too.

    The stick spring and its damper keep the sole's ratios to ``k`` and ``cn``.
    """
    kt = PL[p, PL_KT] * k
    ct = PL[p, PL_CT] * cn
    h = PL[p, PL_H]
    P[K_N, c] = k
    P[C_N, c] = cn
    P[K_T, c] = kt
    P[C_T, c] = ct
    P[INV_KT, c] = 1.0 / kt if kt > 0.0 else 0.0
    P[GAIN_N, c] = cn + h * k
    P[GAIN_T, c] = ct + h * kt


@_njit
def _slot_stiffness(
    P: np.ndarray, c: int, PL: np.ndarray, p: int, share: float
) -> None:  # pragma: no cover
    """Slot ``c``'s own law (without ``plate_share``), its damper in the sole's ratio.

    A point contact (``PL_KPOINT``) plus the line foundation of ``share`` [m] of terrain
    edge (``PL_KLINE``).
    """
    k = PL[p, PL_KPOINT] + PL[p, PL_KLINE] * share
    _point_stiffness(P, c, PL, p, k, PL[p, PL_TAU] * k)


@_njit
def _seat(
    P: np.ndarray,
    c: int,
    C: np.ndarray,
    n: np.ndarray,
    x: float,
    y: float,
    rot: np.ndarray,
    pos: np.ndarray,
) -> None:  # pragma: no cover
    """Put slot ``c``'s material point on the plate face above ``(x, y)``; its anchor follows."""
    z = C[0, 2] - (n[0] * (x - C[0, 0]) + n[1] * (y - C[0, 1])) / n[2]
    w = (x, y, z)
    for r in range(3):
        P[ANC + r, c] += w[r] - P[PTS + r, c]
        P[PTS + r, c] = w[r]
    for r in range(3):
        P[LOC + r, c] = (
            rot[0, r] * (w[0] - pos[0]) + rot[1, r] * (w[1] - pos[1]) + rot[2, r] * (w[2] - pos[2])
        )


@_njit
def plate_slots(
    P: np.ndarray, PL: np.ndarray, BX: np.ndarray, rots: Any, trans: Any
) -> None:  # pragma: no cover
    """The soles' plate slots: terrain features under each sole as its contact points.

    Each box-top feature reaching through a sole (:func:`_plate_candidates`) is held by
    one slot of that sole: a material point of the sole's face above the feature, with
    the feature's depth and the sole's normal, so a block between the sole's own points
    carries it and several features transmit a friction moment. With ``PL_KFLAT`` > 0
    the slots and the sole's own points in contact share the sole's flat stiffness
    (:func:`_share`); else a slot's spring is its own law (:func:`_slot_stiffness`). A slot
    keeps its feature while it lasts (its stick anchor too), re-seats over it when its
    material point has slipped more than ``PL_DRIFT``, and frees when the feature is gone.
    """
    C = np.empty((4, 3))
    CAND = np.empty((96, 5))
    used = np.zeros(96, dtype=np.bool_)
    for p in range(PL.shape[0]):
        n = _plate_pose(PL, p, rots, trans, C)
        rot = rots[int(PL[p, PL_JOINT])]
        pos = trans[int(PL[p, PL_JOINT])]
        lo = int(PL[p, PL_LO])
        hi = int(PL[p, PL_HI])
        nc = _plate_candidates(C, BX, PL[p, PL_DMAX], n[2], CAND)
        used[:nc] = False
        for c in range(lo, hi):
            for r in range(3):
                P[PTS + r, c] = (
                    rot[r, 0] * P[LOC, c]
                    + rot[r, 1] * P[LOC + 1, c]
                    + rot[r, 2] * P[LOC + 2, c]
                    + pos[r]
                )
            found = -1
            if P[FEAT, c] >= 0.0:
                for i in range(nc):
                    if not used[i] and CAND[i, 3] == P[FEAT, c]:
                        found = i
                        break
            if found < 0:
                P[FEAT, c] = -1.0
                P[DEPTH, c] = -1.0
                continue
            used[found] = True
            P[DEPTH, c] = CAND[found, 2]
            _slot_stiffness(P, c, PL, p, CAND[found, 4])
            if (
                math.hypot(P[PTS, c] - CAND[found, 0], P[PTS + 1, c] - CAND[found, 1])
                > PL[p, PL_DRIFT]
            ):
                _seat(P, c, C, n, CAND[found, 0], CAND[found, 1], rot, pos)
        c = lo
        for i in range(nc):
            if used[i]:
                continue
            while c < hi and P[FEAT, c] >= 0.0:
                c += 1
            if c >= hi:
                break
            P[FEAT, c] = CAND[i, 3]
            P[DEPTH, c] = CAND[i, 2]
            _slot_stiffness(P, c, PL, p, CAND[i, 4])
            _seat(P, c, C, n, CAND[i, 0], CAND[i, 1], rot, pos)
            for r in range(3):
                P[ANC + r, c] = P[PTS + r, c]
        for c in range(lo, hi):
            for r in range(3):
                P[NORMAL + r, c] = n[r]
        if PL[p, PL_KFLAT] > 0.0:
            _share(P, PL, p)


@_njit
def _forces_flat(
    P: np.ndarray, ground: float, anchor: bool, v_eps: float, last: bool
) -> None:  # pragma: no cover
    """ContactModel.forces_flat: trial forces, normal forces, gains; anchors updated."""
    n = P.shape[1]
    for i in range(n):
        P[ANC + 2, i] = ground
        pz = P[PTS + 2, i]
        t0 = P[K_T, i] * (P[ANC, i] - P[PTS, i]) - P[C_T, i] * P[VEL, i]
        t1 = P[K_T, i] * (P[ANC + 1, i] - P[PTS + 1, i]) - P[C_T, i] * P[VEL + 1, i]
        fn = P[K_N, i] * (ground - pz) - P[C_N, i] * P[VEL + 2, i]
        pressed = 1.0 if (fn > 0.0 and pz < ground) else 0.0
        fn = fn * pressed
        P[GAINS + 2, i] = P[GAIN_N, i] * pressed
        if anchor:
            mag = math.sqrt(t0 * t0 + t1 * t1)
            scale = P[MU, i] * fn / (mag + 1e-300)
            if scale >= 1.0:
                scale = 1.0
            free = scale < 1.0
            t0 = t0 * scale
            t1 = t1 * scale
            if free:
                P[ANC, i] = P[PTS, i] + P[INV_KT, i] * t0
                P[ANC + 1, i] = P[PTS + 1, i] + P[INV_KT, i] * t1
                g = 0.0
            else:
                g = P[GAIN_T, i]
            P[GAINS, i] = g
            P[GAINS + 1, i] = g
        else:
            vx = P[VEL, i]
            vy = P[VEL + 1, i]
            speed = math.sqrt(vx * vx + vy * vy)
            b = P[MU, i] * fn / (speed if speed >= v_eps or speed != speed else v_eps)
            t0 = -b * vx
            t1 = -b * vy
            P[GAINS, i] = b
            P[GAINS + 1, i] = b
        P[FSTAR, i] = t0
        P[FSTAR + 1, i] = t1
        P[FSTAR + 2, i] = fn
        P[FN, i] = fn
        if last:
            P[DEPTH, i] = ground - pz


@_njit
def _forces_general(P: np.ndarray, anchor: bool, v_eps: float) -> None:  # pragma: no cover
    """ContactModel.forces with explicit normals (terrain with boxes)."""
    n = P.shape[1]
    for i in range(n):
        n0 = P[NORMAL, i]
        n1 = P[NORMAL + 1, i]
        n2 = P[NORMAL + 2, i]
        v0 = P[VEL, i]
        v1 = P[VEL + 1, i]
        v2 = P[VEL + 2, i]
        vn = v0 * n0 + v1 * n1 + v2 * n2
        depth = P[DEPTH, i]
        fn = P[K_N, i] * depth - P[C_N, i] * vn
        pressed = 1.0 if (depth > 0.0 and fn > 0.0) else 0.0
        fn = fn * pressed
        a = P[GAIN_N, i] * pressed
        limit = P[MU, i] * fn
        vt0 = v0 - vn * n0
        vt1 = v1 - vn * n1
        vt2 = v2 - vn * n2
        if anchor:
            s0 = P[PTS, i] - P[ANC, i]
            s1 = P[PTS + 1, i] - P[ANC + 1, i]
            s2 = P[PTS + 2, i] - P[ANC + 2, i]
            sn = s0 * n0 + s1 * n1 + s2 * n2
            s0 -= sn * n0
            s1 -= sn * n1
            s2 -= sn * n2
            f0 = P[K_T, i] * s0 + P[C_T, i] * vt0
            f1 = P[K_T, i] * s1 + P[C_T, i] * vt1
            f2 = P[K_T, i] * s2 + P[C_T, i] * vt2
            mag = math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
            scale = limit / (mag + 1e-300)
            if scale >= 1.0:
                scale = 1.0
            free = scale < 1.0
            f0 = f0 * -scale
            f1 = f1 * -scale
            f2 = f2 * -scale
            if free:
                ik = P[INV_KT, i]
                P[ANC, i] = P[PTS, i] + ik * f0
                P[ANC + 1, i] = P[PTS + 1, i] + ik * f1
                P[ANC + 2, i] = P[PTS + 2, i] + ik * f2
                b = 0.0
            else:
                b = P[GAIN_T, i]
        else:
            speed = math.sqrt(vt0 * vt0 + vt1 * vt1 + vt2 * vt2)
            b = limit / (speed if speed >= v_eps or speed != speed else v_eps)
            f0 = -b * vt0
            f1 = -b * vt1
            f2 = -b * vt2
        P[GAINS, i] = b
        P[GAINS + 1, i] = b
        P[GAINS + 2, i] = a
        P[FN, i] = fn
        P[FSTAR, i] = fn * n0 + f0
        P[FSTAR + 1, i] = fn * n1 + f1
        P[FSTAR + 2, i] = fn * n2 + f2


@_njit
def point_forces(P: np.ndarray, anchor: bool, v_eps: float) -> None:  # pragma: no cover
    """:func:`_forces_general` as an entry point (points, velocities, depths, normals given)."""
    _forces_general(P, anchor, v_eps)


@_njit
def penetration(
    P: np.ndarray, BX: np.ndarray, ground: float, side: bool
) -> None:  # pragma: no cover
    """:func:`_terrain` as an entry point: ``DEPTH`` and ``NORMAL`` of the points ``PTS``."""
    _terrain(P, BX, ground, side)


@_njit
def _cone_parts(
    P: np.ndarray, i: int, flat: bool
) -> tuple[float, float, float, float, float, float, float]:  # pragma: no cover
    """Normal force, tangential force (3) and normal (3) of point ``i`` (flat ground: +z)."""
    f0 = P[FORCE, i]
    f1 = P[FORCE + 1, i]
    f2 = P[FORCE + 2, i]
    if flat:
        return f2, f0, f1, 0.0, 0.0, 0.0, 1.0
    n0 = P[NORMAL, i]
    n1 = P[NORMAL + 1, i]
    n2 = P[NORMAL + 2, i]
    fn = f0 * n0 + f1 * n1 + f2 * n2
    return fn, f0 - fn * n0, f1 - fn * n1, f2 - fn * n2, n0, n1, n2


@_njit
def _cone_check(
    P: np.ndarray, i: int, fn: float, t0: float, t1: float, t2: float, cone: bool
) -> tuple[float, float, float, bool]:  # pragma: no cover
    """``(|f_t|, max(f_n, 0), μ max(f_n, 0), to project)`` of point ``i``.

    A point is projected when it pulls (``f_n < 0``) or, with ``cone``, when its
    tangential force leaves the friction cone.
    """
    mag = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    fp = fn if fn > 0.0 or fn != fn else 0.0
    limit = P[MU, i] * fp
    return mag, fp, limit, fn < 0.0 or (cone and mag > limit * (1.0 + 1e-9) + 1e-9)


@_njit
def project_cone(
    P: np.ndarray, G3: np.ndarray, flat: bool, h: float, mom: np.ndarray, cone: bool
) -> bool:  # pragma: no cover
    """Release the pulling points of ``FORCE``; with ``cone``, project onto the cone.

    With ``cone`` every corrected force is put back onto its friction cone. The linearly
    implicit correction can turn a point's normal force negative (a point leaving the
    ground faster than its damper relaxes): such a point carries no force. The anchors
    of the projected points slide; ``mom`` gets the momentum change ``h Σ G_i Δf_i``.
    Returns whether any point was projected.
    """
    n = P.shape[1]
    any_bad = False
    for i in range(n):
        fn, t0, t1, t2, _, _, _ = _cone_parts(P, i, flat)
        if _cone_check(P, i, fn, t0, t1, t2, cone)[3]:
            any_bad = True
            break
    if not any_bad:
        return False
    d = np.zeros(6)
    for i in range(n):
        f0 = P[FORCE, i]
        f1 = P[FORCE + 1, i]
        f2 = P[FORCE + 2, i]
        fn, t0, t1, t2, n0, n1, n2 = _cone_parts(P, i, flat)
        mag, fp, limit, bad = _cone_check(P, i, fn, t0, t1, t2, cone)
        scale = limit / (mag + 1e-300) if bad else 1.0
        t0 *= scale
        t1 *= scale
        t2 *= scale
        if flat:
            o0, o1, o2 = t0, t1, fp
            if bad:
                P[ANC, i] = P[PTS, i] + P[INV_KT, i] * o0
                P[ANC + 1, i] = P[PTS + 1, i] + P[INV_KT, i] * o1
        else:
            o0 = t0 + fp * n0
            o1 = t1 + fp * n1
            o2 = t2 + fp * n2
            if bad:
                P[ANC, i] = P[PTS, i] + P[INV_KT, i] * t0
                P[ANC + 1, i] = P[PTS + 1, i] + P[INV_KT, i] * t1
                P[ANC + 2, i] = P[PTS + 2, i] + P[INV_KT, i] * t2
        _add_point_wrench(d, G3, i, o0 - f0, o1 - f1, o2 - f2)
        P[FORCE, i] = o0
        P[FORCE + 1, i] = o1
        P[FORCE + 2, i] = o2
    for k in range(6):
        mom[k] = mom[k] + h * d[k]
    return True


@_njit
def _add_point_wrench(
    w: np.ndarray, G3: np.ndarray, i: int, f0: float, f1: float, f2: float
) -> None:  # pragma: no cover
    """``w += G_i f``: force and moment about the CoM of a force ``f`` [N] on point ``i``."""
    r0 = -G3[4, 2, i]  # r_i from G_i: [r]x[1, 2] = -r0, [r]x[0, 2] = r1, [r]x[1, 0] = r2
    r1 = G3[3, 2, i]
    r2 = G3[4, 0, i]
    w[0] += f0
    w[1] += f1
    w[2] += f2
    w[3] += r1 * f2 - r2 * f1
    w[4] += r2 * f0 - r0 * f2
    w[5] += r0 * f1 - r1 * f0


_EPS = float(np.finfo(np.float64).eps)
_TS_PREC = _EPS ** (1.0 / 4.0)  # Pinocchio's Taylor-series threshold of exp3 / exp6


@_njit
def _integrate(
    q: np.ndarray, vnew: np.ndarray, h: float, qj: np.ndarray, out: np.ndarray
) -> None:  # pragma: no cover
    """``pin.integrate(model, q, h vnew)`` for the free flyer; the joints set to ``qj``.

    The free flyer as Pinocchio integrates it (SE(3) exponential with quaternions,
    ``exp6``/``exp3`` with their Taylor branches, sign continuity, first-order
    normalisation); quaternions stored ``(x, y, z, w)``.
    """
    eps = _EPS
    prec = _TS_PREC
    v0, v1, v2 = h * vnew[0], h * vnew[1], h * vnew[2]
    w0, w1, w2 = h * vnew[3], h * vnew[4], h * vnew[5]
    # exp6: translation part
    t2 = (w0 * w0 + w1 * w1 + w2 * w2) + eps * eps
    t = math.sqrt(t2)
    st = math.sin(t)
    ct = math.cos(t)
    inv_t2 = 1.0 / t2
    if t < prec:
        a_wxv = 0.5 - t2 / 24.0
        a_w2 = 1.0 / 6.0 - t2 / 120.0
    else:
        a_wxv = (1.0 - ct) * inv_t2
        a_w2 = (t - st) * inv_t2 / t
    c0 = w1 * v2 - w2 * v1  # w x v
    c1 = w2 * v0 - w0 * v2
    c2 = w0 * v1 - w1 * v0
    d0 = w1 * c2 - w2 * c1  # w x (w x v)
    d1 = w2 * c0 - w0 * c2
    d2 = w0 * c1 - w1 * c0
    p0 = v0 + a_wxv * c0 + a_w2 * d0
    p1 = v1 + a_wxv * c1 + a_w2 * d1
    p2 = v2 + a_wxv * c2 + a_w2 * d2
    # exp3: rotation part as a quaternion
    s2 = w0 * w0 + w1 * w1 + w2 * w2
    if s2 > prec:
        tt = math.sqrt(s2 + eps * eps)
        sh = math.sin(0.5 * tt)
        ex, ey, ez, ew = sh * (w0 / tt), sh * (w1 / tt), sh * (w2 / tt), math.cos(0.5 * tt)
    else:
        q2 = s2 / 4.0
        k = 0.5 * (1.0 - q2 / 6.0 + q2 * q2 / 120.0)
        ex, ey, ez = k * w0, k * w1, k * w2
        ew = 1.0 - q2 / 2.0 + q2 * q2 / 24.0
    qx, qy, qz, qw = q[3], q[4], q[5], q[6]
    # translation: quat * p + q.head3 (Eigen's _transformVector)
    u0 = 2.0 * (qy * p2 - qz * p1)
    u1 = 2.0 * (qz * p0 - qx * p2)
    u2 = 2.0 * (qx * p1 - qy * p0)
    out[0] = (p0 + qw * u0 + (qy * u2 - qz * u1)) + q[0]
    out[1] = (p1 + qw * u1 + (qz * u0 - qx * u2)) + q[1]
    out[2] = (p2 + qw * u2 + (qx * u1 - qy * u0)) + q[2]
    # rotation: quat * exp3(w), sign continuity, first-order normalisation
    rw = qw * ew - qx * ex - qy * ey - qz * ez
    rx = qw * ex + qx * ew + qy * ez - qz * ey
    ry = qw * ey + qy * ew + qz * ex - qx * ez
    rz = qw * ez + qz * ew + qx * ey - qy * ex
    if rx * qx + ry * qy + rz * qz + rw * qw < 0.0:
        rx, ry, rz, rw = -rx, -ry, -rz, -rw
    n2 = rx * rx + ry * ry + rz * rz + rw * rw
    alpha = (3.0 - n2) / 2.0
    out[3] = rx * alpha
    out[4] = ry * alpha
    out[5] = rz * alpha
    out[6] = rw * alpha
    for k in range(qj.shape[0]):
        out[7 + k] = qj[k]


@_njit
def _stop(k: int, qn: float, vn: float, JA: np.ndarray) -> tuple[float, float]:  # pragma: no cover
    """Hard stop of joint ``k``: clamp ``qn`` [rad] to its range, zero a rate ``vn`` into it."""
    if qn < JA[QMIN, k]:
        qn = JA[QMIN, k]
        if vn < 0.0:
            vn = 0.0
    elif qn > JA[QMAX, k]:
        qn = JA[QMAX, k]
        if vn > 0.0:
            vn = 0.0
    return qn, vn


@_njit
def hard_stops(qj: np.ndarray, vj: np.ndarray, JA: np.ndarray) -> None:  # pragma: no cover
    """:func:`_stop` on every joint, in place (positions [rad], rates [rad/s])."""
    for k in range(qj.shape[0]):
        qj[k], vj[k] = _stop(k, qj[k], vj[k], JA)


@_njit
def servo_acceleration(
    kp: Any, kd: Any, ff: Any, q: Any, v: Any, r: Any, r_dot: Any
) -> Any:  # pragma: no cover
    """The second-order servo law ``q̈ = ω²(r − q) + 2ζω(ff·ṙ − q̇)`` [rad/s²].

    Scalars or arrays: ``kp = ω²`` [1/s²], ``kd = 2ζω`` [1/s], ``ff`` 1 with velocity
    feed-forward else 0, ``q`` [rad], ``v`` [rad/s], ``r`` [rad] and ``r_dot`` [rad/s] the
    commanded line and its slope.
    """
    return kp * (r - q) + kd * (ff * r_dot - v)


@_njit
def _servo(
    q: np.ndarray,
    v: np.ndarray,
    JA: np.ndarray,
    ST: np.ndarray,
    ih: float,
    ideal: bool,
    check_pos: bool,
    last: bool,
    limvel: bool,
) -> None:  # pragma: no cover
    """The servos over one substep from ``ih`` [s] into the period: ``JA[QJ]``, ``JA[VJ]``.

    Second order: ``q̈ = ω²(r − q) + 2ζω(ṙ − q̇)`` on the commanded line ``r`` at the
    substep's start, semi-implicit Euler, rates clamped to ``±v_max``, hard stops.
    Ideal: on the line at the substep's end (the command itself at the period's end).
    """
    h = ST[S_H]
    kp = ST[S_KP]
    kd = ST[S_KD]
    ff = ST[S_FF]
    for k in range(JA.shape[1]):
        qk = q[7 + k]
        vk = v[6 + k]
        if ideal:
            qn = JA[CMD, k] if last else JA[PREV, k] + (ih + h) * JA[SLOPE, k]
            if check_pos:
                qn = min(max(qn, JA[QMIN, k]), JA[QMAX, k])
            vn = (qn - qk) / h
        else:
            r = JA[PREV, k] + ih * JA[SLOPE, k]
            a = servo_acceleration(kp, kd, ff, qk, vk, r, JA[SLOPE, k])
            vn = vk + h * a
            if limvel:
                vn = min(max(vn, -JA[VMAX, k]), JA[VMAX, k])
            qn = qk + h * vn
            if check_pos:
                qn, vn = _stop(k, qn, vn, JA)
        JA[QJ, k] = qn
        JA[VJ, k] = vn


@_njit
def _frame_twists(
    jac: np.ndarray,
    xc: np.ndarray,
    JC: np.ndarray,
    TW: np.ndarray,
    MASK: np.ndarray,
    vel: np.ndarray,
) -> None:  # pragma: no cover
    """``JC = X_c J`` (twists at the CoM per unit rate) and every frame's twist ``TW``."""
    nv = vel.shape[0]
    for k in range(nv):
        j3 = jac[3, k]
        j4 = jac[4, k]
        j5 = jac[5, k]
        for r in range(3):
            JC[r, k] = jac[r, k] + (xc[r, 3] * j3 + xc[r, 4] * j4 + xc[r, 5] * j5)
        JC[3, k] = j3
        JC[4, k] = j4
        JC[5, k] = j5
    for f in range(TW.shape[1]):
        for r in range(6):
            s = 0.0
            for k in range(nv):
                if MASK[k, f] != 0.0:
                    s += JC[r, k] * vel[k]
            TW[r, f] = s


@_njit
def _point_velocities(
    P: np.ndarray, PI: np.ndarray, G3: np.ndarray, TW: np.ndarray, com: np.ndarray
) -> None:  # pragma: no cover
    """``G_i = [I; [r_i]x]`` (``r_i`` from the CoM) and ``v_i = v_c + ω × r_i`` [m/s]."""
    for i in range(P.shape[1]):
        r0 = P[PTS, i] - com[0]
        r1 = P[PTS + 1, i] - com[1]
        r2 = P[PTS + 2, i] - com[2]
        for a in range(3):
            for b in range(3):
                G3[a, b, i] = 1.0 if a == b else 0.0
        G3[3, 0, i] = 0.0
        G3[3, 1, i] = -r2
        G3[3, 2, i] = r1
        G3[4, 0, i] = r2
        G3[4, 1, i] = 0.0
        G3[4, 2, i] = -r0
        G3[5, 0, i] = -r1
        G3[5, 1, i] = r0
        G3[5, 2, i] = 0.0
        b = PI[BODY, i]
        w0 = TW[3, b]
        w1 = TW[4, b]
        w2 = TW[5, b]
        P[VEL, i] = TW[0, b] + (w1 * r2 - w2 * r1)
        P[VEL + 1, i] = TW[1, b] + (w2 * r0 - w0 * r2)
        P[VEL + 2, i] = TW[2, b] + (w0 * r1 - w1 * r0)


@_njit
def contact_forces(
    P: np.ndarray,
    PI: np.ndarray,
    G3: np.ndarray,
    JC: np.ndarray,
    TW: np.ndarray,
    MASK: np.ndarray,
    ST: np.ndarray,
    MATS: np.ndarray,
    rots: Any,
    trans: Any,
    jac: np.ndarray,
    BX: np.ndarray,
    FL: np.ndarray,
    PL: np.ndarray,
    vel: np.ndarray,
    last: bool,
) -> None:  # pragma: no cover
    """Points, their velocities at the generalized velocity ``vel``, trial forces, wrench.

    The joint Jacobians and placements must be at the current configuration. Writes the
    trial forces ``FSTAR``, the gains, the normal forces and ``ST[S_WRENCH]`` (contact
    wrench about the CoM plus the weight).
    """
    _points(P, PI, rots, trans, False)
    if FL[F_FLAT] == 0:
        _terrain(P, BX, ST[S_GROUND], FL[F_SIDE] != 0)
        plate_slots(P, PL, BX, rots, trans)
    _frame_twists(jac, MATS[M_XC], JC, TW, MASK, vel)
    _point_velocities(P, PI, G3, TW, ST[S_COM : S_COM + 3])
    anchor = FL[F_ANCHOR] != 0
    if FL[F_FLAT] != 0:
        _forces_flat(P, ST[S_GROUND], anchor, ST[S_VEPS], last)
    else:
        _forces_general(P, anchor, ST[S_VEPS])
    w = np.zeros(6)
    for i in range(P.shape[1]):
        _add_point_wrench(w, G3, i, P[FSTAR, i], P[FSTAR + 1, i], P[FSTAR + 2, i])
    for k in range(6):
        ST[S_WRENCH + k] = w[k] + (ST[S_WEIGHT + k] if k < 3 else 0.0)


@_njit
def _gain_matrix(
    P: np.ndarray, G3: np.ndarray, flat: bool, kmat: np.ndarray
) -> None:  # pragma: no cover
    """``K = Σ_i G_i C_i G_iᵀ`` [N·s/m, N·s, N·m·s] of the points' velocity gains.

    ``C_i = b_i I + (a_i − b_i) n_i n_iᵀ`` (tangential gain ``b_i``, normal gain ``a_i``).
    """
    gc = np.empty((6, 3))
    for i in range(P.shape[1]):
        bt = P[GAINS, i]
        wn = P[GAINS + 2, i] - bt
        if bt == 0.0 and P[GAINS + 2, i] == 0.0:
            continue
        if flat:
            n0, n1, n2 = 0.0, 0.0, 1.0
        else:
            n0, n1, n2 = P[NORMAL, i], P[NORMAL + 1, i], P[NORMAL + 2, i]
        for k in range(6):  # G_i C_i, row by row
            gn = wn * (G3[k, 0, i] * n0 + G3[k, 1, i] * n1 + G3[k, 2, i] * n2)
            gc[k, 0] = bt * G3[k, 0, i] + gn * n0
            gc[k, 1] = bt * G3[k, 1, i] + gn * n1
            gc[k, 2] = bt * G3[k, 2, i] + gn * n2
        for k in range(6):  # (G_i C_i) G_iᵀ, upper triangle
            for m in range(k, 6):
                kmat[k, m] += (
                    gc[k, 0] * G3[m, 0, i] + gc[k, 1] * G3[m, 1, i] + gc[k, 2] * G3[m, 2, i]
                )
    for k in range(6):
        for m in range(k):
            kmat[k, m] = kmat[m, k]


@_njit
def _correct_forces(
    P: np.ndarray, G3: np.ndarray, flat: bool, dnu: np.ndarray
) -> None:  # pragma: no cover
    """``f_i = f*_i − C_i G_iᵀ Δν``: the trial forces corrected by the implicit step."""
    for i in range(P.shape[1]):
        r0 = -G3[4, 2, i]
        r1 = G3[3, 2, i]
        r2 = G3[4, 0, i]
        dv0 = dnu[0] + (dnu[4] * r2 - dnu[5] * r1)
        dv1 = dnu[1] + (dnu[5] * r0 - dnu[3] * r2)
        dv2 = dnu[2] + (dnu[3] * r1 - dnu[4] * r0)
        bt = P[GAINS, i]
        wn = P[GAINS + 2, i] - bt
        if flat:
            n0, n1, n2 = 0.0, 0.0, 1.0
        else:
            n0, n1, n2 = P[NORMAL, i], P[NORMAL + 1, i], P[NORMAL + 2, i]
        dn = wn * (dv0 * n0 + dv1 * n1 + dv2 * n2)
        P[FORCE, i] = P[FSTAR, i] - (bt * dv0 + dn * n0)
        P[FORCE + 1, i] = P[FSTAR + 1, i] - (bt * dv1 + dn * n1)
        P[FORCE + 2, i] = P[FSTAR + 2, i] - (bt * dv2 + dn * n2)


@_njit
def _implicit_step(
    P: np.ndarray,
    G3: np.ndarray,
    JA: np.ndarray,
    ST: np.ndarray,
    MATS: np.ndarray,
    ag: np.ndarray,
    FL: np.ndarray,
    q: np.ndarray,
    vnew: np.ndarray,
    qnew: np.ndarray,
) -> None:  # pragma: no cover
    """Linearly implicit momentum step ``(Λ + h K) Δν = h W − A_Gj Δv_j`` and what follows.

    The forces are corrected, pulling points released (with ``F_PROJECT`` every force
    projected onto its cone), the momentum after the
    substep goes to ``ST[S_MOMNEW]``, the base velocity follows from it at ``q`` and
    ``qnew`` is the configuration after the substep (joints from ``JA[QJ]``).
    """
    h = ST[S_H]
    flat = FL[F_FLAT] != 0
    lam = MATS[M_LAM]
    work = MATS[M_WORK]
    loaded = False
    for i in range(P.shape[1]):
        if P[FN, i] != 0.0:
            loaded = True
            break
    kmat = np.zeros((6, 6))
    if loaded:
        _gain_matrix(P, G3, flat, kmat)
    rhs = np.empty(6)
    for k in range(6):
        rhs[k] = h * ST[S_WRENCH + k] - ST[S_AGJDVJ + k]
        for m in range(6):
            work[k, m] = lam[k, m] + h * kmat[k, m]
    dnu = np.empty(6)
    _solve6(work, rhs, dnu)
    _correct_forces(P, G3, flat, dnu)
    mom = ST[S_MOMNEW : S_MOMNEW + 6]
    for k in range(6):
        s = 0.0
        for m in range(6):
            s += lam[k, m] * dnu[m]
        mom[k] = ST[S_MOM + k] + s + ST[S_AGJDVJ + k]
    if loaded:
        project_cone(P, G3, flat, h, mom, FL[F_PROJECT] != 0)
    _base_velocity(ag, mom, vnew, work)
    _integrate(q, vnew, h, JA[QJ], qnew)


@_njit
def substep(
    P: np.ndarray,
    PI: np.ndarray,
    G3: np.ndarray,
    JC: np.ndarray,
    TW: np.ndarray,
    MASK: np.ndarray,
    JA: np.ndarray,
    ST: np.ndarray,
    MATS: np.ndarray,
    rots: Any,
    trans: Any,
    jac: np.ndarray,
    ag: np.ndarray,
    BX: np.ndarray,
    FL: np.ndarray,
    PL: np.ndarray,
    impulse: np.ndarray,
    starts: np.ndarray,
    threshold: float,
    q: np.ndarray,
    v: np.ndarray,
    vnew: np.ndarray,
    ih: float,
    phase: int,
    ideal: bool,
    check_pos: bool,
    last: bool,
    qnew: np.ndarray,
) -> None:  # pragma: no cover
    """One substep's work (see the module docstring).

    ``phase & 8``: first :func:`update_active`;
    ``phase & 1``: servo (``ih`` [s] into the period), kinematics of the points, forces,
    wrench (into ``ST``); ``phase & 2``: implicit momentum step, correction, projection,
    base velocity and the new configuration ``qnew``. The joint Jacobians and placements
    (``jac``, ``rots``, ``trans``) must be at ``q``.
    """
    if phase & 8:
        update_active(P, PI, rots, trans, starts, threshold)
    if phase & 1:
        _servo(q, v, JA, ST, ih, ideal, check_pos, last, FL[F_LIMIT_VEL] != 0)
        nj = JA.shape[1]
        for k in range(6):
            vnew[k] = v[k]
        for k in range(nj):
            vnew[6 + k] = JA[VJ, k]
        for r in range(6):
            s = 0.0
            for k in range(nj):
                s += ag[r, 6 + k] * (vnew[6 + k] - v[6 + k])
            ST[S_AGJDVJ + r] = s
        contact_forces(
            P, PI, G3, JC, TW, MASK, ST, MATS, rots, trans, jac, BX, FL, PL, vnew, last
        )  # fmt: skip
    if phase & 2:
        _implicit_step(P, G3, JA, ST, MATS, ag, FL, q, vnew, qnew)


@_njit
def integrate(
    q: np.ndarray, vnew: np.ndarray, h: float, qj: np.ndarray, out: np.ndarray
) -> None:  # pragma: no cover
    """:func:`_integrate` as an entry point (the torque-saturated substep's positions)."""
    _integrate(q, vnew, h, qj, out)


@_njit
def centroidal(
    inertia: np.ndarray, com: np.ndarray, MATS: np.ndarray, ST: np.ndarray
) -> None:  # pragma: no cover
    """After ``ccrba``: the locked inertia Λ, the CoM [m] and the transport ``X_c``."""
    lam = MATS[M_LAM]
    for r in range(3):
        for c in range(3):
            lam[3 + r, 3 + c] = inertia[r, c]
    c0 = com[0]
    c1 = com[1]
    c2 = com[2]
    ST[S_COM] = c0
    ST[S_COM + 1] = c1
    ST[S_COM + 2] = c2
    xc = MATS[M_XC]  # spatial velocity at the origin -> at the CoM: v_c = v_o - [c]x w
    xc[0, 4] = c2
    xc[0, 5] = -c1
    xc[1, 3] = -c2
    xc[1, 5] = c0
    xc[2, 3] = c1
    xc[2, 4] = -c0


@_njit
def finish(
    inertia: np.ndarray,
    com: np.ndarray,
    MATS: np.ndarray,
    ST: np.ndarray,
    ag: np.ndarray,
    vnew: np.ndarray,
    F: np.ndarray,
    PI: np.ndarray,
    impulse: np.ndarray,
) -> None:  # pragma: no cover
    """After ``ccrba`` at the new q: :func:`centroidal`, momentum committed, base velocity.

    ``impulse`` (3, n_bodies) accumulates ``h`` times the substep's contact force ``F``
    [N] on each body: the contact impulse of the period [N·s].
    """
    h = ST[S_H]
    for i in range(F.shape[1]):
        b = PI[BODY, i]
        for r in range(3):
            impulse[r, b] += h * F[r, i]
    centroidal(inertia, com, MATS, ST)
    for k in range(6):
        ST[S_MOM + k] = ST[S_MOMNEW + k]
    _base_velocity(ag, ST[S_MOM : S_MOM + 6], vnew, MATS[M_WORK])


@_njit
def aggregate(
    F: np.ndarray,
    G3: np.ndarray,
    PI: np.ndarray,
    ST: np.ndarray,
    MATS: np.ndarray,
    body_force: np.ndarray,
    body_moment: np.ndarray,
    wrenches: np.ndarray,
    jac: np.ndarray,
    MASK: np.ndarray,
    gen: np.ndarray,
    generalized: bool,
) -> None:  # pragma: no cover
    """Per-body force and moment about the CoM; generalized forces ``Σ_b J_bᵀ w_b``."""
    n = F.shape[1]
    nb = body_force.shape[1]
    body_force[:] = 0.0
    body_moment[:] = 0.0
    for i in range(n):
        b = PI[BODY, i]
        f0 = F[0, i]
        f1 = F[1, i]
        f2 = F[2, i]
        r0 = -G3[4, 2, i]
        r1 = G3[3, 2, i]
        r2 = G3[4, 0, i]
        body_force[0, b] += f0
        body_force[1, b] += f1
        body_force[2, b] += f2
        body_moment[0, b] += r1 * f2 - r2 * f1
        body_moment[1, b] += r2 * f0 - r0 * f2
        body_moment[2, b] += r0 * f1 - r1 * f0
    for k in range(3):
        ST[S_BCOM + k] = ST[S_COM + k]
    if not generalized:
        return
    xc = MATS[M_XC]
    for b in range(nb):
        for r in range(3):
            wrenches[r, b] = body_force[r, b]
            wrenches[3 + r, b] = body_moment[r, b] - (
                xc[r, 3] * body_force[0, b]
                + xc[r, 4] * body_force[1, b]
                + xc[r, 5] * body_force[2, b]
            )
    nv = gen.shape[0]
    nf = wrenches.shape[1]
    for k in range(nv):
        s = 0.0
        for f in range(nf):
            if MASK[k, f] != 0.0:
                t = 0.0
                for r in range(6):
                    t += jac[r, k] * wrenches[r, f]
                s += t
        gen[k] = s


@_njit
def joint_torques(
    F: np.ndarray,
    G3: np.ndarray,
    PI: np.ndarray,
    ST: np.ndarray,
    MATS: np.ndarray,
    body_force: np.ndarray,
    body_moment: np.ndarray,
    wrenches: np.ndarray,
    jac: np.ndarray,
    MASK: np.ndarray,
    gen: np.ndarray,
    rnea: np.ndarray,
    rot: np.ndarray,
    pos: np.ndarray,
    ag: np.ndarray,
    momentum_base: bool,
    out: np.ndarray,
) -> None:  # pragma: no cover
    """Joint torques [N·m] ``out`` from ``rnea`` (inverse dynamics of the substep).

    ``out = rnea_j − (Jᵀ w)_j``, minus with ``momentum_base`` the coupling
    ``M_jb M_bb⁻¹ r_b`` of the base-row residual ``r_b = rnea_b − (Jᵀ w)_b``
    (:func:`base_coupling`; see ``ContactSimulator._joint_torques``). Aggregates the
    body wrenches on the way (:func:`aggregate`).
    """
    aggregate(F, G3, PI, ST, MATS, body_force, body_moment, wrenches, jac, MASK, gen, True)
    nj = out.shape[0]
    for k in range(nj):
        out[k] = rnea[6 + k] - gen[6 + k]
    if momentum_base:
        r_b = np.empty(6)
        for k in range(6):
            r_b[k] = rnea[k] - gen[k]
        coupling = np.empty(nj)
        base_coupling(rot, pos, ST[S_COM : S_COM + 3], ag, r_b, MATS[M_WORK], coupling)
        for k in range(nj):
            out[k] -= coupling[k]


@_njit
def observe(
    KM: np.ndarray,
    rots: np.ndarray,
    trans: np.ndarray,
    JO: np.ndarray,
    imu_joint: int,
    role_joint: np.ndarray,
    role_rot: np.ndarray,
    role_trans: np.ndarray,
    role_pos: np.ndarray,
    rot_out: np.ndarray,
    body_force: np.ndarray,
    body_moment: np.ndarray,
    ST: np.ndarray,
    ft_body: np.ndarray,
    ft_role: np.ndarray,
    imu: int,
    q: np.ndarray,
    v: np.ndarray,
    out: np.ndarray,
) -> None:  # pragma: no cover
    """The observation's readings into ``out``, and the role frames (after forward kinematics).

    ``out`` = ``[q_joints, v_joints, (force, torque) of each F/T sensor in its frame
    (moment transported from the CoM to the sensor), R_world_imu (row-major), gyro (imu
    frame), specific force (imu frame)]``. ``rot_out[r]`` is ``R_world_role``, ``role_pos``
    the role positions. ``imu_joint``: the IMU's parent joint (its twist from
    :func:`local_twist`).
    """
    for u in range(role_joint.shape[0]):
        rot = rots[role_joint[u]]
        pos = trans[role_joint[u]]
        for r in range(3):
            role_pos[r, u] = pos[r] + (
                rot[r, 0] * role_trans[u, 0]
                + rot[r, 1] * role_trans[u, 1]
                + rot[r, 2] * role_trans[u, 2]
            )
            for c in range(3):
                rot_out[u, r, c] = (
                    rot[r, 0] * role_rot[u, 0, c]
                    + rot[r, 1] * role_rot[u, 1, c]
                    + rot[r, 2] * role_rot[u, 2, c]
                )
    nj = v.shape[0] - 6
    for k in range(nj):
        out[k] = q[7 + k]
        out[nj + k] = v[6 + k]
    o = 2 * nj
    for s in range(ft_body.shape[0]):
        _ft_reading(body_force, body_moment, ST, role_pos, rot_out, ft_body[s], ft_role[s], out, o)
        o += 6
    imu_lin = np.empty(3)
    imu_ang = np.empty(3)
    local_twist(KM, rots, trans, JO, v, imu_joint, imu_lin, imu_ang)
    _imu_reading(imu_lin, imu_ang, role_trans[imu], role_rot[imu], rot_out[imu], ST, out, o)


@_njit
def _ft_reading(
    body_force: np.ndarray,
    body_moment: np.ndarray,
    ST: np.ndarray,
    role_pos: np.ndarray,
    rot_out: np.ndarray,
    b: int,
    u: int,
    out: np.ndarray,
    o: int,
) -> None:  # pragma: no cover
    """Contact wrench of body ``b`` at sensor frame ``u``, in that frame, into ``out[o:o+6]``."""
    f0 = body_force[0, b]
    f1 = body_force[1, b]
    f2 = body_force[2, b]
    a0 = ST[S_BCOM] - role_pos[0, u]
    a1 = ST[S_BCOM + 1] - role_pos[1, u]
    a2 = ST[S_BCOM + 2] - role_pos[2, u]
    t0 = body_moment[0, b] + (a1 * f2 - a2 * f1)
    t1 = body_moment[1, b] + (a2 * f0 - a0 * f2)
    t2 = body_moment[2, b] + (a0 * f1 - a1 * f0)
    for c in range(3):
        out[o + c] = rot_out[u, 0, c] * f0 + rot_out[u, 1, c] * f1 + rot_out[u, 2, c] * f2
        out[o + 3 + c] = rot_out[u, 0, c] * t0 + rot_out[u, 1, c] * t1 + rot_out[u, 2, c] * t2


@_njit
def _imu_reading(
    lin_j: np.ndarray,
    ang_j: np.ndarray,
    p_local: np.ndarray,
    loc: np.ndarray,
    rot: np.ndarray,
    ST: np.ndarray,
    out: np.ndarray,
    o: int,
) -> None:  # pragma: no cover
    """``R_world_imu``, gyro [rad/s] and specific force [m/s²] (IMU frame) into ``out[o:o+15]``.

    The IMU point's acceleration is the finite difference of its world velocity over the
    control period (an accelerometer's anti-aliasing average).
    """
    w0, w1, w2 = ang_j[0], ang_j[1], ang_j[2]
    l0 = lin_j[0] + (w1 * p_local[2] - w2 * p_local[1])
    l1 = lin_j[1] + (w2 * p_local[0] - w0 * p_local[2])
    l2 = lin_j[2] + (w0 * p_local[1] - w1 * p_local[0])
    lin = np.empty(3)
    for c in range(3):
        lin[c] = loc[0, c] * l0 + loc[1, c] * l1 + loc[2, c] * l2
        out[o + 9 + c] = loc[0, c] * w0 + loc[1, c] * w1 + loc[2, c] * w2
    dt = ST[S_DT]
    acc = np.empty(3)
    for r in range(3):
        for c in range(3):
            out[o + 3 * r + c] = rot[r, c]
        x = rot[r, 0] * lin[0] + rot[r, 1] * lin[1] + rot[r, 2] * lin[2]
        acc[r] = (x - ST[S_IMUV + r]) / dt if ST[S_HASPREV] != 0.0 else 0.0
        ST[S_IMUV + r] = x
    ST[S_HASPREV] = 1.0
    for c in range(3):
        out[o + 12 + c] = (
            rot[0, c] * (acc[0] - ST[S_GRAV])
            + rot[1, c] * (acc[1] - ST[S_GRAV + 1])
            + rot[2, c] * (acc[2] - ST[S_GRAV + 2])
        )


@_njit
def ground_truth(
    P: np.ndarray,
    F: np.ndarray,
    starts: np.ndarray,
    flat: bool,
    body_force: np.ndarray,
    ST: np.ndarray,
    base_rot: np.ndarray,
    torso_rot: np.ndarray,
    role_pos: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    tau: np.ndarray,
    out: np.ndarray,
) -> None:  # pragma: no cover
    """Fill ``out`` with the ground truth (layout: :meth:`ContactSimulator.ground_truth`).

    ``[q, v, base linear velocity, base angular velocity (world), com, com velocity,
    momentum, tau, R_world_base, R_world_torso (row-major), body forces (n_b, 3),
    CoPs (n_b, 3; NaN without force), depth per body (n_b, >= 0), role positions]``.
    """
    nq = q.shape[0]
    nv = v.shape[0]
    nj = tau.shape[0]
    nb = starts.shape[0]
    n = P.shape[1]
    for k in range(nq):
        out[k] = q[k]
    o = nq
    for k in range(nv):
        out[o + k] = v[k]
    o += nv
    for r in range(3):
        out[o + r] = base_rot[r, 0] * v[0] + base_rot[r, 1] * v[1] + base_rot[r, 2] * v[2]
        out[o + 3 + r] = base_rot[r, 0] * v[3] + base_rot[r, 1] * v[4] + base_rot[r, 2] * v[5]
        out[o + 6 + r] = ST[S_COM + r]
        out[o + 9 + r] = ST[S_MOM + r] / ST[S_MASS]
    o += 12
    for k in range(6):
        out[o + k] = ST[S_MOM + k]
    o += 6
    for k in range(nj):
        out[o + k] = tau[k]
    o += nj
    for r in range(3):
        for c in range(3):
            out[o + 3 * r + c] = base_rot[r, c]
            out[o + 9 + 3 * r + c] = torso_rot[r, c]
    o += 18
    for b in range(nb):
        for r in range(3):
            out[o + 3 * b + r] = body_force[r, b]
    o += 3 * nb
    for b in range(nb):
        lo = starts[b]
        hi = starts[b + 1] if b + 1 < nb else n
        total = 0.0
        w0 = 0.0
        w1 = 0.0
        w2 = 0.0
        deepest = P[DEPTH, lo]
        for i in range(lo, hi):
            if flat:
                fz = F[2, i]
            else:
                fz = (
                    F[0, i] * P[NORMAL, i] + F[1, i] * P[NORMAL + 1, i] + F[2, i] * P[NORMAL + 2, i]
                )
            if fz < 0.0:
                fz = 0.0
            total += fz
            w0 += P[PTS, i] * fz
            w1 += P[PTS + 1, i] * fz
            w2 += P[PTS + 2, i] * fz
            d = P[DEPTH, i]
            if d > deepest or d != d:
                deepest = d
        if total > 0.0:
            out[o + 3 * b] = w0 / total
            out[o + 3 * b + 1] = w1 / total
            out[o + 3 * b + 2] = w2 / total
        else:
            out[o + 3 * b] = np.nan
            out[o + 3 * b + 1] = np.nan
            out[o + 3 * b + 2] = np.nan
        out[o + 3 * nb + b] = deepest if deepest > 0.0 or deepest != deepest else 0.0
    o += 4 * nb
    nr = role_pos.shape[1]
    for u in range(nr):
        for r in range(3):
            out[o + 3 * u + r] = role_pos[r, u]


@_njit
def begin_period(
    q: np.ndarray, prev: np.ndarray, cmd: np.ndarray, JA: np.ndarray, ST: np.ndarray, limits: bool
) -> bool:  # pragma: no cover
    """The commanded line (PREV, SLOPE, CMD); whether a joint can reach a stop this period."""
    nj = cmd.shape[0]
    dt = ST[S_DT]
    check = False
    for k in range(nj):
        a = prev[k]
        b = cmd[k]
        JA[PREV, k] = a
        JA[SLOPE, k] = (b - a) / dt
        JA[CMD, k] = b
        if limits and not check:
            x = q[7 + k]
            reach = JA[VMAX, k] * dt
            if min(x, a, b) - reach <= JA[QMIN, k] or max(x, a, b) + reach >= JA[QMAX, k]:
                check = True
    return check


@_njit
def end_period(
    q: np.ndarray, v: np.ndarray, tau: np.ndarray, tau_watch: np.ndarray
) -> tuple[bool, float, bool]:  # pragma: no cover
    """``(q and v finite, base speed [m/s], some |tau| > tau_watch)``."""
    finite = True
    for k in range(q.shape[0]):
        if not math.isfinite(q[k]):
            finite = False
    for k in range(v.shape[0]):
        if not math.isfinite(v[k]):
            finite = False
    speed = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    over = False
    for k in range(tau.shape[0]):
        if abs(tau[k]) > tau_watch[k]:
            over = True
    return finite, speed, over


# ---------------------------------------------------------------- rigid-body kinematics
# Rows of the per-joint model array KM (n_joints + 1, N_KCOLS); row 0 is the universe.
KM_PARENT, KM_TYPE, KM_IQ, KM_IV = range(4)  # parent; 1 free flyer, 2 revolute; q, v index
KM_ROT = 4  # 4..12: R_parent_joint of the joint placement (row-major)
KM_POS = 13  # 13..15: its translation [m]
KM_AXIS = 16  # 16..18: revolute axis (unit, joint frame)
KM_MASS = 19  # body mass [kg]
KM_LEVER = 20  # 20..22: body CoM in the joint frame [m]
KM_INERTIA = 23  # 23..31: rotational inertia about the body CoM, joint frame [kg·m²]
KM_ALIGNED = 32  # 0, 1, 2: a revolute axis x, y or z with an unrotated placement; else -1
KM_ARMATURE = 33  # rotor inertia of a revolute joint, reflected to its axis [kg·m²]
KM_DAMPING = 34  # viscous friction of a revolute joint [N·m·s/rad]
N_KCOLS = 35
J_FREE, J_REVOLUTE = 1.0, 2.0
# Columns of the per-joint work array KW (n_joints + 1, N_WCOLS); positions relative to the
# base origin o, world axes.
KW_COM = 0  # 0..2: body CoM [m]
KW_INERTIA = 3  # 3..11: body rotational inertia about its CoM [kg·m²]
KW_MASS = 12  # subtree mass [kg]
KW_MOM = 13  # 13..15: subtree first moment Σ m c [kg·m]
KW_SUBI = 16  # 16..24: subtree rotational inertia about o [kg·m²]
KW_V = 25  # 25..30: twist at o (linear, angular) [m/s, rad/s]
KW_A = 31  # 31..36: spatial acceleration at o [m/s², rad/s²]
KW_F = 37  # 37..42: spatial force at o (force, moment) [N, N·m]
N_WCOLS = 43


@_njit
def _joint_motion(
    KM: np.ndarray, j: int, q: np.ndarray, R: np.ndarray, t: np.ndarray
) -> None:  # pragma: no cover
    """Joint ``j``'s own motion at ``q``: rotation ``R`` and translation ``t`` [m].

    Free flyer: ``q = [xyz, quat(x, y, z, w)]`` (the quaternion's matrix as Eigen writes it,
    no normalisation); revolute: Rodrigues about the unit axis.
    """
    iq = int(KM[j, KM_IQ])
    if KM[j, KM_TYPE] == J_FREE:
        x, y, z, w = q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]
        tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
        twx, twy, twz = tx * w, ty * w, tz * w
        txx, txy, txz = tx * x, ty * x, tz * x
        tyy, tyz, tzz = ty * y, tz * y, tz * z
        R[0, 0], R[0, 1], R[0, 2] = 1.0 - (tyy + tzz), txy - twz, txz + twy
        R[1, 0], R[1, 1], R[1, 2] = txy + twz, 1.0 - (txx + tzz), tyz - twx
        R[2, 0], R[2, 1], R[2, 2] = txz - twy, tyz + twx, 1.0 - (txx + tyy)
        for r in range(3):
            t[r] = q[iq + r]
        return
    a0, a1, a2 = KM[j, KM_AXIS], KM[j, KM_AXIS + 1], KM[j, KM_AXIS + 2]
    s = math.sin(q[iq])
    c = math.cos(q[iq])
    u = 1.0 - c
    R[0, 0], R[0, 1], R[0, 2] = c + u * a0 * a0, u * a0 * a1 - s * a2, u * a0 * a2 + s * a1
    R[1, 0], R[1, 1], R[1, 2] = u * a0 * a1 + s * a2, c + u * a1 * a1, u * a1 * a2 - s * a0
    R[2, 0], R[2, 1], R[2, 2] = u * a0 * a2 - s * a1, u * a1 * a2 + s * a0, c + u * a2 * a2
    for r in range(3):
        t[r] = 0.0


@_njit
def _aligned_placement(
    KM: np.ndarray, j: int, par: int, q: np.ndarray, oR: np.ndarray, op: np.ndarray
) -> None:  # pragma: no cover
    """:func:`_placements` of a revolute joint about a frame axis, its placement unrotated.

    Only the two columns of ``R_world_parent`` that the rotation mixes change.
    """
    a = int(KM[j, KM_ALIGNED])
    b = (a + 1) % 3
    d = (a + 2) % 3
    s = math.sin(q[int(KM[j, KM_IQ])])
    c = math.cos(q[int(KM[j, KM_IQ])])
    for r in range(3):
        op[j, r] = op[par, r] + (
            oR[par, r, 0] * KM[j, KM_POS]
            + oR[par, r, 1] * KM[j, KM_POS + 1]
            + oR[par, r, 2] * KM[j, KM_POS + 2]
        )
        oR[j, r, a] = oR[par, r, a]
        oR[j, r, b] = c * oR[par, r, b] + s * oR[par, r, d]
        oR[j, r, d] = c * oR[par, r, d] - s * oR[par, r, b]


@_njit
def _placements(
    KM: np.ndarray, q: np.ndarray, oR: np.ndarray, op: np.ndarray
) -> None:  # pragma: no cover
    """Joint placements at ``q``: ``R_world_joint`` ``oR`` (n, 3, 3), origins ``op`` (n, 3) [m].

    ``oMi = oMi[parent] · placement · motion(q)``, joints in Pinocchio's order (parents first).
    """
    R = np.empty((3, 3))
    t = np.empty(3)
    rl = np.empty((3, 3))
    pl = np.empty(3)
    for r in range(3):
        op[0, r] = 0.0
        for c in range(3):
            oR[0, r, c] = 1.0 if r == c else 0.0
    for j in range(1, KM.shape[0]):
        par = int(KM[j, KM_PARENT])
        if KM[j, KM_ALIGNED] >= 0.0:
            _aligned_placement(KM, j, par, q, oR, op)
            continue
        _joint_motion(KM, j, q, R, t)
        for r in range(3):
            s = KM[j, KM_POS + r]
            for k in range(3):
                s += KM[j, KM_ROT + 3 * r + k] * t[k]
            pl[r] = s
            for c in range(3):
                rl[r, c] = (
                    KM[j, KM_ROT + 3 * r] * R[0, c]
                    + KM[j, KM_ROT + 3 * r + 1] * R[1, c]
                    + KM[j, KM_ROT + 3 * r + 2] * R[2, c]
                )
        for r in range(3):
            op[j, r] = op[par, r] + (
                oR[par, r, 0] * pl[0] + oR[par, r, 1] * pl[1] + oR[par, r, 2] * pl[2]
            )
            for c in range(3):
                oR[j, r, c] = (
                    oR[par, r, 0] * rl[0, c] + oR[par, r, 1] * rl[1, c] + oR[par, r, 2] * rl[2, c]
                )


@_njit
def _jacobians(
    KM: np.ndarray, oR: np.ndarray, op: np.ndarray, JO: np.ndarray, jac: np.ndarray
) -> None:  # pragma: no cover
    """Joint motion columns at the base origin ``JO`` and at the world origin ``jac`` (6, nv).

    ``jac`` is Pinocchio's ``data.J`` (world frame): the free flyer's columns are its local
    unit twists seen from the world, a revolute joint's ``[p × ω; ω]`` with ``ω`` its
    axis in the world.
    """
    o0, o1, o2 = op[1, 0], op[1, 1], op[1, 2]
    for j in range(1, KM.shape[0]):
        iv = int(KM[j, KM_IV])
        r0, r1, r2 = op[j, 0] - o0, op[j, 1] - o1, op[j, 2] - o2
        if KM[j, KM_TYPE] == J_FREE:
            for k in range(3):
                for r in range(3):
                    JO[r, iv + k] = oR[j, r, k]
                    JO[3 + r, iv + k] = 0.0
                    JO[3 + r, iv + 3 + k] = oR[j, r, k]
            cols = range(iv + 3, iv + 6)
        else:
            for r in range(3):
                JO[3 + r, iv] = (
                    oR[j, r, 0] * KM[j, KM_AXIS]
                    + oR[j, r, 1] * KM[j, KM_AXIS + 1]
                    + oR[j, r, 2] * KM[j, KM_AXIS + 2]
                )
                JO[r, iv] = 0.0
            cols = range(iv, iv + 1)
        for k in cols:
            w0, w1, w2 = JO[3, k], JO[4, k], JO[5, k]
            JO[0, k] += r1 * w2 - r2 * w1
            JO[1, k] += r2 * w0 - r0 * w2
            JO[2, k] += r0 * w1 - r1 * w0
    for k in range(JO.shape[1]):
        w0, w1, w2 = JO[3, k], JO[4, k], JO[5, k]
        jac[0, k] = JO[0, k] + (o1 * w2 - o2 * w1)
        jac[1, k] = JO[1, k] + (o2 * w0 - o0 * w2)
        jac[2, k] = JO[2, k] + (o0 * w1 - o1 * w0)
        for r in range(3, 6):
            jac[r, k] = JO[r, k]


@_njit
def _bodies(
    KM: np.ndarray, oR: np.ndarray, op: np.ndarray, KW: np.ndarray
) -> None:  # pragma: no cover
    """Every body's CoM and inertia in the world, and the composite inertia of each subtree.

    Positions relative to the base origin ``o`` (no cancellation far from the world origin).
    """
    n = KM.shape[0]
    ri = np.empty((3, 3))
    for j in range(1, n):
        m = KM[j, KM_MASS]
        for r in range(3):
            KW[j, KW_COM + r] = (
                op[j, r]
                - op[1, r]
                + oR[j, r, 0] * KM[j, KM_LEVER]
                + oR[j, r, 1] * KM[j, KM_LEVER + 1]
                + oR[j, r, 2] * KM[j, KM_LEVER + 2]
            )
        for r in range(3):  # R I (into ri), then (R I) Rᵀ
            for c in range(3):
                ri[r, c] = (
                    oR[j, r, 0] * KM[j, KM_INERTIA + c]
                    + oR[j, r, 1] * KM[j, KM_INERTIA + 3 + c]
                    + oR[j, r, 2] * KM[j, KM_INERTIA + 6 + c]
                )
        for r in range(3):
            for c in range(3):
                KW[j, KW_INERTIA + 3 * r + c] = (
                    ri[r, 0] * oR[j, c, 0] + ri[r, 1] * oR[j, c, 1] + ri[r, 2] * oR[j, c, 2]
                )
        c0, c1, c2 = KW[j, KW_COM], KW[j, KW_COM + 1], KW[j, KW_COM + 2]
        cc = c0 * c0 + c1 * c1 + c2 * c2
        KW[j, KW_MASS] = m
        for r in range(3):
            KW[j, KW_MOM + r] = m * KW[j, KW_COM + r]
            for c in range(3):
                ccr = KW[j, KW_COM + r] * KW[j, KW_COM + c]
                KW[j, KW_SUBI + 3 * r + c] = KW[j, KW_INERTIA + 3 * r + c] + m * (
                    (cc if r == c else 0.0) - ccr
                )
    for j in range(n - 1, 1, -1):
        par = int(KM[j, KM_PARENT])
        for k in range(KW_MASS, KW_SUBI + 9):
            KW[par, k] += KW[j, k]


@_njit
def _centroidal_map(
    KM: np.ndarray,
    op: np.ndarray,
    JO: np.ndarray,
    KW: np.ndarray,
    ag: np.ndarray,
    com: np.ndarray,
    inertia: np.ndarray,
) -> None:  # pragma: no cover
    """``A_G`` (6, nv) (``h_G = A_G v``), the CoM ``com`` [m] and the locked inertia about it.

    A column ``[v; ω]`` (at ``o``) of joint ``j`` moves the subtree of ``j`` rigidly: linear
    momentum ``M v + ω × s``, angular momentum about ``o`` ``s × v + I_o ω``, then about the CoM.
    """
    mass = KW[1, KW_MASS]
    g0, g1, g2 = KW[1, KW_MOM] / mass, KW[1, KW_MOM + 1] / mass, KW[1, KW_MOM + 2] / mass
    com[0], com[1], com[2] = op[1, 0] + g0, op[1, 1] + g1, op[1, 2] + g2
    gg = g0 * g0 + g1 * g1 + g2 * g2
    g = (g0, g1, g2)
    for r in range(3):
        for c in range(3):
            inertia[r, c] = KW[1, KW_SUBI + 3 * r + c] - mass * (
                (gg if r == c else 0.0) - g[r] * g[c]
            )
    for j in range(1, KM.shape[0]):
        iv = int(KM[j, KM_IV])
        nc = 6 if KM[j, KM_TYPE] == J_FREE else 1
        m = KW[j, KW_MASS]
        s0, s1, s2 = KW[j, KW_MOM], KW[j, KW_MOM + 1], KW[j, KW_MOM + 2]
        for k in range(iv, iv + nc):
            v0, v1, v2 = JO[0, k], JO[1, k], JO[2, k]
            w0, w1, w2 = JO[3, k], JO[4, k], JO[5, k]
            p0 = m * v0 + (w1 * s2 - w2 * s1)
            p1 = m * v1 + (w2 * s0 - w0 * s2)
            p2 = m * v2 + (w0 * s1 - w1 * s0)
            ag[0, k], ag[1, k], ag[2, k] = p0, p1, p2
            for r in range(3):
                ag[3 + r, k] = (
                    KW[j, KW_SUBI + 3 * r] * w0
                    + KW[j, KW_SUBI + 3 * r + 1] * w1
                    + KW[j, KW_SUBI + 3 * r + 2] * w2
                )
            ag[3, k] += (s1 * v2 - s2 * v1) - (g1 * p2 - g2 * p1)
            ag[4, k] += (s2 * v0 - s0 * v2) - (g2 * p0 - g0 * p2)
            ag[5, k] += (s0 * v1 - s1 * v0) - (g0 * p1 - g1 * p0)


@_njit
def kinematics(
    KM: np.ndarray,
    q: np.ndarray,
    oR: np.ndarray,
    op: np.ndarray,
    JO: np.ndarray,
    jac: np.ndarray,
    KW: np.ndarray,
    ag: np.ndarray,
    com: np.ndarray,
    inertia: np.ndarray,
) -> None:  # pragma: no cover
    """Placements, Jacobians, the centroidal map, CoM and locked inertia at ``q``.

    What Pinocchio's ``computeJointJacobians`` and ``ccrba`` give (``data.oMi``, ``data.J``,
    ``data.Ag``, ``data.com[0]``, ``data.Ig``), to rounding.
    """
    _placements(KM, q, oR, op)
    _jacobians(KM, oR, op, JO, jac)
    _bodies(KM, oR, op, KW)
    _centroidal_map(KM, op, JO, KW, ag, com, inertia)


@_njit
def _spatial_cross(
    KW: np.ndarray, j: int, col: int, u: np.ndarray, out: int
) -> None:  # pragma: no cover
    """``KW[j, out:out+6] += V_j × u`` (motion cross product; ``V_j`` at ``KW[j, col]``)."""
    v0, v1, v2 = KW[j, col], KW[j, col + 1], KW[j, col + 2]
    w0, w1, w2 = KW[j, col + 3], KW[j, col + 4], KW[j, col + 5]
    KW[j, out] += (w1 * u[2] - w2 * u[1]) + (v1 * u[5] - v2 * u[4])
    KW[j, out + 1] += (w2 * u[0] - w0 * u[2]) + (v2 * u[3] - v0 * u[5])
    KW[j, out + 2] += (w0 * u[1] - w1 * u[0]) + (v0 * u[4] - v1 * u[3])
    KW[j, out + 3] += w1 * u[5] - w2 * u[4]
    KW[j, out + 4] += w2 * u[3] - w0 * u[5]
    KW[j, out + 5] += w0 * u[4] - w1 * u[3]


@_njit
def _inertia_times(
    KM: np.ndarray, KW: np.ndarray, j: int, col: int
) -> tuple[float, float, float, float, float, float]:  # pragma: no cover
    """``I_j u`` at ``o`` for the spatial vector ``u = KW[j, col:col+6]`` (body ``j`` only)."""
    m = KM[j, KM_MASS]
    c0, c1, c2 = KW[j, KW_COM], KW[j, KW_COM + 1], KW[j, KW_COM + 2]
    v0, v1, v2 = KW[j, col], KW[j, col + 1], KW[j, col + 2]
    w0, w1, w2 = KW[j, col + 3], KW[j, col + 4], KW[j, col + 5]
    l0 = m * (v0 - (c1 * w2 - c2 * w1))
    l1 = m * (v1 - (c2 * w0 - c0 * w2))
    l2 = m * (v2 - (c0 * w1 - c1 * w0))
    i = KW_INERTIA
    a0 = KW[j, i] * w0 + KW[j, i + 1] * w1 + KW[j, i + 2] * w2 + (c1 * l2 - c2 * l1)
    a1 = KW[j, i + 3] * w0 + KW[j, i + 4] * w1 + KW[j, i + 5] * w2 + (c2 * l0 - c0 * l2)
    a2 = KW[j, i + 6] * w0 + KW[j, i + 7] * w1 + KW[j, i + 8] * w2 + (c0 * l1 - c1 * l0)
    return l0, l1, l2, a0, a1, a2


@_njit
def _body_force(KM: np.ndarray, KW: np.ndarray, j: int) -> None:  # pragma: no cover
    """``F_j = I_j A_j + V_j ×* (I_j V_j)`` at ``o`` (body ``j``'s inertia, no subtree)."""
    f0, f1, f2, n0, n1, n2 = _inertia_times(KM, KW, j, KW_A)
    h0, h1, h2, h3, h4, h5 = _inertia_times(KM, KW, j, KW_V)
    v0, v1, v2 = KW[j, KW_V], KW[j, KW_V + 1], KW[j, KW_V + 2]
    w0, w1, w2 = KW[j, KW_V + 3], KW[j, KW_V + 4], KW[j, KW_V + 5]
    KW[j, KW_F] = f0 + (w1 * h2 - w2 * h1)
    KW[j, KW_F + 1] = f1 + (w2 * h0 - w0 * h2)
    KW[j, KW_F + 2] = f2 + (w0 * h1 - w1 * h0)
    KW[j, KW_F + 3] = n0 + (v1 * h2 - v2 * h1) + (w1 * h5 - w2 * h4)
    KW[j, KW_F + 4] = n1 + (v2 * h0 - v0 * h2) + (w2 * h3 - w0 * h5)
    KW[j, KW_F + 5] = n2 + (v0 * h1 - v1 * h0) + (w0 * h4 - w1 * h3)


@_njit
def local_twist(
    KM: np.ndarray,
    oR: np.ndarray,
    op: np.ndarray,
    JO: np.ndarray,
    v: np.ndarray,
    joint: int,
    lin: np.ndarray,
    ang: np.ndarray,
) -> None:  # pragma: no cover
    """Joint ``joint``'s twist at velocity ``v`` in its own frame (Pinocchio's ``data.v``).

    ``lin`` [m/s]: the velocity of the joint's origin, ``ang`` [rad/s]; both in the joint
    frame. The joint columns of the joint's support summed at the base origin, then moved
    to the joint.
    """
    tw = np.zeros(6)
    j = joint
    while j > 0:
        iv = int(KM[j, KM_IV])
        nc = 6 if KM[j, KM_TYPE] == J_FREE else 1
        for k in range(iv, iv + nc):
            for r in range(6):
                tw[r] += JO[r, k] * v[k]
        j = int(KM[j, KM_PARENT])
    r0, r1, r2 = op[joint, 0] - op[1, 0], op[joint, 1] - op[1, 1], op[joint, 2] - op[1, 2]
    w0, w1, w2 = tw[3], tw[4], tw[5]
    l0 = tw[0] + (w1 * r2 - w2 * r1)
    l1 = tw[1] + (w2 * r0 - w0 * r2)
    l2 = tw[2] + (w0 * r1 - w1 * r0)
    for c in range(3):
        lin[c] = oR[joint, 0, c] * l0 + oR[joint, 1, c] * l1 + oR[joint, 2, c] * l2
        ang[c] = oR[joint, 0, c] * w0 + oR[joint, 1, c] * w1 + oR[joint, 2, c] * w2


@_njit
def rnea(
    KM: np.ndarray,
    JO: np.ndarray,
    KW: np.ndarray,
    gravity: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    tau: np.ndarray,
) -> None:  # pragma: no cover
    """Inverse dynamics ``tau = M(q) a + n(q, v)`` (nv,) (Pinocchio's ``rnea``), at the q of KW.

    Recursive Newton–Euler at the base origin in world axes; ``gravity`` [m/s²] the
    gravity vector; the kinematics (:func:`kinematics`) at ``q`` first. ``M`` includes
    the joints' rotor inertias (``KM_ARMATURE``, Pinocchio's ``model.armature``): a
    revolute joint's row gets ``I_a a_j`` (the rotor spins with the joint; its reaction
    on the base and its gyroscopic terms are left out, as in Pinocchio and MuJoCo).
    """
    u = np.empty(6)
    for r in range(6):
        KW[0, KW_V + r] = 0.0
        KW[0, KW_A + r] = -gravity[r] if r < 3 else 0.0
    for j in range(1, KM.shape[0]):
        par = int(KM[j, KM_PARENT])
        iv = int(KM[j, KM_IV])
        nc = 6 if KM[j, KM_TYPE] == J_FREE else 1
        for r in range(6):
            s = 0.0
            t = KW[par, KW_A + r]
            for k in range(iv, iv + nc):
                s += JO[r, k] * v[k]
                t += JO[r, k] * a[k]
            u[r] = s
            KW[j, KW_V + r] = KW[par, KW_V + r] + s
            KW[j, KW_A + r] = t
        _spatial_cross(KW, j, KW_V, u, KW_A)
        _body_force(KM, KW, j)
    for j in range(KM.shape[0] - 1, 0, -1):
        iv = int(KM[j, KM_IV])
        nc = 6 if KM[j, KM_TYPE] == J_FREE else 1
        for k in range(iv, iv + nc):
            s = 0.0
            for r in range(6):
                s += JO[r, k] * KW[j, KW_F + r]
            tau[k] = s + KM[j, KM_ARMATURE] * a[k]
        par = int(KM[j, KM_PARENT])
        if par > 0:
            for r in range(6):
                KW[par, KW_F + r] += KW[j, KW_F + r]


# ---------------------------------------------------------------- the control period
# Rows of the torque array TQ (N_TROWS, n_joints).
T_MAX, T_WATCH, T_TAU, T_TRIAL = range(4)  # limits [N·m]; watch threshold; reported; trial
N_TROWS = 4


@_njit
def commit(
    KM: np.ndarray,
    oR: np.ndarray,
    op: np.ndarray,
    JO: np.ndarray,
    jac: np.ndarray,
    KW: np.ndarray,
    ag: np.ndarray,
    com: np.ndarray,
    inertia: np.ndarray,
    MATS: np.ndarray,
    ST: np.ndarray,
    PI: np.ndarray,
    F: np.ndarray,
    impulse: np.ndarray,
    qnew: np.ndarray,
    vnew: np.ndarray,
) -> None:  # pragma: no cover
    """The substep's end: kinematics at ``qnew``, then :func:`finish` (base velocity at it)."""
    kinematics(KM, qnew, oR, op, JO, jac, KW, ag, com, inertia)
    finish(inertia, com, MATS, ST, ag, vnew, F, PI, impulse)


@_njit
def substep_torques(
    P: np.ndarray,
    G3: np.ndarray,
    PI: np.ndarray,
    ST: np.ndarray,
    MATS: np.ndarray,
    body_force: np.ndarray,
    body_moment: np.ndarray,
    wrenches: np.ndarray,
    gen: np.ndarray,
    MASK: np.ndarray,
    KIN: Any,
    v: np.ndarray,
    vnew: np.ndarray,
    momentum_base: bool,
    out: np.ndarray,
) -> None:  # pragma: no cover
    """Joint torques [N·m] ``out`` of the substep from ``v`` to ``vnew``, at the current q.

    :func:`rnea` at ``v̇ = (vnew − v) / h`` (``KIN`` the kinematics arrays ``(KM, oR, op,
    JO, jac, KW, ag, com, inertia)`` at q), then :func:`joint_torques`: the contact
    forces' share and, with ``momentum_base``, the base coupling (see
    ``ContactSimulator._joint_torques``); the body wrenches on the way. The joints'
    viscous friction (``KM_DAMPING``) at ``vnew`` is added: the actuator overcomes it.
    """
    KM, oR, op, JO, jac, KW, ag = KIN[0], KIN[1], KIN[2], KIN[3], KIN[4], KIN[5], KIN[6]
    h = ST[S_H]
    nv = v.shape[0]
    vdot = np.empty(nv)
    for k in range(nv):
        vdot[k] = (vnew[k] - v[k]) / h
    rn = np.empty(nv)
    rnea(KM, JO, KW, ST[S_GRAV : S_GRAV + 3], v, vdot, rn)
    joint_torques(
        P[FORCE : FORCE + 3], G3, PI, ST, MATS, body_force, body_moment, wrenches, jac, MASK,
        gen, rn, oR[1], op[1], ag, momentum_base, out,
    )  # fmt: skip
    for j in range(2, KM.shape[0]):
        iv = int(KM[j, KM_IV])
        out[iv - 6] += KM[j, KM_DAMPING] * vnew[iv]


@_njit
def _torque_check(
    TQ: np.ndarray, check: bool, watch: bool, last: bool
) -> tuple[bool, bool]:  # pragma: no cover
    """``(watch, over)`` from the trial torques ``TQ[T_TRIAL]`` (see ``_check_torques``)."""
    nj = TQ.shape[1]
    if check and not watch:
        for k in range(nj):
            if abs(TQ[T_TRIAL, k]) > TQ[T_WATCH, k]:
                watch = True
    over = False
    if watch:
        for k in range(nj):
            if abs(TQ[T_TRIAL, k]) > TQ[T_MAX, k]:
                over = True
    return watch, over


@_njit
def period(
    P: np.ndarray,
    PI: np.ndarray,
    G3: np.ndarray,
    JC: np.ndarray,
    TW: np.ndarray,
    MASK: np.ndarray,
    JA: np.ndarray,
    ST: np.ndarray,
    MATS: np.ndarray,
    BX: np.ndarray,
    FL: np.ndarray,
    PL: np.ndarray,
    impulse: np.ndarray,
    starts: np.ndarray,
    threshold: float,
    KIN: Any,
    readout: Any,
    TQ: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    qnew: np.ndarray,
    vnew: np.ndarray,
    i0: int,
    n: int,
    flags: Any,
) -> tuple[int, bool]:  # pragma: no cover
    """Substeps ``i0 .. n−1`` of the period, ``q`` and ``v`` updated in place.

    ``flags = (refresh, ideal, check_pos, limit_torque, watch, impact)``: refresh the
    active bodies at substep 0; the servo flags; the torque limits on, the period watched
    and the contact force [N] above which it becomes watched. Torques are checked as in
    ``ContactSimulator._check_torques``; the reported ones (``TQ[T_TAU]``) are the last
    substep's. Stops before committing a substep whose torques exceed a limit.

    Returns:
        ``(i, watch)``: ``i = n`` when done, else the substep to saturate (its trial
        torques in ``TQ[T_TRIAL]``, its trial state in ``qnew``, ``vnew``); the watch.
    """
    refresh, ideal, check_pos, limit_torque, watch, impact = flags
    KM, oR, op, JO, jac, KW, ag, com, inertia = KIN
    body_force, body_moment, wrenches, gen = readout
    h = ST[S_H]
    for i in range(i0, n):
        last = i == n - 1
        phase = 11 if (refresh and i == 0) else 3
        substep(
            P, PI, G3, JC, TW, MASK, JA, ST, MATS, oR, op, jac, ag, BX, FL, PL, impulse,
            starts, threshold, q, v, vnew, i * h, phase, ideal, check_pos, last, qnew,
        )  # fmt: skip
        if limit_torque and not watch and ST[S_WRENCH + 2] > impact:
            watch = True
        check = i == 0 or last
        trial = limit_torque and (watch or check)
        if trial or last:
            substep_torques(
                P, G3, PI, ST, MATS, body_force, body_moment, wrenches, gen, MASK, KIN, v,
                vnew, True, TQ[T_TRIAL],
            )  # fmt: skip
        if trial:
            watch, over = _torque_check(TQ, check, watch, last)
            if over:
                return i, watch
        if last:
            TQ[T_TAU] = TQ[T_TRIAL]
        commit(KM, oR, op, JO, jac, KW, ag, com, inertia, MATS, ST, PI, P[FORCE : FORCE + 3],
               impulse, qnew, vnew)  # fmt: skip
        q[:] = qnew
        v[:] = vnew
    return n, watch
