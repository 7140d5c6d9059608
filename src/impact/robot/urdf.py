"""pybullet_data's `franka_panda/panda.urdf`: its joints and each link's collision hulls.

Read with `xml.etree.ElementTree` from the installed pybullet_data package (found by
`importlib`, without loading PyBullet). Each collision mesh becomes its convex hull, as
PyBullet makes of a `.obj` with one object in it (every Panda collision mesh has one); all
but link 6's are convex already. Frames are the URDF's link frames, which are the frames
PyBullet's `getLinkState` reports as the world link frame (index 4 and 5), not the inertial
frames its collision shape data is relative to.
"""

from __future__ import annotations

import importlib.util
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import trimesh

PANDA_URDF = "franka_panda/panda.urdf"
BASE_LINK = "panda_link0"
# PyBullet grows every URDF collision shape by this margin [m] (gUrdfDefaultCollisionMargin):
# rays and contacts meet the hull this far out.
COLLISION_MARGIN_M = 0.001


def shipped_data_file(name: str) -> Path:
    """A file shipped in the installed pybullet_data package, by its path inside it (found
    without importing anything of PyBullet, which only `sim/` does)."""
    spec = importlib.util.find_spec("pybullet_data")
    if spec is None or not spec.submodule_search_locations:
        raise FileNotFoundError("pybullet_data is not installed; reinstall pybullet")
    path = Path(next(iter(spec.submodule_search_locations))) / name
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing; reinstall pybullet to restore pybullet_data")
    return path


@dataclass(frozen=True, eq=False)
class Joint:
    """One URDF joint. `origin` (4, 4) maps the child's frame at q = 0 into the parent's;
    `axis` (3,) is the unit axis in the child's frame; limits in rad (revolute) or m
    (prismatic), ±inf where the URDF gives none (fixed joints)."""

    name: str
    kind: str  # "revolute", "prismatic" or "fixed"
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float


@dataclass(frozen=True, eq=False)
class Hull:
    """The convex hull of one collision mesh, in its link's frame [m]: `vertices` (V, 3) and
    `faces` (F, 3) vertex indices, outward-wound."""

    link: str
    mesh: str  # file name, for messages
    vertices: np.ndarray
    faces: np.ndarray


@dataclass(frozen=True, eq=False)
class Urdf:
    """The parsed robot: joints in an order where every parent comes before its child."""

    joints: tuple[Joint, ...]
    hulls: tuple[Hull, ...]

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f"no joint {name!r} in the URDF")

    def link_hulls(self, link: str) -> tuple[Hull, ...]:
        """The collision hulls of one link (empty for links without collision geometry)."""
        return tuple(h for h in self.hulls if h.link == link)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """(3, 3) rotation of URDF fixed-axis roll-pitch-yaw: Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _floats(text: str | None, default: tuple[float, ...]) -> tuple[float, ...]:
    return default if text is None else tuple(float(v) for v in text.split())


def _origin(element: ET.Element | None) -> np.ndarray:
    """(4, 4) transform of an `<origin xyz rpy>` element (identity where absent)."""
    t = np.eye(4)
    if element is not None:
        t[:3, :3] = rpy_matrix(*_floats(element.get("rpy"), (0.0, 0.0, 0.0)))
        t[:3, 3] = _floats(element.get("xyz"), (0.0, 0.0, 0.0))
    return t


def _joint(element: ET.Element) -> Joint:
    axis = np.array(_floats(_attr(element, "axis", "xyz"), (1.0, 0.0, 0.0)))
    norm = np.linalg.norm(axis)
    limit = element.find("limit")
    kind = element.get("type", "")
    movable = kind in ("revolute", "prismatic")
    lower = float(limit.get("lower", 0.0)) if movable and limit is not None else -math.inf
    upper = float(limit.get("upper", 0.0)) if movable and limit is not None else math.inf
    return Joint(
        name=element.get("name", ""),
        kind=kind,
        parent=element.find("parent").get("link"),
        child=element.find("child").get("link"),
        origin=_origin(element.find("origin")),
        axis=axis / norm if norm > 0 else axis,
        lower=lower,
        upper=upper,
    )


def _attr(element: ET.Element, child: str, name: str) -> str | None:
    found = element.find(child)
    return None if found is None else found.get(name)


def _parent_first(joints: list[Joint]) -> tuple[Joint, ...]:
    """Joints sorted so that each joint's parent link is placed before it is used."""
    placed, ordered, pending = {BASE_LINK}, [], list(joints)
    while pending:
        ready = [j for j in pending if j.parent in placed]
        if not ready:
            raise ValueError(f"joints not connected to {BASE_LINK}: {[j.name for j in pending]}")
        for j in ready:
            ordered.append(j)
            placed.add(j.child)
            pending.remove(j)
    return tuple(ordered)


def _mesh_path(urdf: Path, filename: str) -> Path:
    # PyBullet resolves "package://" by dropping it and looking next to the URDF.
    return urdf.parent / filename.removeprefix("package://")


def _hull(link: str, urdf: Path, collision: ET.Element) -> Hull:
    mesh = collision.find("geometry/mesh")
    path = _mesh_path(urdf, mesh.get("filename"))
    scale = np.array(_floats(mesh.get("scale"), (1.0, 1.0, 1.0)))
    loaded = trimesh.load(path, force="mesh")
    hull = trimesh.Trimesh(loaded.vertices * scale).convex_hull
    t = _origin(collision.find("origin"))
    vertices = hull.vertices @ t[:3, :3].T + t[:3, 3]
    return Hull(link, path.name, np.ascontiguousarray(vertices), np.asarray(hull.faces))


@lru_cache(maxsize=1)
def panda_urdf() -> Urdf:
    """The parsed Panda URDF with its collision hulls (parsed and loaded once)."""
    path = shipped_data_file(PANDA_URDF)
    root = ET.parse(path).getroot()
    joints = _parent_first([_joint(e) for e in root.iter("joint")])
    hulls = tuple(
        _hull(link.get("name"), path, collision)
        for link in root.iter("link")
        for collision in link.findall("collision")
        if collision.find("geometry/mesh") is not None
    )
    return Urdf(joints, hulls)
