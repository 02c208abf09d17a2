"""Task files: what to simulate, validated into typed dataclasses.

A task file (``tasks/*.yaml``) describes one scenario::

    description: Stand still on flat ground for 10 s.
    robot: bhr6p
    duration: 10.0                # [s]
    seed: 0
    initial: {base_offset: [0, 0, 0.05], joints: {l_elbow_pitch: -0.5}}
    terrain: {boxes: [{center: [0.3, 0.1], size: [0.2, 0.2], height: 0.025},
                      {under: l_sole, margin: {front: 0.05}, height: 0.02}]}
    sim: {dt: 0.004, substep: 0.001, servo: {bandwidth: 20}}
    sensors: {l_ft: {force: {noise_std: 5.0}}}
    actions: [{type: push, start: 2.0, duration: 0.1, force: [80, 0, 0]}]
    controller: {name: hold, config: {}}
    safety: {enabled: true, velocity_limit_scale: 1.0, on_exception: hold}
    metrics: {fall_tilt_deg: 45}

Every section is optional (the defaults are those of the dataclasses below). Joints are
named by their model names or by the joint roles of the robot description (``l_hip_pitch``),
postures by the names the robot description gives them (``initial.posture``), and boxes
and hoists may be placed relative to the robot (:mod:`wbcomp.runner.placement`).
:func:`load_task` reads a file or a shipped task name, applies ``--set dotted.key=value``
overrides, resolves the relative geometry and validates everything; a bad field raises a
one-line :class:`~wbcomp.exceptions.ConfigError` naming its dotted path.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any

import numpy as np
import yaml

from ..config import ConfigBase, NonNegative, Positive, Range
from ..exceptions import ConfigError, NameLookupError, ParameterError
from ..paths import tasks_dir
from ..sim.actions import HoistConfig, PushConfig
from ..sim.sensors import SensorsConfig
from ..sim.simulator import SimConfig
from ..sim.terrain import TerrainConfig
from .placement import resolve_relative
from .safety import SafetyConfig

__all__ = [
    "ControllerSpec",
    "InitialState",
    "LoadedTask",
    "LogConfig",
    "MetricsConfig",
    "TaskConfig",
    "apply_overrides",
    "available_tasks",
    "check_overrides",
    "initial_state",
    "load_task",
    "parse_override",
    "task_path",
]

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class InitialState(ConfigBase):
    """Initial state: ``robot.q_stand`` (or a posture of the robot) moved and modified.

    Attributes:
        posture: Name of a posture of the robot description (``robot.yaml``
            ``postures``): its base orientation and joint angles replace the standing
            ones, before everything below.
        base_offset: (3,) [m] added to the standing base position (``[0, 0, 0.05]``
            starts the soles 5 cm above the ground).
        base_rpy: (3,) [rad] roll, pitch, yaw of an extra base rotation, applied in the
            world frame about the base origin.
        joints: [rad] joint angles replacing the standing ones (joint names or joint
            roles of the robot description).
        clearance: [m] if set, the base height is then chosen so that the lowest contact
            point is this high above the ground (after all the above).
        base_linear_velocity: (3,) [m/s] world frame.
        base_angular_velocity: (3,) [rad/s] world frame.
        joint_velocities: [rad/s] per joint or joint role (others zero).
    """

    posture: str | None = None
    base_offset: Vec3 = (0.0, 0.0, 0.0)
    base_rpy: Vec3 = (0.0, 0.0, 0.0)
    joints: dict[str, float] = field(default_factory=dict)
    clearance: float | None = None
    base_linear_velocity: Vec3 = (0.0, 0.0, 0.0)
    base_angular_velocity: Vec3 = (0.0, 0.0, 0.0)
    joint_velocities: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class ControllerSpec(ConfigBase):
    """Which controller runs, and its configuration.

    Attributes:
        name: Registered controller name (see :mod:`wbcomp.runner.controller`).
        config: Its configuration, validated by the controller itself.
    """

    name: str = "hold"
    config: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class MetricsConfig(ConfigBase):
    """How the run is judged.

    Attributes:
        fall_tilt_deg: [deg] torso tilt from vertical beyond which the robot has fallen.
        fall_com_height_ratio: The robot has fallen when its CoM drops below this fraction
            of its initial height above the ground.
        support_bodies: Contact bodies allowed to carry the robot; a force above
            ``contact_threshold`` on any other body (knee, hand, chest) is a fall.
        contact_threshold: [N] force that counts as a contact for the rule above.
    """

    fall_tilt_deg: Annotated[float, Range(0.0, 180.0, lo_open=True)] = 45.0
    fall_com_height_ratio: Annotated[float, Range(0.0, 1.0)] = 0.5
    support_bodies: tuple[str, ...] = ("l_sole", "r_sole")
    contact_threshold: Annotated[float, NonNegative] = 20.0


@dataclass(frozen=True)
class LogConfig(ConfigBase):
    """What goes into ``log.npz``.

    Attributes:
        contact_points: Also log every contact point's position and force (large).
    """

    contact_points: bool = False


@dataclass(frozen=True)
class TaskConfig(ConfigBase):
    """A complete scenario (see the module docstring for the file layout).

    Attributes:
        description: One line shown by ``wbcomp list``.
        robot: Robot name or folder for :func:`wbcomp.load_robot`.
        duration: [s] simulated time.
        seed: Seed of every random stream (sensor noise, controller rng).
        initial: Initial state.
        terrain: Ground and obstacles (the controller is not told).
        sim: Simulator settings.
        sensors: Sensor faults.
        actions: Pushes and hoists.
        controller: Controller name and configuration.
        safety: Safety layer between the controller and the robot
            (:mod:`wbcomp.runner.safety`).
        metrics: Fall criteria.
        log: Log contents.
    """

    description: str = ""
    robot: str = "bhr6p"
    duration: Annotated[float, Positive] = 10.0
    seed: Annotated[int, NonNegative] = 0
    initial: InitialState = field(default_factory=InitialState)
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    actions: tuple[PushConfig | HoistConfig, ...] = ()
    controller: ControllerSpec = field(default_factory=ControllerSpec)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    metrics: MetricsConfig = field(default_factory=MetricsConfig)
    log: LogConfig = field(default_factory=LogConfig)

    def _validate(self, path: str) -> None:
        names = [a.name for a in self.actions]
        for i, name in enumerate(names):
            if name in names[:i]:
                raise ConfigError(f"actions.{i}.name", f"duplicate action name {name!r}")

    @property
    def n_steps(self) -> int:
        """Number of control periods simulated."""
        return max(1, round(self.duration / self.sim.dt))


@dataclass(frozen=True)
class LoadedTask:
    """A validated task and where it came from.

    Attributes:
        config: The task.
        name: Task name (file stem, or ``"task"`` for an in-memory dict).
        source: File it was read from (``None`` for a dict).
    """

    config: TaskConfig
    name: str
    source: Path | None


def available_tasks() -> dict[str, str]:
    """Shipped task names -> their one-line description."""
    out = {}
    folder = tasks_dir()
    for path in sorted(folder.glob("*.yaml")):
        try:
            data = yaml.safe_load(path.read_text()) or {}
            text = str(data.get("description", "")) if isinstance(data, dict) else ""
        except (OSError, yaml.YAMLError):
            text = "(unreadable)"
        out[path.stem] = text.strip().splitlines()[0] if text.strip() else ""
    return out


def task_path(task: str | Path) -> Path:
    """File of ``task``: an existing path, or the name of a shipped task.

    Raises:
        NameLookupError: A bare name that is not a shipped task.
        ConfigError: A path (with a ``/`` or a ``.yaml`` suffix) to no file.
    """
    path = Path(task)
    if path.is_file():
        return path
    if isinstance(task, str) and "/" not in task and not task.endswith((".yaml", ".yml")):
        shipped = tasks_dir() / f"{task}.yaml"
        if shipped.is_file():
            return shipped
        raise NameLookupError("task", str(task), list(available_tasks()))
    raise ConfigError("<file>", "no such task file", str(path))


def parse_override(text: str) -> tuple[str, Any]:
    """Split ``"dotted.key=value"``; the value is parsed as YAML (``0.5``, ``[1, 2]``, ``true``).

    Raises:
        ConfigError: No ``=`` or an empty key, or a value that is not valid YAML.
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key or any(not part for part in key.split(".")):
        raise ConfigError("--set", f"expected dotted.key=value, got {text!r}")
    try:
        value = yaml.safe_load(raw) if raw.strip() else ""
    except yaml.YAMLError as exc:
        detail = str(exc).splitlines()[0]
        raise ConfigError(key, f"--set value {raw!r} is not valid YAML ({detail})") from None
    return key, value


def check_overrides(overrides: Any) -> None:
    """Check that ``overrides`` is a list of ``"key=value"`` strings or a mapping.

    Raises:
        ParameterError: A single string (a common slip: ``"duration=2"`` instead of
            ``["duration=2"]``), or items that are not strings.
    """
    if isinstance(overrides, Mapping):
        for key in overrides:
            if not isinstance(key, str):
                raise ParameterError("overrides", overrides, "mapping keys must be strings")
        return
    if isinstance(overrides, str | bytes) or not isinstance(overrides, Sequence):
        raise ParameterError(
            "overrides", overrides, "must be a list of 'dotted.key=value' strings or a mapping"
        )
    for item in overrides:
        if not isinstance(item, str):
            raise ParameterError(
                "overrides",
                overrides,
                f"every item must be a 'dotted.key=value' string, got {item!r}",
            )


def apply_overrides(
    data: dict[str, Any], overrides: Sequence[str] | Mapping[str, Any]
) -> dict[str, Any]:
    """Return a copy of ``data`` with each ``dotted.key=value`` set.

    Integer path segments index lists (``actions.0.force=[0, 0, 50]``); missing mapping
    levels are created (the validation then rejects unknown keys).

    Raises:
        ParameterError: ``overrides`` is not a list of strings or a mapping.
        ConfigError: Malformed override, or a path through a value that is not a
            mapping or list, or a list index out of range.
    """
    check_overrides(overrides)
    out: dict[str, Any] = _deep_copy(data)
    items = overrides.items() if isinstance(overrides, Mapping) else map(parse_override, overrides)
    for key, value in items:
        parts = key.split(".")
        node: Any = out
        for depth, part in enumerate(parts[:-1]):
            where = ".".join(parts[: depth + 1])
            node = _child(node, part, where, create=True)
        last = parts[-1]
        if isinstance(node, list):
            node[_index(node, last, key)] = value
        elif isinstance(node, dict):
            node[last] = value
        else:
            parent = ".".join(parts[:-1])
            raise ConfigError(parent, _not_a_mapping(node, parent, last))
    return out


def _deep_copy(x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _deep_copy(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_deep_copy(v) for v in x]
    return x


def _index(node: list[Any], part: str, where: str) -> int:
    try:
        i = int(part)
    except ValueError:
        raise ConfigError(where, f"expected a list index, got {part!r}") from None
    if not -len(node) <= i < len(node):
        raise ConfigError(where, f"list index {i} out of range (length {len(node)})")
    return i


def _child(node: Any, part: str, where: str, create: bool) -> Any:
    if isinstance(node, dict):
        if part not in node or node[part] is None:
            if not create:
                raise ConfigError(where, "no such field")
            node[part] = {}
        return node[part]
    if isinstance(node, list):
        return node[_index(node, part, where)]
    parent = where.rpartition(".")[0]
    raise ConfigError(parent or where, _not_a_mapping(node, parent, part))


def _not_a_mapping(node: Any, parent: str, part: str) -> str:
    text = yaml.safe_dump(node, default_flow_style=True).splitlines()[0]
    return (
        f"is {text} ({type(node).__name__}), not a mapping, so {part!r} cannot be set "
        f"inside it; set the whole field instead: --set '{parent}={{{part}: ...}}'"
    )


def load_task(
    task: str | Path | Mapping[str, Any] | TaskConfig,
    overrides: Sequence[str] | Mapping[str, Any] = (),
    seed: int | None = None,
    robot: Any = None,
) -> LoadedTask:
    """Read, override, resolve and validate a task.

    Geometry given relative to the robot (a box under a sole, a hoist over the CoM,
    hoist gains per kilogram: :mod:`wbcomp.runner.placement`) is resolved into absolute
    numbers against ``robot``, or the task's ``robot`` loaded for it.

    Args:
        task: A task file, a shipped task name, a mapping, or a :class:`TaskConfig`.
        overrides: ``"dotted.key=value"`` strings (or a mapping of dotted keys to values).
        seed: If given, replaces the task's seed.
        robot: The loaded robot the task will run on (default: the task's ``robot``).

    Raises:
        ParameterError: ``task``, ``overrides`` or ``seed`` of the wrong kind.
        NameLookupError: Unknown task name.
        ConfigError: Unreadable file, invalid YAML, or an invalid field.
    """
    source: Path | None = None
    name = "task"
    if not isinstance(task, str | Path | Mapping | TaskConfig):
        raise ParameterError(
            "task",
            task,
            "must be a task file, a shipped task name, a mapping or a TaskConfig",
        )
    check_overrides(overrides)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise ParameterError("seed", seed, "must be an integer >= 0 (or None)")
    if isinstance(task, TaskConfig):
        data: Any = task.to_dict()
    elif isinstance(task, Mapping):
        data = dict(task)
    else:
        source = task_path(task)
        name = source.stem
        try:
            data = yaml.safe_load(source.read_text())
        except OSError as exc:
            raise ConfigError("<file>", f"cannot read: {exc}", str(source)) from None
        except yaml.YAMLError as exc:
            detail = " ".join(str(exc).split())
            raise ConfigError("<file>", f"invalid YAML: {detail}", str(source)) from None
        if data is None:
            data = {}
    if not isinstance(data, dict):
        raise ConfigError(
            "<root>", "a task file must be a mapping", str(source) if source else None
        )
    if overrides:
        data = apply_overrides(data, overrides)
    if seed is not None:
        data["seed"] = seed
    try:
        data = resolve_relative(data, robot, str(source) if source else None)
        config = TaskConfig.from_dict(data, source=str(source) if source else None)
    except ConfigError as exc:
        key = _override_behind(exc.path, overrides)
        if key is None:
            raise
        raise ConfigError(exc.path, exc.rule, "--set") from None
    if not math.isfinite(config.duration / config.sim.dt) or config.n_steps > 10**8:
        raise ConfigError("duration", "too many control periods")
    return LoadedTask(config=config, name=name, source=source)


def _override_behind(path: str, overrides: Sequence[str] | Mapping[str, Any]) -> str | None:
    """The override key that set field ``path`` (or a level above it), if any."""
    keys = (
        overrides.keys()
        if isinstance(overrides, Mapping)
        else (parse_override(text)[0] for text in overrides)
    )
    for key in keys:
        if path == key or path.startswith(f"{key}.") or key.startswith(f"{path}."):
            return str(key)
    return None


def _rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return np.asarray(rz @ ry @ rx, dtype=float)


def initial_state(
    robot: Any, initial: InitialState, ground_height: float = 0.0
) -> tuple[np.ndarray, np.ndarray]:
    """Initial configuration and velocity of a task.

    Returns:
        ``(q (nq,), v (nv,))``.

    Raises:
        ConfigError: Unknown posture or joint names, joint angles outside the joint range
            or joint velocities beyond the velocity limit.
    """
    import pinocchio as pin

    q = np.array(robot.q_stand, dtype=float)
    base_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    joints = dict(initial.joints)
    if initial.posture is not None:
        try:
            posture = robot.posture(initial.posture)
        except NameLookupError as exc:
            raise ConfigError("initial.posture", str(exc)) from None
        base_rpy = posture.base_rpy
        joints = {**posture.joints, **joints}

    def joint(name: str, section: str) -> int:
        try:
            return int(robot.joint_index(name))
        except NameLookupError as exc:
            raise ConfigError(f"initial.{section}.{name}", str(exc)) from None

    for name, value in joints.items():
        j = joint(name, "joints")
        lo, hi = float(robot.q_min[j]), float(robot.q_max[j])
        if not lo <= value <= hi:
            raise ConfigError(
                f"initial.joints.{name}",
                f"{value:g} rad is outside the joint range [{lo:g}, {hi:g}] rad",
            )
        q[7 + j] = value
    rot0 = pin.Quaternion(q[3:7]).toRotationMatrix()
    rot = _rpy_matrix(initial.base_rpy) @ _rpy_matrix(base_rpy) @ rot0
    quat = pin.Quaternion(rot)
    quat.normalize()
    q[3:7] = quat.coeffs()
    q[:3] += np.asarray(initial.base_offset, dtype=float)
    if initial.clearance is not None:
        q[2] += ground_height + initial.clearance - _lowest_contact(robot, q)
    v = np.zeros(robot.nv)
    v[:3] = rot.T @ np.asarray(initial.base_linear_velocity, dtype=float)
    v[3:6] = rot.T @ np.asarray(initial.base_angular_velocity, dtype=float)
    for name, value in initial.joint_velocities.items():
        j = joint(name, "joint_velocities")
        vmax = float(robot.v_max[j])
        if abs(value) > vmax:
            raise ConfigError(
                f"initial.joint_velocities.{name}",
                f"{value:g} rad/s is beyond the joint's velocity limit ±{vmax:g} rad/s",
            )
        v[6 + j] = value
    return q, v


def _lowest_contact(robot: Any, q: np.ndarray) -> float:
    """World height of the lowest contact point of ``robot`` at ``q`` [m]."""
    import pinocchio as pin

    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    lowest = np.inf
    for body in robot.contact_bodies:
        oMf = data.oMf[model.getFrameId(body.frame)]
        pts = np.asarray(body.points) @ oMf.rotation.T + oMf.translation
        lowest = min(lowest, float(pts[:, 2].min()))
    return lowest
