"""Sole conformation: the IK's sole orientation follows a sole the ankle compliance turns.

*Not in the paper* (an addition of wbcomp, switchable: ``conformation: off``). The ankle
compliance (Eqs. (17)-(21)) turns a loaded sole by at most its clamp (±5° roll/pitch by
default). The IK places the soles in its own world, in which the torso is upright, so when a
sole has to turn further to rest on the terrain — a sole landing with its toes on a box edge
and its heel over the ground (atan(H / 0.185 m) = 12° for a 4 cm box), or with its heel on a
far edge and its toes reaching down — the rest of the rotation turns the whole robot: with
stiff joints the torso tilts by θ = α - (Δθ + c), α the real sole angle, Δθ the compliance's
offset, c this module's correction (the diagnosis in ``docs/walking.md``). A blind
walker cannot know the terrain in advance, but it can read the sole's real orientation by
kinematics from the IMU and the encoders once the sole bears weight.

**Law**, per foot and axis (roll about the sole's x axis, pitch about its y axis, the
compliance's axes), each control period, with Δθ the compliance's own offset (its clamped
output) and θ_IK the IK's (Δθ plus the swing leveling, clamped):

* *loaded* (measured f_z ≥ ``min_force`` and the foot stands: planned contact or an early
  touch) **and** the compliance pushes: |Δθ| ≥ ``activation`` × its clamp. Then the
  correction moves at ``rate`` towards the value that makes the IK's sole match the real
  one, c* = α - θ_IK (clamped to ±``limit``), **only if that move is in the direction Δθ
  pushes** ((c* - c) Δθ > 0). Otherwise it is held.
* *not loaded* (swinging, unloaded, hoisted): the correction returns to zero at ``rate``.

Why the direction rule: a sole that conforms to terrain is turned by the compliance towards
its unloaded side (toes on an edge: toe-up until the heel is down), and a flat sole that
starts to tip onto an edge (the heel lifting as the robot rolls over its toes) turns
against it, so the correction does not follow that. It cannot tell a conforming sole from
one resting on a line contact in its middle (a sole overhanging a box edge, which the
compliance turns towards the drop): that one is followed up to ``limit``. ``activation``
keeps the correction out of normal flat-ground walking, where the offsets stay within a
fraction of a degree. Limitation: a correction is held, not decayed, while its foot stays
loaded (a sole that conformed and then flattens again keeps it until it lifts off). The
compliance's own offsets, its clamps and Eqs. (17)-(21) are unchanged: the correction is
added to the IK's sole targets after them, like the landing heights of
:class:`~wbcomp.walking.landing.LandingAdapter`.

The sole angle α is the real sole's roll and pitch about its own axes: for
R_world_sole = R_z(ψ) R_x(θ_r) R_y(θ_p) (the offset rotation of
:func:`~wbcomp.ik.targets.offset_sole_poses` on a level, yawed plan sole), ψ is the
heading of the sole's y axis and the normal in that heading frame is n = [sin θ_p,
-sin θ_r cos θ_p, cos θ_r cos θ_p], so θ_p = atan2(n_x, √(n_y² + n_z²)) and
θ_r = atan2(-n_y, n_z). Read about the sole's own heading, a drift of the robot's heading
against the plan does not mix roll and pitch. R_world_sole = R_world_base R_base_sole:
the estimator's base orientation (IMU) and the encoders' kinematics. (The walking plan's
soles are level; a plan with tilted soles would need α relative to them.)

The period's arithmetic is one scalar function (:func:`wbcomp.walking._kernels.
conformation_step`), compiled with numba when available, else run as plain Python.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any

import numpy as np

from ..config import ConfigBase, NonNegative, Positive, Range
from ..exceptions import ParameterError
from ._kernels import conformation_step as _compiled
from ._kernels import conformation_step_reference as _reference

__all__ = ["SoleConformation", "SoleConformationConfig"]


@dataclass(frozen=True)
class SoleConformationConfig(ConfigBase):
    """Sole conformation (module docstring); an addition, not in the paper.

    Every number here is wbcomp's estimate.

    Attributes:
        enabled: Run it (``False``: the corrections stay zero).
        activation: [-] fraction of the compliance's roll/pitch clamp the offset of an
            axis must reach before the correction of that axis may move.
        rate: [rad/s] largest rate of change of a correction (towards the real sole when
            loaded, back to zero when not).
        limit: [rad] clamp of each correction, at most π/4 (on top of the compliance's own
            clamp; 12°: a sole bridging a 4 cm step over its length).
        min_force: [N] measured vertical force above which a standing foot is loaded.
    """

    enabled: bool = True
    activation: Annotated[float, Range(0.0, 1.0)] = 0.3
    rate: Annotated[float, Positive] = 0.75
    limit: Annotated[float, Range(0.0, math.pi / 4)] = math.radians(12.0)
    min_force: Annotated[float, NonNegative] = 50.0


class SoleConformation:
    """Roll/pitch corrections of the soles' IK targets that follow conforming soles.

    Args:
        config: Activation, rate, clamp and load threshold.
        dt: [s] control period (> 0).
    """

    def __init__(self, config: SoleConformationConfig | None = None, dt: float = 0.004) -> None:
        if isinstance(dt, bool) or not isinstance(dt, int | float) or not 0.0 < dt < math.inf:
            raise ParameterError("dt", dt, "must be finite and > 0 [s]")
        self.config = config if config is not None else SoleConformationConfig()
        self.dt = float(dt)
        #: Current ``[c_r, c_p]`` per foot (2, 2) [rad], in each sole's axes.
        self.correction = np.zeros((2, 2))
        #: Real ``[θ_r, θ_p]`` of each sole relative to its plan at the last step (2, 2) [rad].
        self.tilt = np.zeros((2, 2))

    def reset(self) -> None:
        """Zero both corrections."""
        self.correction.fill(0.0)
        self.tilt.fill(0.0)

    def step(
        self,
        R_world_base: np.ndarray,
        R_base_soles: tuple[np.ndarray, np.ndarray],
        push: np.ndarray,
        offset: np.ndarray,
        clamp: np.ndarray,
        fz: np.ndarray,
        contact: np.ndarray,
        touched: np.ndarray,
    ) -> np.ndarray:
        """One period: update the corrections and add them to the IK's sole offsets.

        Args:
            R_world_base: Estimated base orientation (3, 3) (from the IMU).
            R_base_soles: The (left, right) sole orientations in the base frame (3, 3)
                (encoder kinematics).
            push: The ankle compliance's ``[Δp_z, Δθ_r, Δθ_p]`` per sole (2, 3) [m, rad,
                rad] (its clamped output): the activation and direction rule.
            offset: The IK's ``[Δp_z, Δθ_r, Δθ_p]`` per sole (2, 3) [m, rad, rad]: the
                compliance's offsets and the swing leveling after their clamp. Its
                roll/pitch columns get the corrections added, in place (may be ``push``
                itself only if the compliance's own output may be changed).
            clamp: The roll/pitch clamp of the offsets (2,) [rad].
            fz: Measured vertical force per foot (2,) [N].
            contact: Planned contacts (2,) bool.
            touched: Early touches of swinging feet (2,) bool (a foot stands if either).

        Returns:
            :attr:`correction` (2, 2) [rad], updated in place (:attr:`tilt` holds the real
            sole tilts). A non-finite force holds that foot's corrections, a non-finite tilt
            its push.

        Raises:
            ParameterError: ``push`` or ``offset`` is not a (2, 3) float array.
        """
        cfg = self.config
        if not cfg.enabled:
            return self.correction
        for name, a in (("push", push), ("offset", offset)):
            if not (type(a) is np.ndarray and a.shape == (2, 3) and a.dtype == np.float64):
                raise ParameterError(name, a, "must be a (2, 3) float64 array")
        args = (
            R_world_base,
            R_base_soles[0],
            R_base_soles[1],
            push,
            offset,
            clamp,
            fz,
            contact,
            touched,
            self.correction,
            self.tilt,
            cfg.activation,
            cfg.rate * self.dt,
            cfg.limit,
            cfg.min_force,
        )
        kernel = _reference
        if _compiled is not None and _plain(args[:9]):
            kernel = _compiled
        kernel(*args)
        return self.correction


def _plain(arrays: tuple[Any, ...]) -> bool:
    """Every input an ndarray of the kernel's dtype (else the plain-Python reference)."""
    for a in arrays:
        if type(a) is not np.ndarray or a.dtype not in (_F64, _BOOL):
            return False
    return True


_F64 = np.dtype(np.float64)
_BOOL = np.dtype(np.bool_)
