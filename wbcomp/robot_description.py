"""Robot metadata: frame and joint roles, arm joints, sole geometry, contact pads, postures.

A robot description is a folder ``robots/<name>/`` holding ``robot.urdf`` and
``robot.yaml``. The YAML file maps the roles the controllers use (``l_sole``, ``imu``,
``l_hand``...) to frames of the URDF and the joint roles task files and controller
configurations may name (``l_hip_pitch``, ``waist_yaw``...) to its joints, names the three
compliant arm joints of each side (paper Fig. 5), gives the sole rectangle and the contact
pads of the simulator, the recipe of the standing configuration and named postures in
the robot's own joint angles (``kneel_on_hands``). A description may instead point at a URDF of
``example-robot-data`` (Talos); that URDF is then copied to a cache folder with its
``package://`` mesh paths made absolute and the extra frames of the YAML added as fixed
links, so that both Pinocchio and PlaCo (which takes a folder holding ``robot.urdf``)
can load it.

This module only parses and validates; :mod:`wbcomp.robot` builds the kinematics.
The URDF itself is checked by :func:`check_urdf` before Pinocchio reads it (Pinocchio
silently drops an unreadable ``<inertial>`` and accepts negative masses, inertias that
are not positive definite and zero velocity or effort limits).
"""

from __future__ import annotations

import hashlib
import os
import re
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any
from xml.etree import ElementTree
from xml.sax.saxutils import quoteattr

import numpy as np
import yaml

from .exceptions import ConfigError, NameLookupError, RobotDescriptionError

#: Valid arm sides.
SIDES: tuple[str, str] = ("left", "right")

#: Joint roles a robot description may map to its joints (``joint_roles``). Pitch turns
#: about the lateral axis, roll about the forward axis, yaw about the vertical axis, in
#: the standing posture; ``l_``/``r_`` is the robot's left/right.
JOINT_ROLES: tuple[str, ...] = (
    *(
        f"{s}_{j}"
        for s in ("l", "r")
        for j in ("hip_yaw", "hip_roll", "hip_pitch", "knee_pitch", "ankle_pitch", "ankle_roll")
    ),
    "waist_yaw",
    "waist_roll",
    "waist_pitch",
    *(f"{s}_{j}" for s in ("l", "r") for j in ("shoulder_pitch", "shoulder_roll", "elbow_pitch")),
)


def check_side(side: str) -> str:
    """Return ``side`` if it is "left" or "right", else raise NameLookupError."""
    if side not in SIDES:
        raise NameLookupError("side", side, SIDES)
    return side


@dataclass(frozen=True)
class RobotFrames:
    """Model frame name of every frame role used by the controllers.

    Attributes:
        l_sole: Left sole centre at ground level, z up when standing.
        r_sole: Right sole centre at ground level.
        l_ft: Left 6-axis force/torque sensor (between ankle and foot).
        r_ft: Right force/torque sensor.
        imu: IMU at the torso centre.
        torso: Frame whose orientation is the torso orientation task.
        l_hand: Left hand contact point.
        r_hand: Right hand contact point.
        l_knee: Left knee contact point (front of the knee).
        r_knee: Right knee contact point.
        chest: Chest contact point (front of the chest).
        pelvis: Floating-base body (waist) frame.
    """

    l_sole: str
    r_sole: str
    l_ft: str
    r_ft: str
    imu: str
    torso: str
    l_hand: str
    r_hand: str
    l_knee: str
    r_knee: str
    chest: str
    pelvis: str

    @classmethod
    def roles(cls) -> tuple[str, ...]:
        """Names of all roles, in declaration order."""
        return tuple(f.name for f in fields(cls))

    def as_dict(self) -> dict[str, str]:
        """Role -> frame name."""
        return {role: getattr(self, role) for role in self.roles()}

    def sole(self, side: str) -> str:
        """Sole frame of ``side`` ("left"/"right")."""
        return self.l_sole if check_side(side) == "left" else self.r_sole

    def ft(self, side: str) -> str:
        """F/T sensor frame of ``side``."""
        return self.l_ft if check_side(side) == "left" else self.r_ft

    def hand(self, side: str) -> str:
        """Hand contact frame of ``side``."""
        return self.l_hand if check_side(side) == "left" else self.r_hand

    def knee(self, side: str) -> str:
        """Knee contact frame of ``side``."""
        return self.l_knee if check_side(side) == "left" else self.r_knee


@dataclass(frozen=True)
class SoleGeometry:
    """Sole rectangle, as distances of its edges from the sole frame origin.

    The sole frame has x forward and z up; "inside" is towards the other foot (-y for
    the left foot, +y for the right foot). For BHR-6P the sole frame sits at the centre
    of the 0.27 x 0.16 m rectangle, so front = back = 0.135 m and inside = outside =
    0.08 m; the published offsets from the ankle axis (front 0.155, back 0.115, inside
    0.06, outside 0.10 m) place the ankle axis 0.02 m behind and 0.02 m inside of it.

    Attributes:
        front: Forward extent [m].
        back: Backward extent [m].
        inside: Extent towards the other foot [m].
        outside: Extent away from the other foot [m].
    """

    front: float
    back: float
    inside: float
    outside: float

    @property
    def length(self) -> float:
        """Sole length along x [m]."""
        return self.front + self.back

    @property
    def width(self) -> float:
        """Sole width along y [m]."""
        return self.inside + self.outside

    def bounds(self, side: str) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the rectangle in the sole frame of ``side`` [m]."""
        if check_side(side) == "left":
            return -self.back, self.front, -self.inside, self.outside
        return -self.back, self.front, -self.outside, self.inside

    def corners(self, side: str) -> np.ndarray:
        """The 4 corners (4, 3) in the sole frame [m], counter-clockwise from front-right."""
        x0, x1, y0, y1 = self.bounds(side)
        return np.array([[x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0], [x0, y0, 0.0]])

    def grid(self, side: str, nx: int, ny: int) -> np.ndarray:
        """A regular (nx * ny, 3) grid of points over the sole, corners included [m]."""
        if nx < 2 or ny < 2:
            raise ValueError(f"sole grid needs nx, ny >= 2 (got {nx}, {ny})")
        x0, x1, y0, y1 = self.bounds(side)
        gx, gy = np.meshgrid(np.linspace(x0, x1, nx), np.linspace(y0, y1, ny), indexing="ij")
        return np.column_stack([gx.ravel(), gy.ravel(), np.zeros(nx * ny)])


@dataclass(frozen=True, eq=False)
class ContactBody:
    """A set of contact points rigidly attached to one frame, for the penalty simulator.

    Attributes:
        name: Contact body name ("l_sole", "l_knee", "chest"...).
        frame: Model frame the points are expressed in.
        points: (n, 3) point positions in ``frame`` [m] (read-only).
        stiffness: Normal stiffness of EACH point [N/m].
        damping: Normal damping of EACH point [N·s/m].
    """

    name: str
    frame: str
    points: np.ndarray
    stiffness: float
    damping: float

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=float).reshape(-1, 3)
        pts.setflags(write=False)
        object.__setattr__(self, "points", pts)

    @property
    def total_stiffness(self) -> float:
        """Stiffness of all points together [N/m]."""
        return self.stiffness * len(self.points)


@dataclass(frozen=True)
class StandRecipe:
    """How to build the standing configuration ``q_stand``.

    The joints listed in ``joints`` take the given angles (others 0); the base is
    upright (identity orientation). Then the base position and one common offset added
    to the ``hip_pitch`` joints and one added to the ``ankle_pitch`` joints are solved so
    that the sole frames are flat on z = 0, centred on x = y = 0, with the CoM over the
    midpoint of the soles.

    Attributes:
        joints: Joint name -> angle [rad].
        hip_pitch: Joints moved together to put the CoM over the feet.
        ankle_pitch: Joints moved together to put the soles flat.
    """

    joints: Mapping[str, float]
    hip_pitch: tuple[str, ...]
    ankle_pitch: tuple[str, ...]


@dataclass(frozen=True)
class Posture:
    """A named whole-body posture in the robot's own joint angles.

    Attributes:
        base_rpy: (3,) [rad] roll, pitch, yaw of the base (world frame), applied to the
            upright standing base.
        joints: Joint name or joint role -> angle [rad] replacing the standing angle.
    """

    base_rpy: tuple[float, float, float]
    joints: Mapping[str, float]


@dataclass(frozen=True)
class ExtraFrame:
    """A fixed frame added to a third-party URDF (as a massless fixed link).

    Attributes:
        name: New link/frame name.
        parent: Existing link it is attached to.
        xyz: Translation in the parent link frame [m].
        rpy: Roll, pitch, yaw in the parent link frame [rad].
    """

    name: str
    parent: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]


@dataclass(frozen=True)
class RobotDescription:
    """Everything ``robot.yaml`` says about a robot, validated.

    Attributes:
        name: Robot name.
        yaml_path: The robot.yaml file (None for a bare URDF).
        urdf_path: URDF that Pinocchio and PlaCo load.
        description_dir: Folder holding ``robot.urdf`` (what ``placo.RobotWrapper`` takes).
        frames: Frame roles.
        arm_joints: "left"/"right" -> (shoulder pitch, shoulder roll, elbow pitch).
        sole: Sole rectangle in the sole frames.
        contact_bodies: Contact pads of the simulator.
        stand: Recipe of ``q_stand``.
        mesh_dirs: Folders holding meshes referenced by the URDF (package dirs).
        joint_roles: Joint role (:data:`JOINT_ROLES`) -> joint name of the URDF.
        postures: Posture name -> :class:`Posture`.
    """

    name: str
    yaml_path: Path | None
    urdf_path: Path
    description_dir: Path
    frames: RobotFrames
    arm_joints: Mapping[str, tuple[str, str, str]]
    sole: SoleGeometry
    contact_bodies: tuple[ContactBody, ...]
    stand: StandRecipe
    mesh_dirs: tuple[Path, ...] = ()
    joint_roles: Mapping[str, str] = field(default_factory=dict)
    postures: Mapping[str, Posture] = field(default_factory=dict)


# ----------------------------------------------------------------------------------
# YAML parsing helpers (each error names the dotted path of the field).
_FLOAT_RE = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def _yaml_number(value: Any) -> Any:
    """Accept "1e3"-style strings: PyYAML (YAML 1.1) reads exponents without a dot/sign as str."""
    if isinstance(value, str) and _FLOAT_RE.match(value.strip()):
        return float(value)
    return value


class _Fields:
    """Reads typed fields out of a mapping, rejecting unknown keys."""

    def __init__(self, data: Any, path: str, source: str) -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(
                path or "<root>", f"must be a mapping, got {type(data).__name__}", source
            )
        self.data = data
        self.path = path
        self.source = source

    def _p(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def check_keys(self, allowed: set[str]) -> None:
        unknown = sorted(set(self.data) - allowed)
        if unknown:
            raise ConfigError(
                self._p(str(unknown[0])),
                f"unknown key (valid: {', '.join(sorted(allowed))})",
                self.source,
            )

    def raw(self, key: str, default: Any = ...) -> Any:
        if key not in self.data:
            if default is ...:
                raise ConfigError(self._p(key), "is required", self.source)
            return default
        return self.data[key]

    def sub(self, key: str) -> _Fields:
        return _Fields(self.raw(key), self._p(key), self.source)

    def string(self, key: str, default: Any = ...) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str) or not value:
            raise ConfigError(
                self._p(key), f"must be a non-empty string, got {value!r}", self.source
            )
        return value

    def number(self, key: str, default: Any = ..., positive: bool = False) -> float:
        value = _yaml_number(self.raw(key, default))
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise ConfigError(self._p(key), f"must be a finite number, got {value!r}", self.source)
        if positive and value <= 0:
            raise ConfigError(self._p(key), f"must be > 0, got {value!r}", self.source)
        return float(value)

    def vector(self, key: str, n: int, default: Any = ...) -> tuple[float, ...]:
        value = self.raw(key, default)
        ok = isinstance(value, (list, tuple)) and len(value) == n
        if ok:
            value = [_yaml_number(v) for v in value]
        ok = ok and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        if not ok:
            raise ConfigError(
                self._p(key), f"must be a list of {n} numbers, got {value!r}", self.source
            )
        return tuple(float(v) for v in value)

    def vector3(self, key: str, default: Any = ...) -> tuple[float, float, float]:
        x, y, z = self.vector(key, 3, default)
        return x, y, z

    def names(self, key: str, n: int | None = None) -> tuple[str, ...]:
        value = self.raw(key)
        ok = isinstance(value, (list, tuple)) and all(isinstance(v, str) and v for v in value)
        if not ok or (n is not None and len(value) != n) or not value:
            count = f"{n} " if n is not None else ""
            raise ConfigError(
                self._p(key), f"must be a list of {count}names, got {value!r}", self.source
            )
        return tuple(value)


def _parse_contacts(f: _Fields, frames: RobotFrames, sole: SoleGeometry) -> tuple[ContactBody, ...]:
    bodies = []
    for name in f.data:
        c = f.sub(str(name))
        c.check_keys({"frame", "sole_grid", "points", "stiffness", "damping"})
        frame_role = c.string("frame")
        frame = frames.as_dict().get(frame_role, frame_role)
        if "sole_grid" in c.data:
            nx, ny = c.vector("sole_grid", 2)
            if nx < 2 or ny < 2 or nx != int(nx) or ny != int(ny):
                raise ConfigError(c._p("sole_grid"), "must be two integers >= 2", c.source)
            side = "left" if frame == frames.l_sole else "right" if frame == frames.r_sole else None
            if side is None:
                raise ConfigError(
                    c._p("frame"), "a sole_grid needs frame l_sole or r_sole", c.source
                )
            points = sole.grid(side, int(nx), int(ny))
        else:
            raw = c.raw("points")
            try:
                points = np.array(raw, dtype=float)
            except (TypeError, ValueError):
                points = np.empty((0,))
            if (
                points.ndim != 2
                or points.shape[1] != 3
                or len(points) == 0
                or not np.isfinite(points).all()
            ):
                raise ConfigError(
                    c._p("points"), "must be a non-empty list of [x, y, z] points", c.source
                )
        damping = c.number("damping")
        if damping < 0:
            raise ConfigError(c._p("damping"), f"must be >= 0, got {damping!r}", c.source)
        bodies.append(
            ContactBody(
                name=str(name),
                frame=frame,
                points=points,
                stiffness=c.number("stiffness", positive=True),
                damping=damping,
            )
        )
    return tuple(bodies)


def _urdf_float(element: ElementTree.Element, attr: str, where: str) -> float:
    text = element.get(attr)
    if text is None:
        raise RobotDescriptionError(f"{where}: missing attribute {attr!r}")
    try:
        value = float(text)
    except ValueError:
        raise RobotDescriptionError(f"{where}: {attr}={text!r} is not a number") from None
    if not np.isfinite(value):
        raise RobotDescriptionError(f"{where}: {attr}={text!r} must be finite")
    return value


#: Relative tolerance of the positive semi-definiteness check of inertias.
INERTIA_TOLERANCE = 1e-6
#: Relative tolerance of the triangle inequality (CAD-exported inertias are rounded:
#: Talos' gripper motor links of example-robot-data miss it by 2.5 %).
TRIANGLE_TOLERANCE = 0.05


def check_urdf(urdf_path: Path | str) -> None:
    """Check the physical data of a URDF that Pinocchio would accept silently.

    Every ``<inertial>`` needs a finite mass >= 0 [kg] and a finite positive
    semi-definite inertia [kg·m²] (zero is a point mass) whose principal moments satisfy
    the triangle inequality of a real body, ``I1 + I2 >= I3`` (within
    :data:`TRIANGLE_TOLERANCE` of ``I3``); every
    ``revolute`` / ``prismatic`` joint needs a ``<limit>`` with finite ``lower <= upper``
    [rad or m] and ``velocity`` > 0, ``effort`` > 0.

    Raises:
        RobotDescriptionError: Naming the file, the link or joint, the field and the rule.
    """
    path = Path(urdf_path)
    try:
        root = ElementTree.parse(path).getroot()
    except ElementTree.ParseError as exc:
        raise RobotDescriptionError(f"{path}: invalid XML ({exc})") from None
    except OSError as exc:
        raise RobotDescriptionError(f"{path}: cannot read ({exc})") from None
    tol = INERTIA_TOLERANCE
    for link in root.iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        where = f"{path}: link {link.get('name')!r}"
        mass_el = inertial.find("mass")
        if mass_el is None:
            raise RobotDescriptionError(f"{where}: <inertial> without <mass>")
        mass = _urdf_float(mass_el, "value", f"{where} <mass>")
        if mass < 0.0:
            raise RobotDescriptionError(f"{where} <mass>: value={mass:g} must be >= 0 [kg]")
        inertia_el = inertial.find("inertia")
        if inertia_el is None:
            raise RobotDescriptionError(f"{where}: <inertial> without <inertia>")
        ixx, ixy, ixz, iyy, iyz, izz = (
            _urdf_float(inertia_el, k, f"{where} <inertia>")
            for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
        )
        inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        moments = np.linalg.eigvalsh(inertia)
        scale = max(float(np.abs(moments).max()), 1e-12)
        if moments[0] < -tol * scale:
            raise RobotDescriptionError(
                f"{where} <inertia>: must be positive semi-definite [kg·m²], principal moments "
                f"{', '.join(f'{m:.4g}' for m in moments)}"
            )
        if moments[0] + moments[1] < moments[2] * (1.0 - TRIANGLE_TOLERANCE) - tol * scale:
            raise RobotDescriptionError(
                f"{where} <inertia>: principal moments {', '.join(f'{m:.4g}' for m in moments)}"
                " break the triangle inequality I1 + I2 >= I3 (no real body has them)"
            )
    for joint in root.iter("joint"):
        kind = joint.get("type")
        if kind not in ("revolute", "prismatic"):
            continue
        where = f"{path}: joint {joint.get('name')!r}"
        limit = joint.find("limit")
        if limit is None:
            raise RobotDescriptionError(f"{where}: a {kind} joint needs a <limit>")
        lower = _urdf_float(limit, "lower", f"{where} <limit>")
        upper = _urdf_float(limit, "upper", f"{where} <limit>")
        if lower > upper:
            raise RobotDescriptionError(
                f"{where} <limit>: lower={lower:g} must be <= upper={upper:g}"
            )
        for attr in ("velocity", "effort"):
            value = _urdf_float(limit, attr, f"{where} <limit>")
            if value <= 0.0:
                raise RobotDescriptionError(f"{where} <limit>: {attr}={value:g} must be > 0")


def load_description(yaml_path: Path | str) -> RobotDescription:
    """Parse and validate a ``robot.yaml`` file.

    Args:
        yaml_path: Path of the robot.yaml file.

    Returns:
        The validated description; for third-party URDFs the cached copy is created.

    Raises:
        RobotDescriptionError: The file or the URDF it names is missing, or the URDF
            fails :func:`check_urdf`.
        ConfigError: A field is missing, unknown or of the wrong type.
    """
    yaml_path = Path(yaml_path)
    root = _read(yaml_path)
    name = root.string("name")
    frames = _parse_frames(root)
    arm_joints = _parse_arm_joints(root)
    sole = _parse_sole(root)
    contacts = _parse_contacts(root.sub("contacts"), frames, sole)
    stand = _parse_stand(root)
    joint_roles = _parse_joint_roles(root)
    postures = _parse_postures(root)
    extra = _parse_extra_frames(root)
    urdf_path, mesh_dirs = _resolve_urdf(root, name, extra, yaml_path)
    return RobotDescription(
        name=name,
        yaml_path=yaml_path.resolve(),
        urdf_path=urdf_path,
        description_dir=urdf_path.parent,
        frames=frames,
        arm_joints=arm_joints,
        sole=sole,
        contact_bodies=contacts,
        stand=stand,
        mesh_dirs=mesh_dirs,
        joint_roles=joint_roles,
        postures=postures,
    )


#: Top-level keys of a ``robot.yaml``.
_KEYS = frozenset(
    {
        "name",
        "urdf",
        "source",
        "extra_frames",
        "frames",
        "arm_joints",
        "sole",
        "contacts",
        "q_stand",
        "joint_roles",
        "postures",
        "notes",
    }
)


def _read(yaml_path: Path) -> _Fields:
    """The top-level fields of the ``robot.yaml`` at ``yaml_path``, keys checked.

    Raises:
        RobotDescriptionError: The file does not exist.
        ConfigError: Invalid YAML or an unknown key.
    """
    if not yaml_path.is_file():
        raise RobotDescriptionError(f"robot description {yaml_path} does not exist")
    source = str(yaml_path)
    try:
        data = yaml.safe_load(yaml_path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError("<root>", f"invalid YAML: {exc}", source) from exc
    root = _Fields(data, "", source)
    root.check_keys(set(_KEYS))
    return root


def _parse_frames(root: _Fields) -> RobotFrames:
    """``frames``: role -> frame name of the URDF."""
    frames_f = root.sub("frames")
    frames_f.check_keys(set(RobotFrames.roles()))
    return RobotFrames(**{role: frames_f.string(role) for role in RobotFrames.roles()})


def _parse_arm_joints(root: _Fields) -> dict[str, tuple[str, str, str]]:
    """``arm_joints``: side -> its three arm joint names."""
    arms_f = root.sub("arm_joints")
    arms_f.check_keys(set(SIDES))
    arm_joints: dict[str, tuple[str, str, str]] = {}
    for side in SIDES:
        a, b, c = arms_f.names(side, 3)
        arm_joints[side] = (a, b, c)
    return arm_joints


def _parse_sole(root: _Fields) -> SoleGeometry:
    """``sole``: the distances [m] of the sole's edges from the sole frame, each > 0."""
    sole_f = root.sub("sole")
    sole_f.check_keys({"front", "back", "inside", "outside"})
    return SoleGeometry(
        **{k: sole_f.number(k, positive=True) for k in ("front", "back", "inside", "outside")}
    )


def _parse_stand(root: _Fields) -> StandRecipe:
    """``q_stand``: joint angles [rad] and the joints that level the stance."""
    stand_f = root.sub("q_stand")
    stand_f.check_keys({"joints", "hip_pitch", "ankle_pitch"})
    joints_f = stand_f.sub("joints")
    return StandRecipe(
        joints={str(k): joints_f.number(str(k)) for k in joints_f.data},
        hip_pitch=stand_f.names("hip_pitch"),
        ankle_pitch=stand_f.names("ankle_pitch"),
    )


def _parse_extra_frames(root: _Fields) -> list[ExtraFrame]:
    """``extra_frames``: frames added to a third-party URDF (offsets [m], [rad])."""
    extra: list[ExtraFrame] = []
    for i, item in enumerate(root.raw("extra_frames", [])):
        e = _Fields(item, f"extra_frames[{i}]", root.source)
        e.check_keys({"name", "parent", "xyz", "rpy"})
        extra.append(
            ExtraFrame(
                e.string("name"),
                e.string("parent"),
                e.vector3("xyz"),
                e.vector3("rpy", [0, 0, 0]),
            )
        )
    return extra


def _resolve_urdf(
    root: _Fields, name: str, extra: list[ExtraFrame], yaml_path: Path
) -> tuple[Path, tuple[Path, ...]]:
    """The checked ``robot.urdf`` and the folders its meshes are in.

    The URDF is ``urdf`` next to the file, or a cached third-party copy from ``source``.

    Raises:
        RobotDescriptionError: The URDF is missing or fails :func:`check_urdf`.
        ConfigError: Both or misused ``urdf``/``source``/``extra_frames``, or a bad name.
    """
    source = root.source
    mesh_dirs: tuple[Path, ...] = ()
    if "urdf" in root.data and "source" in root.data:
        raise ConfigError("urdf", "give either 'urdf' or 'source', not both", source)
    if "source" in root.data:
        src = root.sub("source")
        src.check_keys({"example_robot_data"})
        urdf_path, mesh_dirs = _third_party_urdf(name, src.string("example_robot_data"), extra)
    else:
        if extra:
            raise ConfigError(
                "extra_frames", "only valid with 'source' (put frames in the URDF)", source
            )
        urdf_path = (yaml_path.parent / root.string("urdf", "robot.urdf")).resolve()
        if not urdf_path.is_file():
            raise RobotDescriptionError(f"{source}: URDF {urdf_path} does not exist")
    if urdf_path.name != "robot.urdf":
        raise ConfigError(
            "urdf", "the URDF must be named robot.urdf (PlaCo loads <folder>/robot.urdf)", source
        )
    check_urdf(urdf_path)
    return urdf_path, mesh_dirs


def _parse_joint_roles(root: _Fields) -> dict[str, str]:
    """``joint_roles``: role -> joint name (optional; roles a robot lacks are left out)."""
    if "joint_roles" not in root.data:
        return {}
    f = root.sub("joint_roles")
    f.check_keys(set(JOINT_ROLES))
    return {str(role): f.string(str(role)) for role in f.data}


def _parse_postures(root: _Fields) -> dict[str, Posture]:
    """``postures``: name -> {base_rpy: [r, p, y], joints: {joint or role: angle}}."""
    if "postures" not in root.data:
        return {}
    f = root.sub("postures")
    out = {}
    for name in f.data:
        p = f.sub(str(name))
        p.check_keys({"base_rpy", "joints"})
        joints_f = p.sub("joints")
        out[str(name)] = Posture(
            base_rpy=p.vector3("base_rpy", [0.0, 0.0, 0.0]),
            joints={str(k): joints_f.number(str(k)) for k in joints_f.data},
        )
    return out


# ----------------------------------------------------------------------------------
# Third-party URDFs (example-robot-data) copied to a cache folder.
def cache_dir() -> Path:
    """Folder for generated robot folders: ``$WBCOMP_CACHE_DIR`` or ``~/.cache/wbcomp``."""
    override = os.environ.get("WBCOMP_CACHE_DIR")
    if override:
        return Path(override)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "wbcomp"


_PACKAGE_RE = re.compile(r"package://([^/\"']+)/")


def _third_party_urdf(
    name: str, subpath: str, extra: list[ExtraFrame]
) -> tuple[Path, tuple[Path, ...]]:
    try:
        import example_robot_data
    except ImportError as exc:  # pragma: no cover - dependency of wbcomp
        raise RobotDescriptionError("example-robot-data is not installed") from exc
    models_dir = Path(example_robot_data.getModelPath(subpath)).resolve()
    src = models_dir / subpath
    if not src.is_file():
        raise RobotDescriptionError(f"example-robot-data has no {subpath} (looked in {models_dir})")
    share = models_dir.parent.parent  # .../share/<package>/robots -> .../share
    text = src.read_text()

    def _absolute(match: re.Match[str]) -> str:
        package = match.group(1)
        for candidate in (share / package, models_dir / package):
            if candidate.is_dir():
                return candidate.as_posix() + "/"
        raise RobotDescriptionError(f"{src}: cannot resolve package://{package}/")

    text = _PACKAGE_RE.sub(_absolute, text)
    links = set(re.findall(r"<link\s+name=\"([^\"]+)\"", text))
    additions = []
    for e in extra:
        if e.parent not in links:
            raise RobotDescriptionError(
                f"extra frame {e.name!r}: parent link {e.parent!r} not in {src.name}"
            )
        if e.name in links:
            raise RobotDescriptionError(f"extra frame {e.name!r} already exists in {src.name}")
        xyz = " ".join(f"{v:.9g}" for v in e.xyz)
        rpy = " ".join(f"{v:.9g}" for v in e.rpy)
        additions.append(
            f"  <link name={quoteattr(e.name)}/>\n"
            f'  <joint name={quoteattr(e.name + "_fixed_joint")} type="fixed">\n'
            f"    <parent link={quoteattr(e.parent)}/>\n    <child link={quoteattr(e.name)}/>\n"
            f'    <origin xyz="{xyz}" rpy="{rpy}"/>\n  </joint>\n'
        )
    end = text.rfind("</robot>")
    if end < 0:
        raise RobotDescriptionError(f"{src}: no </robot> tag")
    text = (
        text[:end]
        + "  <!-- frames added by wbcomp (robots/<name>/robot.yaml) -->\n"
        + "".join(additions)
        + text[end:]
    )
    return _write_cached(name, text), (share,)


def _write_cached(name: str, text: str) -> Path:
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    for base in (cache_dir(), Path(tempfile.gettempdir()) / f"wbcomp-{os.getuid()}"):
        folder = base / f"{name}-{digest}"
        target = folder / "robot.urdf"
        try:
            if target.is_file() and target.read_text() == text:
                return target
            folder.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(dir=folder, suffix=".urdf.tmp")
            with os.fdopen(fd, "w") as fh:
                fh.write(text)
            os.replace(tmp, target)  # atomic: concurrent loaders never see a partial file
            return target
        except OSError:
            continue
    raise RobotDescriptionError(
        f"cannot write the generated URDF of {name!r} to {cache_dir()} or a temp dir"
    )
