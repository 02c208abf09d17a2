"""Meshcat scene of a wbcomp run: robot, terrain, markers, contact-force arrows, footsteps.

The scene is described as lowered Meshcat commands (plain dictionaries, the exact
messages the Meshcat viewer decodes), so the same description feeds the live viewer
(:class:`wbcomp.viz.LiveViewer`, sent over ZeroMQ) and the standalone replay
(:func:`wbcomp.viz.write_replay_html`, embedded in the HTML file).

Scene tree (Meshcat paths):

- ``/meshcat/robot/<frame>/<geometry>``: visual geometry, static relative to its frame;
  the frame nodes ``/meshcat/robot/<frame>`` move (``T_world_frame``).
- ``/meshcat/terrain/ground``, ``/meshcat/terrain/boxes/box_<i>``: static terrain.
- ``/meshcat/footsteps/step_<i>``: flat sole outlines.
- ``/meshcat/markers/<name>``: spheres (CoM, DCM, VRP, ...), moved by translation.
- ``/meshcat/forces/<name>``: arrows from the application point along the force,
  of length ``force_scale * |f|``.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from ..exceptions import ParameterError, RobotDescriptionError

Command = dict[str, Any]
"""A lowered Meshcat command (``{"type": "set_object", "path": ..., ...}``)."""

ROOT = "/meshcat"
ROBOT_PATH = f"{ROOT}/robot"
TERRAIN_PATH = f"{ROOT}/terrain"
FOOTSTEPS_PATH = f"{ROOT}/footsteps"
MARKERS_PATH = f"{ROOT}/markers"
FORCES_PATH = f"{ROOT}/forces"
FOLLOW_PATH = f"{ROOT}/follow"
CAMERA_OBJECT_PATH = "/Cameras/default/rotated/<object>"

MeshPolicy = Literal["embed", "boxes", "auto"]

_R_X90 = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)
"""Rotation taking Meshcat's y-axis cylinders to URDF z-axis cylinders."""


# --------------------------------------------------------------------------- styles


@dataclass(frozen=True)
class MarkerStyle:
    """Look of a point marker.

    Attributes:
        color: RGB colour as 0xRRGGBB.
        radius: Sphere radius [m].
        opacity: 1 is opaque, 0 invisible.
    """

    color: int
    radius: float = 0.025
    opacity: float = 1.0


DEFAULT_MARKER_STYLES: dict[str, MarkerStyle] = {
    "com": MarkerStyle(0xFFD500, 0.035),
    "dcm": MarkerStyle(0xE8231B, 0.03),
    "vrp": MarkerStyle(0x1F6FEB, 0.03),
    "zmp": MarkerStyle(0x9B30FF, 0.02),
    "cop": MarkerStyle(0x9B30FF, 0.02),
}
"""Marker styles by name; desired variants (``<name>_des``, ``_ref``, ``_cmd``...) are
translucent, measured/estimated ones (``_meas``, ``_est``) smaller."""

_DESIRED_SUFFIXES = frozenset({"des", "ref", "desired", "target", "plan", "planned", "cmd"})
_MEASURED_SUFFIXES = frozenset({"meas", "measured", "est", "estimated", "ctrl"})
_PALETTE = (0x17BECF, 0xFF7F0E, 0x2CA02C, 0xD62728, 0x8C564B, 0xE377C2, 0x7F7F7F)


def marker_style(name: str, styles: Mapping[str, MarkerStyle] | None = None) -> MarkerStyle:
    """Style of marker ``name``: explicit, by known name, desired variant, or a palette colour.

    Args:
        name: Marker name ("com", "dcm_des", ...).
        styles: Overrides by exact name.

    Returns:
        The style to draw it with.
    """
    if styles and name in styles:
        return styles[name]
    key = name.lower()
    if key in DEFAULT_MARKER_STYLES:
        return DEFAULT_MARKER_STYLES[key]
    base_name, _, suffix = key.partition("_")
    base = DEFAULT_MARKER_STYLES.get(base_name)
    if base is not None and suffix in _DESIRED_SUFFIXES:
        return MarkerStyle(base.color, base.radius * 0.8, 0.45)
    if base is not None and suffix in _MEASURED_SUFFIXES:
        return MarkerStyle(base.color, base.radius * 0.7, 1.0)
    return MarkerStyle(_PALETTE[sum(map(ord, key)) % len(_PALETTE)], 0.02)


@dataclass(frozen=True)
class SceneStyle:
    """Colours and sizes of the non-robot scene elements.

    Attributes:
        ground_color: 0xRRGGBB of the ground plane.
        ground_size: Side of the square ground plane [m].
        grid_color: 0xRRGGBB of the grid lines drawn on the ground.
        grid_spacing: Distance between grid lines [m].
        terrain_color: 0xRRGGBB of terrain boxes.
        footstep_colors: 0xRRGGBB of left/right/unspecified footsteps.
        footstep_thickness: Height of the footstep outlines [m].
        force_color: 0xRRGGBB of the contact-force arrows.
        force_scale: Arrow length per newton [m/N].
        force_radius: Arrow shaft radius [m].
        min_force: Forces below this magnitude are hidden [N].
        marker_styles: Per-name marker style overrides.
    """

    ground_color: int = 0xA3A8AE
    ground_size: float = 20.0
    grid_color: int = 0x646A72
    grid_spacing: float = 0.5
    terrain_color: int = 0xC8792A
    footstep_colors: tuple[int, int, int] = (0x2E9E47, 0xC0392B, 0x888888)
    footstep_thickness: float = 0.003
    force_color: int = 0x11CC55
    force_scale: float = 1.0e-3
    force_radius: float = 0.014
    min_force: float = 1.0
    marker_styles: Mapping[str, MarkerStyle] = field(default_factory=dict)

    def __post_init__(self) -> None:
        positive = (
            "ground_size",
            "grid_spacing",
            "footstep_thickness",
            "force_scale",
            "force_radius",
        )
        for name in positive:
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ParameterError(name, value, "must be finite and > 0")
        if not (np.isfinite(self.min_force) and self.min_force >= 0):
            raise ParameterError("min_force", self.min_force, "must be finite and >= 0")


# --------------------------------------------------------------------------- values


@dataclass(frozen=True)
class TerrainBox:
    """An axis-aligned (up to a yaw and a slope) rigid box of the terrain.

    Attributes:
        center: Box centre in the world frame [m], shape (3,).
        size: Full side lengths along its x, y, z [m], shape (3,).
        yaw: Rotation about the world z axis [rad].
        slope: Then the tilt about the box's own y axis [rad], its x axis rising.
    """

    center: np.ndarray
    size: np.ndarray
    yaw: float = 0.0
    slope: float = 0.0

    def transform(self) -> np.ndarray:
        """(4, 4) homogeneous pose of the box in the world frame."""
        T = yaw_transform(self.center, self.yaw)
        c, s = np.cos(self.slope), np.sin(self.slope)
        T[:3, :3] = T[:3, :3] @ np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
        return T


@dataclass(frozen=True)
class Footstep:
    """A planned foothold, drawn as a flat sole outline on the ground.

    Attributes:
        position: Sole-frame origin in the world frame [m], shape (3,).
        yaw: Sole heading about the world z axis [rad].
        side: "left", "right" or "" (unknown: a centred rectangle).
    """

    position: np.ndarray
    yaw: float = 0.0
    side: str = ""


@dataclass(frozen=True)
class SoleOutline:
    """Sole rectangle around the sole-frame origin [m] (see ``wbcomp.Robot.sole``)."""

    front: float = 0.155
    back: float = 0.115
    inside: float = 0.06
    outside: float = 0.10


def _vec(value: Any, name: str, n: int = 3) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, f"must be {n} finite numbers")
    return arr


def as_terrain_box(
    box: Any, name: str = "terrain_boxes[i]", ground_height: float = 0.0
) -> TerrainBox:
    """Coerce a terrain-box description to :class:`TerrainBox`.

    Accepts a :class:`TerrainBox`; the simulator's box (``wbcomp.sim.terrain.BoxConfig``,
    yawed and tilted: its ``solid``); any object or mapping with ``center`` and ``size``
    (optionally ``yaw``): 3-D centre and sizes, or the footprint form (2-D ``center`` and
    ``size`` plus ``height`` of the top above the ground); or 6 numbers
    ``[cx, cy, cz, sx, sy, sz]``.

    Args:
        box: The description.
        name: Parameter name used in error messages.
        ground_height: Ground height the footprint form stands on [m].

    Returns:
        The box.
    """
    if isinstance(box, TerrainBox):
        return box
    solid = getattr(box, "solid", None)
    if callable(solid):
        center, size = solid(ground_height)
        yaw, slope = float(box.yaw), float(box.slope)
        return TerrainBox(_vec(center, f"{name}.center"), _positive_size(size, name), yaw, slope)
    if isinstance(box, Mapping):
        get = box.get
    elif hasattr(box, "center") and hasattr(box, "size"):

        def get(key: str, default: Any = None) -> Any:
            return getattr(box, key, default)
    else:
        arr = np.asarray(box, dtype=float).reshape(-1)
        if arr.shape != (6,):
            raise ParameterError(name, box, "must have center and size, or be 6 numbers")
        return TerrainBox(arr[:3].copy(), _positive_size(arr[3:], name))
    if get("center") is None or get("size") is None:
        raise ParameterError(name, box, "must have 'center' and 'size'")
    yaw = float(get("yaw", 0.0) or 0.0)
    center = np.asarray(get("center"), dtype=float).reshape(-1)
    if center.shape == (2,):  # footprint on the ground + height of the top face
        height = get("height")
        if height is None:
            raise ParameterError(name, box, "a 2-D center needs a 'height'")
        size = _positive_size([*np.asarray(get("size"), dtype=float).reshape(-1), height], name)
        center = np.array([center[0], center[1], ground_height + 0.5 * size[2]])
        return TerrainBox(_vec(center, f"{name}.center"), size, yaw)
    return TerrainBox(_vec(center, f"{name}.center"), _positive_size(get("size"), name), yaw)


def terrain_parts(terrain: Any) -> tuple[list[Any], float]:
    """Split a terrain description into (boxes, ground height [m]).

    ``terrain`` is a sequence of boxes (ground at z = 0), a mapping with ``boxes`` and
    ``ground_height``, or an object with them (``wbcomp.sim.terrain.TerrainConfig``: all
    its boxes, the rough field's and the ramps' too).
    """
    if terrain is None:
        return [], 0.0
    if isinstance(terrain, Mapping) and "boxes" in terrain:
        return list(terrain["boxes"]), float(terrain.get("ground_height", 0.0))
    if hasattr(terrain, "all_boxes"):  # with its rough field and ramps
        return list(terrain.all_boxes()), float(terrain.ground_height)
    if hasattr(terrain, "boxes"):
        return list(terrain.boxes), float(getattr(terrain, "ground_height", 0.0))
    return list(terrain), 0.0


def _positive_size(size: Any, name: str) -> np.ndarray:
    arr = _vec(size, f"{name}.size")
    if np.any(arr <= 0):
        raise ParameterError(f"{name}.size", size, "side lengths must be > 0")
    return arr


def as_footstep(step: Any, name: str = "footsteps[i]") -> Footstep:
    """Coerce a footstep description to :class:`Footstep`.

    Accepts a :class:`Footstep`, an object or mapping with ``position`` (optionally
    ``yaw`` and ``side``), or numbers ``[x, y, z, yaw]`` / ``[x, y, yaw]`` (z = 0).

    Args:
        step: The description.
        name: Parameter name used in error messages.

    Returns:
        The footstep.
    """
    if isinstance(step, Footstep):
        return step
    if isinstance(step, Mapping) or hasattr(step, "position"):
        get = step.get if isinstance(step, Mapping) else (lambda k, d=None: getattr(step, k, d))
        side = str(get("side", "") or "")
        if side not in ("left", "right", ""):
            raise ParameterError(f"{name}.side", side, "must be 'left', 'right' or ''")
        return Footstep(_vec(get("position"), f"{name}.position"), float(get("yaw", 0.0)), side)
    arr = np.asarray(step, dtype=float).reshape(-1)
    if arr.shape == (3,):
        return Footstep(np.array([arr[0], arr[1], 0.0]), float(arr[2]))
    if arr.shape == (4,):
        return Footstep(arr[:3].copy(), float(arr[3]))
    raise ParameterError(name, step, "must have a position, or be [x, y, yaw] or [x, y, z, yaw]")


# --------------------------------------------------------------------------- lowering helpers


def _safe(name: str) -> str:
    """A Meshcat path element (no slashes, no spaces)."""
    return re.sub(r"[^A-Za-z0-9_.\-]", "_", name) or "_"


def _lower_object(geometry: Any, material: Any) -> dict[str, Any]:
    from meshcat.geometry import Mesh

    return Mesh(geometry, material).lower()


def set_object(path: str, geometry: Any, material: Any) -> Command:
    """Lowered ``set_object`` of a meshcat geometry with a material at ``path``."""
    return {"type": "set_object", "path": path, "object": _lower_object(geometry, material)}


def set_transform(path: str, T: np.ndarray) -> Command:
    """Lowered ``set_transform`` (``T`` is 4x4, may include a scale)."""
    return {"type": "set_transform", "path": path, "matrix": [float(x) for x in T.T.ravel()]}


def set_property(path: str, key: str, value: Any) -> Command:
    """Lowered ``set_property``."""
    return {"type": "set_property", "path": path, "property": key, "value": value}


def delete(path: str) -> Command:
    """Lowered ``delete``."""
    return {"type": "delete", "path": path}


def phong(color: int, opacity: float = 1.0, xray: bool = False) -> Any:
    """A Phong material of colour 0xRRGGBB.

    Args:
        color: 0xRRGGBB.
        opacity: 1 opaque ... 0 invisible.
        xray: Drawn over everything else (no depth test), e.g. the CoM inside the
            torso or a force arrow inside the shank.

    Returns:
        The meshcat material.
    """
    from meshcat.geometry import MeshPhongMaterial

    if xray:  # transparent objects are drawn last, so no depth test puts them on top
        return MeshPhongMaterial(
            color=int(color),
            opacity=min(float(opacity), 0.9),
            transparent=True,
            reflectivity=0.3,
            depthTest=False,
        )
    return MeshPhongMaterial(color=int(color), opacity=float(opacity), reflectivity=0.3)


def _rgba_to_material(rgba: np.ndarray) -> Any:
    rgb = np.clip(np.asarray(rgba[:3], dtype=float), 0.0, 1.0)
    color = (int(rgb[0] * 255) << 16) | (int(rgb[1] * 255) << 8) | int(rgb[2] * 255)
    return phong(color, float(np.clip(rgba[3], 0.0, 1.0)) if len(rgba) > 3 else 1.0)


def translation(p: np.ndarray) -> np.ndarray:
    """Homogeneous translation matrix."""
    T = np.eye(4)
    T[:3, 3] = p
    return T


def yaw_transform(p: np.ndarray, yaw: float) -> np.ndarray:
    """Homogeneous transform: rotation ``yaw`` [rad] about z, then translation ``p`` [m]."""
    c, s = np.cos(yaw), np.sin(yaw)
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = p
    return T


# --------------------------------------------------------------------------- robot


@dataclass(frozen=True)
class _Visual:
    frame: str
    name: str
    geometry: Any  # meshcat geometry
    material: Any
    T_frame_geom: np.ndarray  # may include a scale


class RobotVisual:
    """Visual geometry of a robot, grouped by the model frames it hangs from.

    Geometry comes from the URDF ``<visual>`` elements (boxes, cylinders, spheres,
    capsules with their material colours; meshes embedded or replaced by their
    bounding boxes). Poses are computed with the robot's own Pinocchio model, by
    frame name, so a reduced model (locked joints) works as long as it keeps the links.

    Args:
        model: Pinocchio model whose configurations ``q`` will be shown.
        visual_model: Pinocchio visual GeometryModel.
        geometry_model_owner: Pinocchio model the ``visual_model`` was built against
            (its parent-frame indices refer to it); defaults to ``model``.
        meshes: "embed" the mesh files, draw their bounding "boxes", or "auto" (embed
            when their total file size is at most ``mesh_budget``).
        mesh_budget: Mesh bytes allowed by "auto" [bytes].
    """

    def __init__(
        self,
        model: Any,
        visual_model: Any,
        *,
        geometry_model_owner: Any | None = None,
        meshes: MeshPolicy = "auto",
        mesh_budget: int = 3_000_000,
    ) -> None:
        import pinocchio as pin

        if meshes not in ("embed", "boxes", "auto"):
            raise ParameterError("meshes", meshes, "must be 'embed', 'boxes' or 'auto'")
        owner = model if geometry_model_owner is None else geometry_model_owner
        self.model = model
        self._data = model.createData()
        self._pin = pin
        mesh_bytes = sum(
            os.path.getsize(g.meshPath)
            for g in visual_model.geometryObjects
            if _is_mesh_file(g.meshPath)
        )
        embed = meshes == "embed" or (meshes == "auto" and mesh_bytes <= mesh_budget)
        self.meshes_embedded = embed
        visuals: list[_Visual] = []
        used: set[tuple[str, str]] = set()
        for g in visual_model.geometryObjects:
            frame = owner.frames[g.parentFrame].name
            if not model.existFrame(frame):
                raise RobotDescriptionError(
                    f"visual {g.name!r} hangs from frame {frame!r}, absent from the model"
                )
            T_joint_frame = owner.frames[g.parentFrame].placement
            T_frame_geom = (T_joint_frame.inverse() * g.placement).homogeneous
            converted = _convert_geometry(g, embed)
            if converted is None:
                continue
            for suffix, geometry, T_geom_part in converted:
                name = _safe(g.name + suffix)
                while (frame, name) in used:
                    name += "_"
                used.add((frame, name))
                visuals.append(
                    _Visual(
                        frame,
                        name,
                        geometry,
                        _rgba_to_material(np.asarray(g.meshColor)),
                        T_frame_geom @ T_geom_part,
                    )
                )
        if not visuals:
            raise RobotDescriptionError("the robot has no visual geometry to draw")
        self._visuals = tuple(visuals)
        self.frame_names: tuple[str, ...] = tuple(dict.fromkeys(v.frame for v in visuals))
        self._frame_ids = [model.getFrameId(f) for f in self.frame_names]
        self.frame_paths: tuple[str, ...] = tuple(
            f"{ROBOT_PATH}/{_safe(f)}" for f in self.frame_names
        )

    @classmethod
    def from_robot(
        cls, robot: Any, *, meshes: MeshPolicy = "auto", mesh_budget: int = 3_000_000
    ) -> RobotVisual:
        """Build from a :class:`wbcomp.Robot` (or any object with ``model`` and ``urdf_path``).

        A pinocchio ``RobotWrapper`` (``model`` + ``visual_model``) also works.

        Args:
            robot: The robot.
            meshes: Mesh policy, see the class.
            mesh_budget: Mesh bytes allowed by "auto" [bytes].

        Returns:
            The visual description.
        """
        import pinocchio as pin

        model = robot.model
        visual_model = getattr(robot, "visual_model", None)
        if visual_model is not None:
            return cls(model, visual_model, meshes=meshes, mesh_budget=mesh_budget)
        urdf_path = getattr(robot, "urdf_path", None)
        if urdf_path is None:
            raise ParameterError("robot", robot, "must have urdf_path or visual_model")
        urdf_path = Path(urdf_path)
        if not urdf_path.is_file():
            raise RobotDescriptionError(f"URDF not found: {urdf_path}")
        package_dirs = [str(p) for p in list(urdf_path.resolve().parents)[:6]]
        try:
            full_model, _, visual_model = pin.buildModelsFromUrdf(
                str(urdf_path),
                package_dirs=package_dirs,
                root_joint=pin.JointModelFreeFlyer(),
                geometry_types=[pin.GeometryType.COLLISION, pin.GeometryType.VISUAL],
            )
        except (RuntimeError, ValueError) as exc:
            raise RobotDescriptionError(f"cannot read visuals of {urdf_path}: {exc}") from exc
        return cls(
            model,
            visual_model,
            geometry_model_owner=full_model,
            meshes=meshes,
            mesh_budget=mesh_budget,
        )

    def object_commands(self) -> list[Command]:
        """Commands creating every visual geometry (static relative to its frame)."""
        cmds: list[Command] = []
        for v, path in zip(self._visuals, self._visual_paths(), strict=True):
            cmds.append(set_object(path, v.geometry, v.material))
            cmds.append(set_transform(path, v.T_frame_geom))
        return cmds

    def _visual_paths(self) -> list[str]:
        return [f"{ROBOT_PATH}/{_safe(v.frame)}/{v.name}" for v in self._visuals]

    def frame_transforms(self, q: np.ndarray) -> np.ndarray:
        """World poses ``T_world_frame`` of the frames carrying visuals.

        Args:
            q: Configuration, shape (nq,).

        Returns:
            Array (n_frames, 4, 4), in :attr:`frame_names` order.
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise ParameterError("q", q.shape, f"must have shape ({self.model.nq},)")
        pin = self._pin
        pin.framesForwardKinematics(self.model, self._data, q)
        oMf = self._data.oMf
        return np.stack([oMf[i].homogeneous for i in self._frame_ids])

    def pose_commands(self, q: np.ndarray) -> list[Command]:
        """``set_transform`` commands placing the robot at configuration ``q``."""
        Ts = self.frame_transforms(q)
        return [set_transform(p, T) for p, T in zip(self.frame_paths, Ts, strict=True)]


def _is_mesh_file(path: str) -> bool:
    return os.path.splitext(path)[1].lower() in (".stl", ".dae", ".obj") and os.path.isfile(path)


def _convert_geometry(g: Any, embed_meshes: bool) -> list[tuple[str, Any, np.ndarray]] | None:
    """Meshcat geometries (with their pose in the geometry frame) of one geometry object."""
    import coal
    import meshcat.geometry as mg

    shape = g.geometry
    eye = np.eye(4)
    if isinstance(shape, coal.Box):
        return [("", mg.Box(list(2.0 * np.asarray(shape.halfSide))), eye)]
    if isinstance(shape, coal.Sphere):
        return [("", mg.Sphere(float(shape.radius)), eye)]
    if isinstance(shape, coal.Cylinder):
        return [("", mg.Cylinder(2.0 * float(shape.halfLength), float(shape.radius)), _R_X90)]
    if isinstance(shape, coal.Capsule):
        r, h = float(shape.radius), float(shape.halfLength)
        return [
            ("", mg.Cylinder(2.0 * h, r), _R_X90),
            ("_top", mg.Sphere(r), translation(np.array([0.0, 0.0, h]))),
            ("_bottom", mg.Sphere(r), translation(np.array([0.0, 0.0, -h]))),
        ]
    if isinstance(shape, coal.Ellipsoid):
        return [("", mg.Ellipsoid(list(np.asarray(shape.radii))), eye)]
    if _is_mesh_file(g.meshPath):
        scale = np.diag([*np.asarray(g.meshScale, dtype=float), 1.0])
        if embed_meshes:
            ext = os.path.splitext(g.meshPath)[1].lower()
            loader = {".stl": mg.StlMeshGeometry, ".dae": mg.DaeMeshGeometry}.get(
                ext, mg.ObjMeshGeometry
            )
            return [("", loader.from_file(g.meshPath), scale)]
        if hasattr(shape, "computeLocalAABB"):
            shape.computeLocalAABB()
        aabb = shape.aabb_local
        lo, hi = np.asarray(aabb.min_), np.asarray(aabb.max_)
        if not np.all(np.isfinite(lo)) or not np.all(hi > lo):
            return None
        centre = translation(0.5 * (lo + hi))
        return [("", mg.Box(list(hi - lo)), scale @ centre)]
    return None


# --------------------------------------------------------------------------- environment


def ground_commands(
    style: SceneStyle, center_xy: Sequence[float] = (0.0, 0.0), height: float = 0.0
) -> list[Command]:
    """A square ground slab (top just below z = 0) with grid lines at z = 0 around ``center_xy``.

    Args:
        style: Colours, size [m] and grid spacing [m].
        center_xy: Centre of the slab [m] (rounded to the grid spacing).
        height: Ground height [m].

    Returns:
        The commands.
    """
    import meshcat.geometry as mg

    thickness = 0.02
    path = f"{TERRAIN_PATH}/ground"
    cx, cy = (round(float(v) / style.grid_spacing) * style.grid_spacing for v in center_xy)
    centre = np.array([cx, cy, height - 0.0015 - 0.5 * thickness])
    half = 0.5 * style.ground_size
    ticks = np.arange(-half, half + 1e-9, style.grid_spacing)
    # Lines cut into 1 m pieces: long segments crossing the near plane get dropped by
    # some software rasterisers (SwiftShader), leaving the ground without a grid.
    cuts = np.linspace(-half, half, max(2, round(style.ground_size) + 1))
    a, b = np.meshgrid(ticks, cuts[:-1], indexing="ij")
    _, c = np.meshgrid(ticks, cuts[1:], indexing="ij")
    along_y = np.stack([np.stack([a, b], -1), np.stack([a, c], -1)], -2).reshape(-1, 2)
    segments = np.concatenate([along_y, along_y[:, ::-1]])  # (2 * n_segments, 2) xy
    vertices = np.column_stack([segments, np.zeros(len(segments))]).T  # (3, n_vertices)
    grid = mg.LineSegments(
        mg.PointsGeometry(vertices.astype(np.float32)),
        mg.LineBasicMaterial(color=style.grid_color),
    )
    grid_path = f"{TERRAIN_PATH}/grid"
    return [
        set_object(
            path,
            mg.Box([style.ground_size, style.ground_size, thickness]),
            phong(style.ground_color),
        ),
        set_transform(path, translation(centre)),
        {"type": "set_object", "path": grid_path, "object": grid.lower()},
        set_transform(grid_path, translation(np.array([cx, cy, height + 0.0005]))),
    ]


def terrain_commands(terrain: Any, style: SceneStyle) -> list[Command]:
    """Static terrain boxes (see :func:`terrain_parts` and :func:`as_terrain_box`)."""
    import meshcat.geometry as mg

    boxes, ground_height = terrain_parts(terrain)
    cmds: list[Command] = []
    for i, raw in enumerate(boxes):
        box = as_terrain_box(raw, f"terrain_boxes[{i}]", ground_height)
        path = f"{TERRAIN_PATH}/boxes/box_{i}"
        cmds.append(set_object(path, mg.Box(list(box.size)), phong(style.terrain_color)))
        cmds.append(set_transform(path, box.transform()))
    return cmds


def footstep_list(footsteps: Any) -> list[Any]:
    """Footholds of a plan: a sequence, or a ``wbcomp.walking.FootstepPlan`` (starts + steps)."""
    if footsteps is None:
        return []
    if hasattr(footsteps, "steps") and hasattr(footsteps, "left_start"):
        return [footsteps.left_start, footsteps.right_start, *footsteps.steps]
    return list(footsteps)


def footstep_commands(footsteps: Any, style: SceneStyle, sole: Any | None = None) -> list[Command]:
    """Translucent flat sole outlines at the planned footholds.

    Args:
        footsteps: Footholds (see :func:`as_footstep`) or a ``FootstepPlan``.
        style: Colours and thickness.
        sole: Sole rectangle with ``front``, ``back``, ``inside``, ``outside`` [m]
            (``wbcomp.Robot.sole``); defaults to the BHR-6P sole.

    Returns:
        The commands.
    """
    import meshcat.geometry as mg

    sole = sole if sole is not None else SoleOutline()
    length = float(sole.front + sole.back)
    width = float(sole.inside + sole.outside)
    dx = 0.5 * float(sole.front - sole.back)
    lateral = 0.5 * float(sole.outside - sole.inside)
    cmds: list[Command] = []
    for i, raw in enumerate(footstep_list(footsteps)):
        step = as_footstep(raw, f"footsteps[{i}]")
        dy = {"left": lateral, "right": -lateral}.get(step.side, 0.0)
        color = style.footstep_colors[{"left": 0, "right": 1}.get(step.side, 2)]
        T = yaw_transform(step.position, step.yaw) @ translation(
            np.array([dx, dy, 0.5 * style.footstep_thickness + 0.0005])
        )
        path = f"{FOOTSTEPS_PATH}/step_{i}"
        geom = mg.Box([length, width, style.footstep_thickness])
        cmds.append(set_object(path, geom, phong(color, 0.55)))
        cmds.append(set_transform(path, T))
    return cmds


def marker_commands(names: Iterable[str], style: SceneStyle) -> list[Command]:
    """Sphere markers, drawn over the robot (the CoM is inside the torso)."""
    import meshcat.geometry as mg

    cmds: list[Command] = []
    for name in names:
        ms = marker_style(name, style.marker_styles)
        path = f"{MARKERS_PATH}/{_safe(name)}"
        cmds.append(set_object(path, mg.Sphere(ms.radius), phong(ms.color, ms.opacity, xray=True)))
    return cmds


def force_arrow_commands(names: Iterable[str], style: SceneStyle) -> list[Command]:
    """Unit arrows along +z (shaft + head), scaled per frame by :func:`force_transforms`.

    Drawn over the robot: an arrow from a sole's centre of pressure runs up the shank.
    """
    import meshcat.geometry as mg

    cmds: list[Command] = []
    r = style.force_radius
    for name in names:
        base = f"{FORCES_PATH}/{_safe(name)}"
        material = phong(style.force_color, xray=True)
        shaft_len = 0.8
        cmds.append(set_object(f"{base}/shaft", mg.Cylinder(shaft_len, r), material))
        cmds.append(
            set_transform(f"{base}/shaft", translation(np.array([0, 0, 0.5 * shaft_len])) @ _R_X90)
        )
        head = mg.Cylinder(1.0 - shaft_len, radiusTop=0.0, radiusBottom=2.2 * r)
        cmds.append(set_object(f"{base}/head", head, phong(style.force_color, xray=True)))
        cmds.append(
            set_transform(
                f"{base}/head", translation(np.array([0, 0, 0.5 * (1.0 + shaft_len)])) @ _R_X90
            )
        )
        cmds.append(set_transform(base, _hidden()))
    return cmds


def _hidden() -> np.ndarray:
    T = np.diag([1e-6, 1e-6, 1e-6, 1.0])
    T[2, 3] = -50.0
    return T


def force_transforms(points: np.ndarray, forces: np.ndarray, style: SceneStyle) -> np.ndarray:
    """Arrow poses: at the application point, z along the force, z-scaled by its magnitude.

    The arrow's x/y are not scaled (constant shaft radius); only its length changes.
    Forces below ``style.min_force`` give a vanishing arrow.

    Args:
        points: Application points in the world frame [m], shape (N, 3).
        forces: Forces in the world frame [N], shape (N, 3).
        style: Scale and threshold.

    Returns:
        Array (N, 4, 4) of ``T_world_arrow`` (with scale).
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    forces = np.asarray(forces, dtype=float).reshape(-1, 3)
    n = points.shape[0]
    mag = np.linalg.norm(forces, axis=1)
    z = np.where(mag[:, None] > 1e-12, forces / np.maximum(mag, 1e-12)[:, None], [0.0, 0.0, 1.0])
    # Orthonormal frame with z along the force: pick the helper axis least aligned with z.
    helper = np.where(np.abs(z[:, 0:1]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    y = np.cross(z, helper)
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    x = np.cross(y, z)
    T = np.zeros((n, 4, 4))
    length = np.where(mag >= style.min_force, style.force_scale * mag, 1e-6)
    width = np.where(mag >= style.min_force, 1.0, 1e-6)
    T[:, :3, 0] = x * width[:, None]
    T[:, :3, 1] = y * width[:, None]
    T[:, :3, 2] = z * length[:, None]
    T[:, :3, 3] = np.where(mag[:, None] >= style.min_force, points, [[0.0, 0.0, -50.0]])
    T[:, 3, 3] = 1.0
    return T


def as_force_array(value: Any, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Split a force description into (points, forces), each (..., 3).

    Accepts an array whose last axis is 6 (``[px, py, pz, fx, fy, fz]``) or a pair
    ``(points, forces)``.

    Args:
        value: The description.
        name: Parameter name used in error messages.

    Returns:
        Application points [m] and forces [N], world frame.
    """
    if isinstance(value, tuple | list) and len(value) == 2:
        p = np.asarray(value[0], dtype=float)
        f = np.asarray(value[1], dtype=float)
    else:
        arr = np.asarray(value, dtype=float)
        if arr.shape[-1:] != (6,):
            raise ParameterError(name, arr.shape, "must be (..., 6) [point, force] or a pair")
        p, f = arr[..., :3], arr[..., 3:]
    if p.shape != f.shape or p.shape[-1:] != (3,):
        raise ParameterError(name, (p.shape, f.shape), "points and forces must both be (..., 3)")
    return p, f


DEFAULT_CAMERA_OFFSET = (1.8, 1.45, 0.4)
"""Camera position relative to its orbit target [m], world frame: front-left, slightly above."""

CAMERA_TARGET_HEIGHT = 0.6
"""Height of the camera's orbit target above the ground [m] (about a humanoid's hips)."""


def camera_commands(offset: Sequence[float] = DEFAULT_CAMERA_OFFSET) -> list[Command]:
    """Put the camera at ``offset`` [m] (world axes) from its orbit target, the viewer origin.

    Also hides Meshcat's own grid and origin axes (the scene draws its own grid on the
    ground; the "Grid" and "Axes" entries of the Meshcat menu turn them back on).
    """
    ox, oy, oz = (float(v) for v in offset)
    # Meshcat's camera frame is three.js' y-up world: (x, y, z)_world -> (x, z, -y).
    return [
        set_property(CAMERA_OBJECT_PATH, "position", [ox, oz, -oy]),
        set_property("/Grid", "visible", False),
        set_property("/Axes", "visible", False),
    ]
