"""Penalty contacts between the robot's contact points and the terrain, all points at once.

Each contact point ``i`` inside the terrain (depth ``d_i > 0`` along outward normal
``n_i``) gets a normal force ``f_n = max(0, k_i d_i − c_i ḋ_i)`` (spring-damper, never
pulling) and a friction force bounded by the Coulomb cone ``|f_t| <= μ_i f_n``. Two
regularisations of Coulomb friction are available:

``anchor`` (default)
    Elasto-plastic ("stick spring"): each point in contact is tied to an anchor on the
    surface by a tangential spring-damper ``f_t = −k_t s − c_t v_t``; when that exceeds
    the cone the force is scaled onto it and the anchor slides along. Static friction
    holds without creep (a standing robot does not drift).
``viscous``
    Linear-saturated velocity regularisation ``f_t = −μ f_n v_t / max(|v_t|, v_ε)``:
    simpler and memoryless, but any tangential load makes the foot creep at a speed
    ``v_ε |f_t| / (μ f_n)``.

Stiffness and damping come per body from ``robot.contact_bodies`` (sole cushions, knee,
hand and chest pads) and can be overridden per body in :class:`ContactConfig`.

The law is compiled (``_forces_flat``, ``_forces_general`` and ``project_cone`` in
:mod:`wbcomp.sim._kernels`, run by the simulator on all points at once);
:class:`ContactModel` holds its per-point parameters and :meth:`ContactModel.forces`
evaluates it on given points.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np

from ..config import ConfigBase, NonNegative, Positive
from ..exceptions import ConfigError
from . import _kernels as _k

__all__ = ["BodyContactConfig", "ContactConfig", "ContactModel"]


@dataclass(frozen=True)
class BodyContactConfig(ConfigBase):
    """Per-body overrides of the robot description's contact parameters.

    Attributes:
        stiffness: [N/m] per contact point (``None``: the robot's value).
        damping: [N·s/m] per contact point (``None``: the robot's value).
        friction: Coulomb coefficient μ of this body (``None``: the global one), e.g. low
            for gloved hands that slide.
    """

    stiffness: Annotated[float, NonNegative] | None = None
    damping: Annotated[float, NonNegative] | None = None
    friction: Annotated[float, NonNegative] | None = None


@dataclass(frozen=True)
class ContactConfig(ConfigBase):
    """Contact and friction parameters.

    Attributes:
        friction: Coulomb friction coefficient μ.
        friction_model: ``"anchor"`` (stick spring, no creep) or ``"viscous"``.
        tangential_stiffness_ratio: Anchor spring k_t as a fraction of the point's normal
            stiffness.
        tangential_damping_ratio: Anchor damper c_t as a fraction of the point's normal
            damping.
        slip_velocity: [m/s] regularisation velocity v_ε of the ``viscous`` model.
        bodies: Contact body name -> overrides.
        project_cone: Project the point forces the linearly implicit step corrected back
            onto the friction cone; the stick anchors of the projected points slide.
            Without it a sticking point's corrected force can leave the cone at impacts
            (seen: 4.3 kN tangential on a 139 N normal force). Pulling points are released
            (no force) either way: a contact never pulls.
        plates: On terrain with boxes, each sole is also a plate: the box-top corners
            and edge crossings reaching through the sole rectangle become contact
            points of the sole (``plate_slots`` in :mod:`wbcomp.sim._kernels`), so a
            block between the sole's own points carries it.
        plate_slots: Contact points each sole keeps for terrain features (wbcomp's
            estimate: 16, four blocks' corners under one sole).
        plate_depth: [m] deepest feature a sole's plate takes (wbcomp's estimate: 1 cm;
            deeper, a box side face stops the sole's own points).
        plate_drift: [m] slip of a plate contact's material point from its feature
            before it re-seats over it (wbcomp's estimate).
        plate_line_ratio: Without ``plate_share``, the stiffness of a sole along a
            terrain edge under it, per metre of edge, as a fraction of the sole's flat
            stiffness per metre of its width (:mod:`wbcomp.sim.plates`; wbcomp's choice:
            0, the edge held at its ends by point contacts; with 1 a sole partly on a box
            is up to twice as stiff as flat).
        plate_point_ratio: Without ``plate_share``, the stiffness of a sole at a terrain
            feature (a box corner pressed into the sole, an edge's end), as a fraction of
            one of the sole's own points' (wbcomp's estimate: 1).
        plate_share: Every contact of a sole in contact, its own points and its plate
            slots, shares the sole's flat stiffness by depth (:mod:`wbcomp.sim.plates`):
            the sole is a rigid plate whose compliance lies behind its face, as stiff on
            one edge, a block or a corner as flat, never stiffer; each contact keeps an
            own point's damping ratio (wbcomp's choice). Else each own point keeps the robot's
            per-point stiffness and a slot takes ``plate_point_ratio`` and
            ``plate_line_ratio``.
        plate_share_max: The most of the sole's flat stiffness one contact takes under
            ``plate_share``, in own points' stiffnesses (``None``: no cap, a lone corner
            takes the whole sole's; wbcomp's choice).
    """

    friction: Annotated[float, NonNegative] = 0.8
    friction_model: Literal["anchor", "viscous"] = "anchor"
    tangential_stiffness_ratio: Annotated[float, Positive] = 1.0
    tangential_damping_ratio: Annotated[float, NonNegative] = 1.0
    slip_velocity: Annotated[float, Positive] = 0.01
    bodies: dict[str, BodyContactConfig] = field(default_factory=dict)
    project_cone: bool = False
    plates: bool = True
    plate_slots: Annotated[int, Positive] = 16
    plate_depth: Annotated[float, Positive] = 0.01
    plate_drift: Annotated[float, Positive] = 0.005
    plate_line_ratio: Annotated[float, NonNegative] = 0.0
    plate_point_ratio: Annotated[float, Positive] = 1.0
    plate_share: bool = True
    plate_share_max: Annotated[float, Positive] | None = None


class ContactModel:
    """Per-point parameters of the spring-damper normal force and regularised friction.

    Args:
        bodies: The robot's contact bodies (``name``, ``points``, ``stiffness``,
            ``damping`` attributes, as ``robot.contact_bodies``).
        config: Friction parameters and per-body overrides.

    Attributes:
        names: Contact body names, in the order of :attr:`body_index`.
        body_index: (n,) index of the body each point belongs to.
        stiffness: (n,) [N/m] normal stiffness per point.
        damping: (n,) [N·s/m] normal damping per point.
        friction: (n,) Coulomb μ per point.
        tangential_stiffness: (n,) [N/m] stick-spring stiffness ``k_t``.
        tangential_damping: (n,) [N·s/m] stick damper ``c_t``.
        inverse_tangential_stiffness: (n,) [m/N] ``1 / k_t`` (0 where ``k_t`` is 0).
        anchors: (3, n) [m] stick anchors, one column per point.
        sum_by_body: (n, n_bodies) 0/1 matrix: ``x @ sum_by_body`` sums columns per body.
    """

    def __init__(self, bodies: Sequence[Any], config: ContactConfig | None = None) -> None:
        self.config = config if config is not None else ContactConfig()
        names = [b.name for b in bodies]
        for key in self.config.bodies:
            if key not in names:
                raise ConfigError(
                    f"sim.contact.bodies.{key}", f"unknown contact body; valid: {', '.join(names)}"
                )
        self.names: tuple[str, ...] = tuple(names)
        counts = [np.asarray(b.points).reshape(-1, 3).shape[0] for b in bodies]
        self.body_index = np.repeat(np.arange(len(bodies)), counts)
        k, c, mu = [], [], []
        for b, n in zip(bodies, counts, strict=True):
            override = self.config.bodies.get(b.name, BodyContactConfig())
            k.append(np.full(n, b.stiffness if override.stiffness is None else override.stiffness))
            c.append(np.full(n, b.damping if override.damping is None else override.damping))
            friction = self.config.friction if override.friction is None else override.friction
            mu.append(np.full(n, friction))
        self.stiffness = np.concatenate(k).astype(float)
        self.damping = np.concatenate(c).astype(float)
        self.friction = np.concatenate(mu).astype(float)
        self.tangential_stiffness = self.config.tangential_stiffness_ratio * self.stiffness
        self.tangential_damping = self.config.tangential_damping_ratio * self.damping
        kt = self.tangential_stiffness
        self.inverse_tangential_stiffness = np.where(kt > 0, 1.0 / np.maximum(kt, 1e-300), 0.0)
        self.n_points = int(self.body_index.size)
        self.anchors = np.zeros((3, self.n_points))
        self.sum_by_body = np.zeros((self.n_points, len(bodies)))
        self.sum_by_body[np.arange(self.n_points), self.body_index] = 1.0

    def reset(self, points: np.ndarray) -> None:
        """Put every stick anchor under its point (points as columns, (3, n) [m])."""
        self.anchors[:] = points

    def forces(
        self,
        points: np.ndarray,
        velocities: np.ndarray,
        depth: np.ndarray,
        normal: np.ndarray | None,
        step: float = 0.0,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Contact force on every point, the normal forces and their velocity gains.

        The simulator's law (general normals; ``normal=None`` is +z everywhere) on the
        given points, with the anchors of this model (updated as one substep would).
        The gains are what a linearly implicit integrator needs: over a step ``h`` the
        force on point ``i`` changes with its velocity change ``ΔV`` by
        ``−(b_i ΔV + (a_i − b_i)(n_i·ΔV) n_i)``, where ``a_i = c_i + h k_i`` (normal),
        ``b_i`` likewise with the tangential spring and damper for a sticking anchor,
        the secant slope ``μ f_n / max(|v_t|, v_ε)`` for the viscous model, and 0 for a
        sliding anchor or a point out of contact.

        Args:
            points: (3, n) [m] world positions.
            velocities: (3, n) [m/s] world velocities.
            depth: (n,) [m] penetration (> 0 inside the terrain).
            normal: (3, n) outward unit normals, or ``None`` for +z everywhere.
            step: [s] integration step ``h`` used in the gains.

        Returns:
            ``(forces (3, n) [N] world, normal_force (n,) [N], a (n,) [N·s/m],
            b (n,) [N·s/m])``.
        """
        P = self.point_array(step)
        P[_k.PTS : _k.PTS + 3] = points
        P[_k.VEL : _k.VEL + 3] = velocities
        P[_k.DEPTH] = depth
        if normal is None:
            P[_k.NORMAL + 2] = 1.0
        else:
            P[_k.NORMAL : _k.NORMAL + 3] = normal
        anchor = self.config.friction_model == "anchor"
        _k.point_forces(P, anchor, self.config.slip_velocity)
        self.anchors[:] = P[_k.ANC : _k.ANC + 3]
        forces = P[_k.FSTAR : _k.FSTAR + 3].copy()
        return forces, P[_k.FN].copy(), P[_k.GAINS + 2].copy(), P[_k.GAINS].copy()

    def point_array(self, step: float) -> np.ndarray:
        """The kernels' per-point array with this model's parameters and anchors.

        Args:
            step: [s] integration step ``h`` of the velocity gains.
        """
        P = np.zeros((_k.N_PROWS, self.n_points))
        P[_k.K_N] = self.stiffness
        P[_k.C_N] = self.damping
        P[_k.K_T] = self.tangential_stiffness
        P[_k.C_T] = self.tangential_damping
        P[_k.MU] = self.friction
        P[_k.INV_KT] = self.inverse_tangential_stiffness
        P[_k.GAIN_N] = self.damping + step * self.stiffness
        P[_k.GAIN_T] = self.tangential_damping + step * self.tangential_stiffness
        P[_k.ANC : _k.ANC + 3] = self.anchors
        return P
