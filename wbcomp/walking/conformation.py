"""Sole conformation: the IK's sole orientation follows a sole the ankle compliance turns.

*Not in the paper* (an addition of wbcomp, switchable: ``conformation: off``). The ankle
compliance (Eqs. (17)-(21)) turns a loaded sole by at most its clamp (±5° roll/pitch by
default). The IK places the soles in its own world, in which the torso is upright, so when a
sole has to turn further to rest on the terrain — a sole landing with its toes on a box edge
and its heel over the ground (atan(H / 0.185 m) = 12° for a 4 cm box), or with its heel on a
far edge and its toes reaching down — the rest of the rotation turns the whole robot: with
stiff joints the torso tilts by θ = α - (Δθ + c), α the real sole angle, Δθ the compliance's
offset, c this module's correction (session-4 diagnosis in ``docs/walking.md``). A blind
walker cannot know the terrain in advance, but it can read the sole's real orientation by
kinematics from the IMU and the encoders once the sole bears weight.

**Law**, per foot and axis (roll about the sole's x axis, pitch about its y axis, the
compliance's axes), each control period:

* *loaded* (measured f_z ≥ ``min_force`` and the foot stands: planned contact or an early
  touch) **and** the compliance pushes: |Δθ| ≥ ``activation`` × its clamp. Then the correction
  moves at ``rate`` towards the value that makes the IK's sole match the real one,
  c* = α - Δθ (clamped to ±``limit``), **only if that move is in the direction Δθ pushes**
  ((c* - c) Δθ > 0). Otherwise it is held.
* *not loaded* (swinging, unloaded, hoisted): the correction returns to zero at ``rate``.

Why the direction rule: a sole that tips over an edge because the robot rolls over it turns
*against* the compliance (which turns the sole to unload the loaded edge), so the
correction never follows a tipping sole, while a sole that conforms to terrain (the
compliance turning it to unload its first contact line) is followed up to where it really
rests. ``activation`` keeps the correction out of normal flat-ground walking, where the
offsets stay within a fraction of a degree. The compliance's own offsets, its clamps and
Eqs. (17)-(21) are unchanged: the correction is added to the IK's sole targets after them,
like the landing heights of :class:`~wbcomp.walking.swing.LandingAdapter`.

The sole angle α is read as the sole's normal in its planned frame (its IK target before
any offset): n = R_plan^T R_world_sole e_z = [sin θ_p, -sin θ_r cos θ_p, cos θ_r cos θ_p]
for the offset rotation R_x(θ_r) R_y(θ_p) of :func:`~wbcomp.ik.targets.offset_sole_poses`,
so θ_p = atan2(n_x, √(n_y² + n_z²)) and θ_r = atan2(-n_y, n_z). (A normal does not depend on
the sole's yaw about itself.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated

import numpy as np

from ..exceptions import ParameterError
from ..runner.schema import ConfigBase, NonNegative, Positive, Range

__all__ = ["SoleConformation", "SoleConformationConfig", "sole_tilt"]


@dataclass(frozen=True)
class SoleConformationConfig(ConfigBase):
    """Sole conformation (module docstring); an addition, not in the paper.

    Attributes:
        enabled: Run it (``False``: the corrections stay zero).
        activation: [-] fraction of the compliance's roll/pitch clamp the offset of an
            axis must reach before the correction of that axis may move.
        rate: [rad/s] largest rate of change of a correction (towards the real sole when
            loaded, back to zero when not).
        limit: [rad] clamp of each correction (on top of the compliance's own clamp).
        min_force: [N] measured vertical force above which a standing foot is loaded.
    """

    enabled: bool = True
    activation: Annotated[float, Range(0.0, 1.0)] = 0.3
    rate: Annotated[float, Positive] = 0.75
    limit: Annotated[float, NonNegative] = math.radians(12.0)
    min_force: Annotated[float, NonNegative] = 50.0


def sole_tilt(
    R_plan_soles: np.ndarray, R_world_soles: np.ndarray, out: np.ndarray | None = None
) -> np.ndarray:
    """Real roll and pitch of each sole relative to its planned frame (module docstring).

    Args:
        R_plan_soles: Planned sole orientations (n, 3, 3) (the IK targets before offsets).
        R_world_soles: Real sole orientations (n, 3, 3) (kinematics with the IMU).
        out: Optional (n, 2) array for the result.

    Returns:
        ``[θ_r, θ_p]`` per sole (n, 2) [rad], in the convention of the compliance offsets.
    """
    # n = R_planᵀ (R_world_sole e_z): the third column of each real rotation, into the plan
    n = np.einsum("kji,kj->ki", R_plan_soles, R_world_soles[:, :, 2])
    res = np.empty((n.shape[0], 2)) if out is None else out
    res[:, 0] = np.arctan2(-n[:, 1], n[:, 2])
    res[:, 1] = np.arctan2(n[:, 0], np.hypot(n[:, 1], n[:, 2]))
    return res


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

    def reset(self) -> None:
        """Zero both corrections."""
        self.correction.fill(0.0)

    def update(
        self,
        tilt: np.ndarray,
        offset: np.ndarray,
        clamp: np.ndarray,
        fz: np.ndarray,
        standing: np.ndarray,
    ) -> np.ndarray:
        """One period: the corrections (2, 2) [rad] to add to the soles' roll/pitch targets.

        Args:
            tilt: Real ``[θ_r, θ_p]`` of each sole relative to its plan (2, 2) [rad]
                (:func:`sole_tilt`).
            offset: The roll/pitch offsets the IK gets from the compliance (and the
                swing leveling), after their clamp (2, 2) [rad].
            clamp: The roll/pitch clamp of those offsets (2,) [rad].
            fz: Measured vertical force per foot (2,) [N].
            standing: Feet (2,) bool that stand (planned contact or an early touch).

        Returns:
            :attr:`correction` (updated in place). Non-finite inputs of a foot hold its
            corrections.
        """
        cfg = self.config
        c = self.correction
        if not cfg.enabled:
            return c
        step = cfg.rate * self.dt
        lim = cfg.limit
        (t0, t1), (t2, t3) = tilt.tolist()
        (o0, o1), (o2, o3) = offset.tolist()
        ang = ((t0, t1), (t2, t3))
        off = ((o0, o1), (o2, o3))
        th = (cfg.activation * float(clamp[0]), cfg.activation * float(clamp[1]))
        f = fz.tolist()
        for i in (0, 1):
            fi = f[i]
            if not math.isfinite(fi):
                continue
            loaded = bool(standing[i]) and fi >= cfg.min_force
            for a in (0, 1):
                ci = float(c[i, a])
                if not loaded:  # back to zero
                    c[i, a] = min(max(0.0, ci - step), ci + step)
                    continue
                o, al = off[i][a], ang[i][a]
                if not (abs(o) >= th[a] and math.isfinite(al)):
                    continue
                target = min(max(al - o, -lim), lim)
                if (target - ci) * o > 0.0:  # only where the compliance pushes
                    c[i, a] = min(max(target, ci - step), ci + step)
        return c
