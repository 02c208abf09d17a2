"""The run log: one row per control tick, saved as a deterministic ``log.npz``.

Row ``k`` holds, at time ``t[k] = k·dt``: the observation the controller received, the
ground truth at that instant, and the command the controller answered with (applied
during ``[t[k], t[k+1]]``). Keys:

``t``; ``cmd/q``; ``obs/q_joints``, ``obs/v_joints``, ``obs/ft/<l_ft|r_ft>/<force|torque>``,
``obs/imu/<orientation|angular_velocity|linear_acceleration>``; ``gt/q``, ``gt/v``,
``gt/base_linear_velocity``, ``gt/base_angular_velocity`` (world), ``gt/com``,
``gt/com_velocity``, ``gt/momentum``, ``gt/torso_orientation``, ``gt/penetration``,
``gt/joint_torques``, ``gt/contact/<body>/<force|cop>``, ``gt/frames/<role>``,
``gt/action/<name>/force``; ``ctrl/<key>`` for every key of ``Command.info`` (NaN on
ticks where a key was missing); ``safety/q_raw``, ``safety/events``, ``safety/safe_mode``
(see :mod:`wbcomp.runner.safety`); and ``meta/joint_names``, ``meta/body_names``,
``meta/dt``. With ``log.contact_points``: ``gt/points/position``, ``gt/points/force``
(n_ticks, n_points, 3).

:func:`save_npz` writes the archive with fixed timestamps and key order, so the same run
gives a bit-identical file; :func:`numpy.load` reads it (no pickles).
"""

from __future__ import annotations

import io
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..exceptions import ControlError
from ..interfaces import GroundTruth, Observation

__all__ = ["RunLog", "save_npz"]


class RunLog:
    """Preallocated per-tick arrays filled during a run.

    Args:
        n_ticks: Number of rows.
        meta: Constant entries (``meta/...``) stored as given.
    """

    def __init__(self, n_ticks: int, meta: Mapping[str, Any] | None = None) -> None:
        self.n = int(n_ticks)
        self.arrays: dict[str, np.ndarray] = {}
        self.meta = {k: np.asarray(v) for k, v in (meta or {}).items()}
        self._k = 0
        self._slots: list[np.ndarray] | None = None
        # Command.info key -> its ``ctrl/<key>`` array (saves a format and a lookup per key).
        self._ctrl: dict[str, np.ndarray] = {}

    def _slot(self, key: str, value: Any) -> np.ndarray:
        arr = np.asarray(value, dtype=float)
        out = np.full((self.n, *arr.shape), np.nan)
        self.arrays[key] = out
        return out

    def put(self, k: int, key: str, value: Any) -> None:
        """Store ``value`` (a float or fixed-shape array) at row ``k`` of ``key``."""
        arr = self.arrays.get(key)
        if arr is None:
            arr = self._slot(key, value)
        arr[k] = value

    def record(
        self,
        k: int,
        obs: Observation,
        gt: GroundTruth,
        q_cmd: np.ndarray,
        info: Mapping[str, Any],
        points: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """Store one tick."""
        values = self._values(obs, gt, q_cmd)
        slots = self._slots
        if slots is None:
            keys = self._keys(obs, gt)
            slots = self._slots = [
                self._slot(key, value) for key, value in zip(keys, values, strict=True)
            ]
        for arr, value in zip(slots, values, strict=True):
            arr[k] = value
        if points is not None:
            self.put(k, "gt/points/position", points[0])
            self.put(k, "gt/points/force", points[1])
        ctrl = self._ctrl
        for key, value in info.items():
            try:
                slot = ctrl.get(key)
                if slot is None:
                    name = f"ctrl/{key}"
                    slot = self.arrays.get(name)
                    if slot is None:
                        slot = self._slot(name, value)
                    ctrl[key] = slot
                slot[k] = value
            except (TypeError, ValueError) as exc:
                raise ControlError(
                    f"Command.info[{key!r}] at t={obs.t:.4f} s cannot be logged "
                    f"(needs a float or an array of fixed shape): {exc}"
                ) from None
        self._k = max(self._k, k + 1)

    @staticmethod
    def _keys(obs: Observation, gt: GroundTruth) -> list[str]:
        keys = ["t", "cmd/q", "obs/q_joints", "obs/v_joints"]
        for name in obs.ft:
            keys += [f"obs/ft/{name}/force", f"obs/ft/{name}/torque"]
        keys += [
            "obs/imu/orientation",
            "obs/imu/angular_velocity",
            "obs/imu/linear_acceleration",
            "gt/q",
            "gt/v",
            "gt/base_linear_velocity",
            "gt/base_angular_velocity",
            "gt/com",
            "gt/com_velocity",
            "gt/momentum",
            "gt/torso_orientation",
            "gt/penetration",
            "gt/joint_torques",
        ]
        for body in gt.contact_forces:
            keys += [f"gt/contact/{body}/force", f"gt/contact/{body}/cop"]
        keys += [f"gt/frames/{role}" for role in gt.frames]
        keys += [f"gt/action/{name}/force" for name in gt.action_forces]
        return keys

    @staticmethod
    def _values(obs: Observation, gt: GroundTruth, q_cmd: np.ndarray) -> list[Any]:
        values: list[Any] = [obs.t, q_cmd, obs.q_joints, obs.v_joints]
        for w in obs.ft.values():
            values += [w.force, w.torque]
        imu = obs.imu
        values += [
            imu.orientation,
            imu.angular_velocity,
            imu.linear_acceleration,
            gt.q,
            gt.v,
            gt.base_linear_velocity,
            gt.base_angular_velocity,
            gt.com,
            gt.com_velocity,
            gt.momentum,
            gt.torso_orientation,
            gt.penetration,
            gt.joint_torques,
        ]
        cops = gt.contact_cops
        for body, force in gt.contact_forces.items():
            values += [force, cops[body]]
        values += list(gt.frames.values())
        values += list(gt.action_forces.values())
        return values

    def as_dict(self) -> dict[str, np.ndarray]:
        """All arrays (rows filled so far) and the meta entries."""
        out = {key: arr[: self._k] for key, arr in self.arrays.items()}
        out.update({f"meta/{k}": v for k, v in self.meta.items()})
        return out


def save_npz(path: str | Path, arrays: Mapping[str, np.ndarray]) -> None:
    """Write ``arrays`` to an ``.npz`` archive, byte-for-byte reproducibly.

    Keys are sorted and every member gets the same fixed timestamp (``np.savez`` stamps
    the current time, so two identical runs would differ).
    """
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for key in sorted(arrays):
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.asarray(arrays[key]), allow_pickle=False)
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, buf.getvalue())
