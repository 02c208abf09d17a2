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
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np

from ..config import ConfigBase, NonNegative, Positive
from ..exceptions import ConfigError
from ._fast import ONE as _ONE
from ._fast import TINY as _TINY
from ._fast import ZERO as _ZERO
from ._fast import count_nonzero as _count_nonzero
from ._fast import scalar as _scalar

__all__ = ["BodyContactConfig", "ContactConfig", "ContactModel", "cross_rows"]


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
            onto the friction cone (and drop pulling normal forces); the stick anchors of
            the projected points slide. Without it a sticking point's corrected force can
            leave the cone at impacts (seen: 4.3 kN tangential on a 139 N normal force).
    """

    friction: Annotated[float, NonNegative] = 0.8
    friction_model: Literal["anchor", "viscous"] = "anchor"
    tangential_stiffness_ratio: Annotated[float, Positive] = 1.0
    tangential_damping_ratio: Annotated[float, NonNegative] = 1.0
    slip_velocity: Annotated[float, Positive] = 0.01
    bodies: dict[str, BodyContactConfig] = field(default_factory=dict)
    project_cone: bool = False


def cross_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product of two (n, 3) arrays, written out component-wise."""
    out = np.empty(np.broadcast(a, b).shape)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


class ContactModel:
    """Spring-damper normal force and regularised Coulomb friction on stacked points.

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
            k.append(
                np.full(n, override.stiffness if override.stiffness is not None else b.stiffness)
            )
            c.append(np.full(n, override.damping if override.damping is not None else b.damping))
            mu.append(
                np.full(
                    n, override.friction if override.friction is not None else self.config.friction
                )
            )
        self.stiffness = np.concatenate(k).astype(float)
        self.damping = np.concatenate(c).astype(float)
        self.friction = np.concatenate(mu).astype(float)
        self._kt = self.config.tangential_stiffness_ratio * self.stiffness
        self._ct = self.config.tangential_damping_ratio * self.damping
        self._inv_kt = np.where(self._kt > 0, 1.0 / np.maximum(self._kt, 1e-300), 0.0)
        self._anchor_model = self.config.friction_model == "anchor"
        self._v_eps = self.config.slip_velocity
        self.n_points = int(self.body_index.size)
        self._gain_step = -1.0
        self._ground = np.nan  # ground height written into anchors[2] (NaN: not written)
        self._ground0 = _ZERO
        self._gain_n = self.damping
        self._gain_t = self._ct
        self._k3 = np.stack((self._kt, self._kt, self.stiffness))
        self._c3 = np.stack((self._ct, self._ct, self.damping))
        self._w3 = np.zeros((3, self.n_points))
        #: Stick anchors, one column per point (3, n) [m].
        self.anchors = np.zeros((3, self.n_points))
        #: (n_points, n_bodies) 0/1 matrix: ``x @ sum_by_body`` sums columns per body.
        self.sum_by_body = np.zeros((self.n_points, len(bodies)))
        self.sum_by_body[np.arange(self.n_points), self.body_index] = 1.0

    def reset(self, points: np.ndarray) -> None:
        """Put every stick anchor under its point (points as columns, (3, n) [m])."""
        self.anchors[:] = points
        self._ground = np.nan

    def project_cone(
        self, f: np.ndarray, points: np.ndarray, normal: np.ndarray | None
    ) -> np.ndarray | None:
        """Corrected point forces projected onto the friction cone, or ``None`` if inside.

        Args:
            f: (3, n) [N] point forces (world) after the implicit correction.
            points: (3, n) [m] point positions (their anchors slide where projected).
            normal: (3, n) outward unit normals, or ``None`` for +z everywhere.

        Returns:
            The projected forces (a new array), or ``None`` when every force is in its cone.
        """
        if normal is None:
            fn = f[2]
            ft = f[:2]
        else:
            fn = np.add.reduce(f * normal, axis=0)
            ft = f - fn * normal
        mag = np.sqrt(np.add.reduce(ft * ft, axis=0))
        limit = self.friction * np.maximum(fn, 0.0)
        bad = (mag > limit * (1.0 + 1e-9) + 1e-9) | (fn < 0.0)
        if not _count_nonzero(bad):
            return None
        scale = np.where(bad, limit / (mag + 1e-300), 1.0)
        fn_p = np.maximum(fn, 0.0)
        out = np.empty_like(f)
        if normal is None:
            out[:2] = ft * scale
            out[2] = fn_p
            self.anchors[:2] = np.where(bad, points[:2] + self._inv_kt * out[:2], self.anchors[:2])
        else:
            ft_p = ft * scale
            np.add(ft_p, fn_p * normal, out=out)
            np.copyto(self.anchors, points + self._inv_kt * ft_p, where=bad)
            self._ground = np.nan
        return out

    def forces_flat(
        self, points: np.ndarray, velocities: np.ndarray, ground: float, step: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`forces` on flat ground at height ``ground`` (every normal is +z).

        Same law with fewer operations: the anchors' z is the ground, so one spring-damper
        on the three axes gives the stick friction and the normal force at once.

        Returns:
            ``(forces (3, n) [N], normal_force (n,) [N], gains (3, n) [N·s/m])`` where
            ``gains`` is the diagonal ``(b, b, a)`` of the velocity gain in world axes (a
            buffer of the model, overwritten by the next call).
        """
        if step != self._gain_step:
            self._set_gains(step)
        anchors = self.anchors
        if ground != self._ground:  # (only this method writes anchors[2] in between)
            anchors[2] = ground
            self._ground, self._ground0 = ground, _scalar(ground)
        trial = self._k3 * (anchors - points) - self._c3 * velocities
        fn = trial[2]
        pressed = (fn > _ZERO) & (points[2] < self._ground0)
        fn *= pressed
        gains = self._w3
        np.multiply(self._gain_n, pressed, out=gains[2])
        ft = trial[:2]
        if self._anchor_model:
            sq = ft * ft
            mag = np.sqrt(np.add(sq[0], sq[1], out=sq[0]), out=sq[0])  # |f_t|
            scale = np.minimum(self.friction * fn / (mag + _TINY), _ONE)
            free = scale < _ONE
            ft *= scale
            # sliding anchors follow their points; sticking ones stay
            np.copyto(anchors[:2], points[:2] + self._inv_kt * ft, where=free)
            gains[0] = gains[1] = self._gain_t * ~free
        else:
            vt = velocities[:2]
            speed = np.sqrt(np.add.reduce(vt * vt, axis=0))
            b = self.friction * fn / np.maximum(speed, self._v_eps)
            trial[:2] = -b * vt
            gains[0] = gains[1] = b
        return trial, fn, gains

    def _set_gains(self, step: float) -> None:
        self._gain_step = step
        self._gain_n = self.damping + step * self.stiffness
        self._gain_t = self._ct + step * self._kt

    def forces(
        self,
        points: np.ndarray,
        velocities: np.ndarray,
        depth: np.ndarray,
        normal: np.ndarray | None,
        step: float = 0.0,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Contact force on every point, the normal forces and their velocity gains.

        Points are stored as columns (the simulator's layout). Updates the stick anchors
        (call once per simulation substep). The gains are what a linearly implicit
        integrator needs: over a step ``h`` the force on point ``i`` changes with its
        velocity change ``ΔV`` by ``−(b_i ΔV + (a_i − b_i)(n_i·ΔV) n_i)``, where
        ``a_i = c_i + h k_i`` (normal), ``b_i`` likewise with the tangential spring and
        damper for a sticking anchor, the secant slope ``μ f_n / max(|v_t|, v_ε)`` for the
        viscous model, and 0 for a sliding anchor or a point out of contact.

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
        if step != self._gain_step:
            self._set_gains(step)
        if normal is None:
            vn = velocities[2]
        else:
            vn = np.add.reduce(velocities * normal, axis=0)
        fn = self.stiffness * depth - self.damping * vn
        pressed = (depth > _ZERO) & (fn > _ZERO)
        fn *= pressed
        a = self._gain_n * pressed
        limit = self.friction * fn
        anchors = self.anchors
        if normal is None:
            s = points[:2] - anchors[:2]
            vt = velocities[:2]
        else:
            s = points - anchors
            s -= np.add.reduce(s * normal, axis=0) * normal
            vt = velocities - vn * normal
        if self._anchor_model:
            ft = self._kt * s + self._ct * vt  # minus the force
            mag = np.sqrt(np.add.reduce(ft * ft, axis=0))
            # scale < 1: the stick force leaves the cone (or the point is free: limit 0)
            scale = np.minimum(limit / (mag + _TINY), _ONE)
            free = scale < _ONE
            ft *= -scale
            # Sliding points drag their anchor so that the spring alone gives the cone
            # force; points out of contact (ft = 0) put it back under themselves.
            if normal is None:
                anchors[:2] = np.where(free, points[:2] + self._inv_kt * ft, anchors[:2])
            else:
                np.copyto(anchors, points + self._inv_kt * ft, where=free)
                self._ground = np.nan
            b = self._gain_t * ~free
        else:
            speed = np.sqrt(np.add.reduce(vt * vt, axis=0))
            b = limit / np.maximum(speed, self._v_eps)
            ft = -b * vt
        if normal is None:
            f = np.empty((3, self.n_points))
            f[:2] = ft
            f[2] = fn
        else:
            f = fn * normal + ft
        return f, fn, a, b
