"""Task geometry relative to the robot, resolved into absolute numbers at task load.

A task file may place what depends on the robot relative to it, so that one file serves
every robot wbcomp loads. :func:`resolve_relative` rewrites the raw task mapping before
its validation, against the robot in its standing configuration ``robot.q_stand``:

* a terrain box ``{under: l_sole, margin: {front, back, inside, outside}, height}``
  covers the sole rectangle of that foot (``robot.sole``) grown by the margins [m]
  ("inside" is towards the other foot), and becomes ``{center, size, height}``;
* a hoist with ``over_com: true`` has its hook straight above the robot's CoM, at
  ``offset[2]`` [m] above the origin of its frame: ``offset`` becomes the hook in the
  frame's axes;
* a hoist gain ``<gain>_per_kg`` (``stiffness_per_kg`` [N/m/kg], ``damping_per_kg``
  [N·s/m/kg], and the same for ``lateral_*`` and ``angular_*`` gains, the latter in
  [N·m/rad/kg], [N·m·s/rad/kg]) becomes ``<gain>`` = value × ``robot.mass``: the rope's
  static stretch (g / stiffness_per_kg) and damping ratio are then the same for every
  robot; ``null`` drops the key (so that ``--set`` can give the absolute gain instead).

The resolved task (``task.yaml`` of a run) holds only the absolute numbers. A mapping
without these keys is returned unchanged and no robot is loaded.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Annotated, Any, Literal

import numpy as np

from ..config import ConfigBase, Positive
from ..exceptions import ConfigError, NameLookupError

__all__ = ["HOIST_GAINS", "SoleBoxConfig", "SoleMargin", "resolve_relative", "sole_box"]

#: Hoist gains that may be given per kilogram of robot mass (``<gain>_per_kg``).
HOIST_GAINS: tuple[str, ...] = (
    "stiffness",
    "damping",
    "lateral_stiffness",
    "lateral_damping",
    "angular_stiffness",
    "angular_damping",
)


@dataclass(frozen=True)
class SoleMargin(ConfigBase):
    """How far a box reaches beyond each edge of a sole rectangle [m] (negative: short).

    Attributes:
        front: [m] beyond the front edge (+x).
        back: [m] beyond the back edge.
        inside: [m] beyond the edge towards the other foot.
        outside: [m] beyond the edge away from the other foot.
    """

    front: float = 0.0
    back: float = 0.0
    inside: float = 0.0
    outside: float = 0.0


@dataclass(frozen=True)
class SoleBoxConfig(ConfigBase):
    """A terrain box under one sole of the standing robot.

    Attributes:
        under: Sole frame role the box lies under.
        margin: Reach of the box beyond the sole's edges.
        height: [m] of the top face above the ground.
    """

    under: Literal["l_sole", "r_sole"] = "l_sole"
    margin: SoleMargin = field(default_factory=SoleMargin)
    height: Annotated[float, Positive] = 0.025


def sole_box(robot: Any, box: SoleBoxConfig, path: str = "box") -> dict[str, Any]:
    """The absolute box ``{center, size, height}`` of ``box`` for ``robot``.

    The sole rectangle is taken at ``robot.q_stand`` with the sole frame's axes aligned
    with the world's (the standing soles are flat and face forward).

    Raises:
        ConfigError: The margins leave the box no positive length or width.
    """
    side = "left" if box.under == "l_sole" else "right"
    frame = robot.frames.sole(side)
    p = robot.frame_position(robot.q_stand, frame)
    x0, x1, y0, y1 = robot.sole.bounds(side)
    m = box.margin
    y_low, y_high = (m.inside, m.outside) if side == "left" else (m.outside, m.inside)
    lo = np.array([p[0] + x0 - m.back, p[1] + y0 - y_low])
    hi = np.array([p[0] + x1 + m.front, p[1] + y1 + y_high])
    size = hi - lo
    if (size <= 0.0).any():
        raise ConfigError(f"{path}.margin", f"leaves a box of size {size.tolist()} m (must be > 0)")
    center = 0.5 * (lo + hi)
    return {
        "center": [float(center[0]), float(center[1])],
        "size": [float(size[0]), float(size[1])],
        "height": box.height,
    }


def _hoist(robot: Any, item: Mapping[str, Any], path: str) -> dict[str, Any]:
    """A hoist action with ``over_com`` and ``<gain>_per_kg`` keys made absolute."""
    out = dict(item)
    for gain in HOIST_GAINS:
        key = f"{gain}_per_kg"
        if key not in out:
            continue
        value = out.pop(key)
        if value is None:  # "--set actions.0.stiffness_per_kg=null" drops it
            continue
        if gain in out:
            raise ConfigError(f"{path}.{key}", f"give {gain} or {key}, not both (null drops {key})")
        # the sign rule of the gain itself (HoistConfig): stiffness > 0, the others >= 0
        rule = "> 0" if gain == "stiffness" else ">= 0"
        number = isinstance(value, int | float) and not isinstance(value, bool)
        if not number or not (value > 0 if gain == "stiffness" else value >= 0):
            raise ConfigError(f"{path}.{key}", f"expected a finite number {rule}, got {value!r}")
        out[gain] = float(value) * float(robot.mass)
    over = out.pop("over_com", False)
    if not isinstance(over, bool):
        raise ConfigError(f"{path}.over_com", f"must be true or false, got {over!r}")
    if over:
        out["offset"] = _hook_over_com(robot, out, path)
    return out


def _hook_over_com(robot: Any, item: Mapping[str, Any], path: str) -> list[float]:
    """Hook offset, in the hoist frame, straight above the CoM of ``robot.q_stand``."""
    from ..sim.simulator import resolve_frame

    offset = item.get("offset", [0.0, 0.0, 0.0])
    ok = isinstance(offset, list | tuple) and len(offset) == 3
    if not ok or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in offset):
        raise ConfigError(f"{path}.offset", f"must be a list of 3 numbers, got {offset!r}")
    try:
        frame = resolve_frame(robot, str(item.get("frame", "torso")))
    except NameLookupError as exc:
        raise ConfigError(f"{path}.frame", str(exc)) from None
    T_world_frame = robot.frame_placement(robot.q_stand, frame)
    com = robot.com(robot.q_stand)
    p = T_world_frame.translation
    hook = np.array([com[0], com[1], p[2] + float(offset[2])])
    local = T_world_frame.rotation.T @ (hook - p)
    return [float(v) for v in local]


def _needs_robot(data: Mapping[str, Any]) -> bool:
    terrain = data.get("terrain")
    boxes = terrain.get("boxes") if isinstance(terrain, Mapping) else None
    if isinstance(boxes, list) and any(isinstance(b, Mapping) and "under" in b for b in boxes):
        return True
    actions = data.get("actions")
    keys = {"over_com", *(f"{g}_per_kg" for g in HOIST_GAINS)}
    return isinstance(actions, list) and any(
        isinstance(a, Mapping) and keys & set(a) for a in actions
    )


def resolve_relative(
    data: Mapping[str, Any], robot: Any = None, source: str | None = None
) -> dict[str, Any]:
    """A copy of the raw task mapping ``data`` with its robot-relative keys made absolute.

    Args:
        data: The task mapping (after ``--set`` overrides), not yet validated.
        robot: The robot to resolve against; ``None`` loads ``data["robot"]`` (only
            if some key needs it).
        source: File the task came from, for messages.

    Raises:
        ConfigError: A relative key is invalid (naming its dotted path).
    """
    out = dict(data)
    if not _needs_robot(data):
        return out
    if robot is None:
        from ..robot import load_robot

        robot = load_robot(str(data.get("robot", "bhr6p")))
    try:
        terrain = dict(out["terrain"]) if isinstance(out.get("terrain"), Mapping) else None
        if terrain is not None and isinstance(terrain.get("boxes"), list):
            terrain["boxes"] = [_box(robot, b, f"terrain.boxes.{i}", source)
                                for i, b in enumerate(terrain["boxes"])]  # fmt: skip
            out["terrain"] = terrain
        if isinstance(out.get("actions"), list):
            out["actions"] = [
                _hoist(robot, a, f"actions.{i}")
                if isinstance(a, Mapping) and a.get("type") == "hoist"
                else a
                for i, a in enumerate(out["actions"])
            ]
    except ConfigError as exc:
        if exc.source is None and source is not None:
            raise ConfigError(exc.path, exc.rule, source) from None
        raise
    return out


def _box(robot: Any, item: Any, path: str, source: str | None) -> Any:
    if not isinstance(item, Mapping) or "under" not in item:
        return item
    for key in ("center", "size"):
        if key in item:
            raise ConfigError(f"{path}.{key}", "give either 'under' or 'center'/'size', not both")
    box = SoleBoxConfig.from_dict(dict(item), path=path, source=source)
    return sole_box(robot, box, path)
