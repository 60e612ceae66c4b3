"""Link geometry and joint limits of a URDF file, engine-independently.

The simulation backends use this to check a file before an engine sees it (missing
file, missing mesh, no collision geometry: clear errors instead of an engine crash) and
to build triangle meshes of every link for the depth camera (``scene_meshes``), so both
engines render exactly the same surfaces. The file is parsed by the one URDF parser,
:func:`mantra.kinematics.urdf.parse_urdf` (with its visual elements and ``package://``
resolution); this module scales that model and turns its shapes into triangle meshes.
"""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import TypeAlias

import numpy as np

from mantra.errors import BackendError, KinematicsError
from mantra.geometry.se3 import transform_points
from mantra.kinematics.urdf import Geometry, Joint, Link, parse_urdf, resolve_package_uri

#: one ``<visual>`` or ``<collision>`` element (the kinematics parser's :class:`Geometry`)
Shape: TypeAlias = Geometry
#: a link with its visual/collision shapes, mass and centre of mass
LinkGeometry: TypeAlias = Link
#: a joint with its limits
JointInfo: TypeAlias = Joint


@dataclass
class UrdfGeometry:
    """Links (by name, in file order), joints (in file order) and the root link."""

    path: Path
    links: dict[str, Link]
    joints: list[Joint]
    root: str

    @property
    def movable_joints(self) -> list[Joint]:
        return [j for j in self.joints if j.type in ("revolute", "prismatic", "continuous")]

    def has_collision(self) -> bool:
        return any(lk.collisions for lk in self.links.values())


def _scaled_shape(g: Geometry, s: float) -> Geometry:
    origin = g.origin.copy()
    origin[:3, 3] *= s
    return dataclasses.replace(
        g, origin=origin, size=(g.size[0] * s, g.size[1] * s, g.size[2] * s),
        radius=g.radius * s, length=g.length * s,
        scale=(g.scale[0] * s, g.scale[1] * s, g.scale[2] * s) if g.kind == "mesh" else g.scale)


def _scaled_link(lk: Link, s: float) -> Link:
    return dataclasses.replace(
        lk, collisions=[_scaled_shape(g, s) for g in lk.collisions],
        visuals=[_scaled_shape(g, s) for g in lk.visuals],
        com=(lk.com[0] * s, lk.com[1] * s, lk.com[2] * s))


def _scaled_joint(j: Joint, s: float) -> Joint:
    origin = j.origin.copy()
    origin[:3, 3] *= s
    if j.type == "prismatic":
        return dataclasses.replace(j, origin=origin, lower=j.lower * s, upper=j.upper * s)
    return dataclasses.replace(j, origin=origin)


def read_urdf_geometry(path: str | Path, scale: float = 1.0) -> UrdfGeometry:
    """Parse ``path`` into links with their shapes (scaled by ``scale``) and joints.

    Raises
    ------
    BackendError
        If the file does not exist, is not a valid URDF, or a mesh it names is missing.
    """
    p = Path(path)
    if not p.is_file():
        raise BackendError(
            f"object/hand file {str(p)!r} does not exist; give the path of an existing URDF "
            f"or mesh file (relative paths are taken from the current directory)"
        )
    try:
        model = parse_urdf(p, visuals=True)
    except KinematicsError as exc:
        raise BackendError(f"{str(p)!r} is not a valid URDF: {exc}") from None
    links = {lk.name: _scaled_link(lk, scale) for lk in model.links}
    joints = [_scaled_joint(j, scale) for j in model.joints]
    return UrdfGeometry(p, links, joints, model.root)


def shape_mesh(shape: Geometry) -> tuple[np.ndarray, np.ndarray]:
    """Triangle mesh of ``shape`` in its link frame: vertices (V, 3), triangles (F, 3)."""
    import trimesh

    if shape.kind == "box":
        m = trimesh.creation.box(extents=shape.size)
    elif shape.kind == "cylinder":
        m = trimesh.creation.cylinder(radius=shape.radius, height=shape.length, sections=32)
    elif shape.kind == "sphere":
        m = trimesh.creation.icosphere(subdivisions=3, radius=shape.radius)
    elif shape.kind == "capsule":  # length between the two hemisphere centres, along z
        m = trimesh.creation.capsule(height=shape.length, radius=shape.radius)
    else:
        m = _load_mesh_file(shape.filename)
        m = m.copy()
        m.apply_scale(np.asarray(shape.scale))
    V = np.asarray(m.vertices, dtype=float) @ shape.origin[:3, :3].T + shape.origin[:3, 3]
    return V, np.asarray(m.faces, dtype=np.int64)


def obj_part_count(filename: str) -> int:
    """Number of ``o`` groups of a Wavefront ``.obj`` (1 for other formats).

    PyBullet collides each group of an ``.obj`` as its own convex hull (V-HACD
    decompositions are stored this way); other engines need to be told.
    """
    if not filename.lower().endswith(".obj"):
        return 1
    with open(filename, errors="replace") as f:
        return max(1, sum(1 for line in f if line.startswith("o ")))


_MESH_CACHE: dict[str, object] = {}


def _load_mesh_file(filename: str):
    import trimesh

    if filename not in _MESH_CACHE:
        m = trimesh.load(filename, force="mesh", process=False)
        if not isinstance(m, trimesh.Trimesh) or len(m.faces) == 0:
            raise BackendError(f"mesh file {filename!r} holds no triangles")
        _MESH_CACHE[filename] = m
    return _MESH_CACHE[filename]


def link_meshes(geom: UrdfGeometry, collision: bool = False) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """One merged mesh per link (visual shapes, or collision shapes if ``collision``).

    Links without shapes are left out. Returns ``{link: (V (n, 3), F (m, 3))}`` in the
    link frame.
    """
    out = {}
    for name, lk in geom.links.items():
        shapes = lk.collisions if collision else (lk.visuals or lk.collisions)
        if not shapes:
            continue
        Vs, Fs, off = [], [], 0
        for s in shapes:
            V, F = shape_mesh(s)
            Vs.append(V)
            Fs.append(F + off)
            off += len(V)
        out[name] = (np.concatenate(Vs), np.concatenate(Fs))
    return out


def hull_inertia(V: np.ndarray, mass: float) -> tuple[np.ndarray, np.ndarray]:
    """Centre of mass (3,) and principal-axis-free inertia diagonal (3,) of the convex
    hull of ``V`` with total ``mass`` (uniform density), in the frame of ``V``.

    Engines collide meshes through their convex hull, so the hull is the body they see.
    """
    import trimesh

    hull = trimesh.convex.convex_hull(np.asarray(V, dtype=float))
    if hull.volume <= 1e-12:
        raise BackendError("object geometry has zero volume; cannot compute its inertia")
    hull.density = mass / hull.volume
    inertia = np.asarray(hull.moment_inertia)
    return np.asarray(hull.center_mass, dtype=float), np.clip(np.diag(inertia), 1e-9, None)


def transform_mesh(pose: np.ndarray, V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mesh ``(V, F)`` moved by ``pose`` (7,)."""
    return transform_points(np.asarray(pose, dtype=float), V), F


def table_mesh(half_extent: float, thickness: float = 0.05) -> tuple[np.ndarray, np.ndarray]:
    """Box mesh of a square table whose top is ``z = 0`` (in its own frame)."""
    s = Shape("box", np.eye(4), size=(2 * half_extent, 2 * half_extent, thickness))
    V, F = shape_mesh(s)
    return V - np.array([0.0, 0.0, thickness / 2]), F


def cylinder_mesh(radius: float, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Cylinder along z centred at the origin."""
    return shape_mesh(Shape("cylinder", np.eye(4), radius=radius, length=length))


def mesh_object_urdf(mesh_path: str | Path, cache_dir: str | Path | None = None) -> Path:
    """A one-link URDF using ``mesh_path`` as visual and collision geometry.

    Written once into ``cache_dir`` (default ``$MANTRA_CACHE`` or ``~/.cache/mantra``)
    under a name derived from the mesh path, so loading a mesh object goes through the
    same URDF path in every engine.
    """
    import hashlib
    import os

    mesh = Path(mesh_path).resolve()
    if not mesh.is_file():
        raise BackendError(f"mesh file {str(mesh)!r} does not exist")
    base = Path(cache_dir or os.environ.get("MANTRA_CACHE") or Path.home() / ".cache" / "mantra")
    out_dir = base / "mesh_urdfs"
    out_dir.mkdir(parents=True, exist_ok=True)
    key = hashlib.sha1(str(mesh).encode()).hexdigest()[:12]
    out = out_dir / f"{mesh.stem}_{key}.urdf"
    geom = f'<geometry><mesh filename="{mesh}" scale="1 1 1"/></geometry>'
    text = (
        f'<?xml version="1.0"?>\n<robot name="{mesh.stem}">\n  <link name="{mesh.stem}">\n'
        '    <inertial><origin xyz="0 0 0"/><mass value="0.1"/>'
        '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>\n'
        f"    <visual>{geom}</visual>\n    <collision>{geom}</collision>\n  </link>\n</robot>\n"
    )
    if not out.is_file() or out.read_text() != text:
        tmp = out.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(text)
        tmp.replace(out)
    return out


def collision_only_urdf(path: str | Path, cache_dir: str | Path | None = None) -> Path:
    """A copy of the URDF at ``path`` without ``<visual>`` and ``<mimic>`` elements and
    with absolute mesh paths, written into the cache.

    For engines whose URDF loader needs a rendering device to build visuals (SAPIEN
    without Vulkan); mantra renders depth from its own meshes, so nothing is lost.
    """
    import hashlib
    import os

    src = Path(path).resolve()
    read_urdf_geometry(src)  # clear errors for a missing file or missing meshes
    root = ET.parse(src).getroot()
    for link in root.findall("link"):
        for v in link.findall("visual"):
            link.remove(v)
    # mantra drives every joint explicitly (q has no hidden coupling, like pybullet,
    # which ignores <mimic>); SAPIEN turns mimic tags into constraints that fight the
    # joint drives and blow up (DLR/HIT II), so they are dropped
    for joint in root.findall("joint"):
        for m in joint.findall("mimic"):
            joint.remove(m)
    for m in root.iter("mesh"):
        m.set("filename", resolve_package_uri(m.get("filename", ""), src.parent))
    text = ET.tostring(root, encoding="unicode")
    base = Path(cache_dir or os.environ.get("MANTRA_CACHE") or Path.home() / ".cache" / "mantra")
    out_dir = base / "collision_urdfs"
    out_dir.mkdir(parents=True, exist_ok=True)
    key = hashlib.sha1((str(src) + text).encode()).hexdigest()[:12]
    out = out_dir / f"{src.stem}_{key}.urdf"
    if not out.is_file():
        tmp = out.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(text)
        tmp.replace(out)
    return out
