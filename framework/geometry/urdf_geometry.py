"""Read the geometry and joint limits of a URDF file, engine-independently.

The simulation backends use this to check a file before an engine sees it (missing
file, missing mesh, no collision geometry: clear errors instead of an engine crash) and
to build triangle meshes of every link for the depth camera (``scene_meshes``), so both
engines render exactly the same surfaces. Only the subset of URDF that describes
geometry, inertia and joint limits is read; ``package://`` paths are resolved relative
to the URDF's folder and its parents.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mantra.errors import BackendError


@dataclass(frozen=True)
class Shape:
    """One ``<visual>`` or ``<collision>`` element.

    ``kind`` is ``box`` (``size``), ``cylinder`` (``radius``, ``length``), ``sphere``
    (``radius``) or ``mesh`` (``filename``, ``scale``); ``origin`` is the 4x4 pose of
    the shape in its link frame.
    """

    kind: str
    origin: np.ndarray
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0
    length: float = 0.0
    filename: str = ""
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass
class LinkGeometry:
    name: str
    visuals: list[Shape] = field(default_factory=list)
    collisions: list[Shape] = field(default_factory=list)
    mass: float = 0.0
    com: tuple[float, float, float] = (0.0, 0.0, 0.0)  # inertial origin (scaled)


@dataclass(frozen=True)
class JointInfo:
    name: str
    type: str
    parent: str
    child: str
    lower: float
    upper: float
    effort: float
    velocity: float


@dataclass
class UrdfGeometry:
    """Links (in file order), movable joints (in file order) and the root link."""

    path: Path
    links: dict[str, LinkGeometry]
    joints: list[JointInfo]
    root: str

    @property
    def movable_joints(self) -> list[JointInfo]:
        return [j for j in self.joints if j.type in ("revolute", "prismatic", "continuous")]

    def has_collision(self) -> bool:
        return any(lk.collisions for lk in self.links.values())


def _floats(text: str | None, n: int, default: float = 0.0) -> tuple[float, ...]:
    if not text:
        return (default,) * n
    vals = [float(x) for x in text.split()]
    if len(vals) == 1 and n > 1:
        vals = vals * n
    if len(vals) != n:
        raise ValueError(f"expected {n} numbers, got {text!r}")
    return tuple(vals)


def _origin(el: ET.Element | None) -> np.ndarray:
    from scipy.spatial.transform import Rotation

    T = np.eye(4)
    if el is None:
        return T
    T[:3, 3] = _floats(el.get("xyz"), 3)
    T[:3, :3] = Rotation.from_euler("xyz", _floats(el.get("rpy"), 3)).as_matrix()
    return T


def _resolve_mesh(filename: str, urdf_dir: Path) -> str:
    name = filename
    if name.startswith("file://"):
        name = name[len("file://"):]
    if name.startswith("package://"):
        rel = name[len("package://"):]
        # package://<pkg>/<rest>: try <rest> and <pkg>/<rest> relative to the URDF and parents
        parts = Path(rel).parts
        for base in [urdf_dir, *urdf_dir.parents][:4]:
            for cand in (base / Path(*parts[1:]) if len(parts) > 1 else None, base / rel):
                if cand is not None and cand.is_file():
                    return str(cand)
        return str(urdf_dir / rel)
    p = Path(name)
    return str(p if p.is_absolute() else urdf_dir / p)


def _shape(el: ET.Element, urdf_dir: Path, scale: float) -> Shape | None:
    geom = el.find("geometry")
    if geom is None or len(geom) == 0:
        return None
    g = geom[0]
    T = _origin(el.find("origin"))
    T[:3, 3] *= scale
    if g.tag == "box":
        sx, sy, sz = _floats(g.get("size"), 3)
        return Shape("box", T, size=(sx * scale, sy * scale, sz * scale))
    if g.tag == "cylinder":
        return Shape("cylinder", T, radius=float(g.get("radius", 0)) * scale,
                     length=float(g.get("length", 0)) * scale)
    if g.tag == "sphere":
        return Shape("sphere", T, radius=float(g.get("radius", 0)) * scale)
    if g.tag == "mesh":
        fname = _resolve_mesh(g.get("filename", ""), urdf_dir)
        s = _floats(g.get("scale"), 3, 1.0)
        return Shape("mesh", T, filename=fname, scale=(s[0] * scale, s[1] * scale, s[2] * scale))
    return None


def read_urdf_geometry(path: str | Path, scale: float = 1.0) -> UrdfGeometry:
    """Parse ``path`` into links with their shapes (scaled by ``scale``) and joints.

    Raises
    ------
    BackendError
        If the file does not exist, is not a URDF, or a mesh it names is missing.
    """
    p = Path(path)
    if not p.is_file():
        raise BackendError(
            f"object/hand file {str(p)!r} does not exist; give the path of an existing URDF "
            f"or mesh file (relative paths are taken from the current directory)"
        )
    try:
        root = ET.parse(p).getroot()
    except ET.ParseError as exc:
        raise BackendError(f"{str(p)!r} is not a valid URDF (XML error: {exc})") from None
    if root.tag != "robot":
        raise BackendError(f"{str(p)!r} is not a URDF: root element is <{root.tag}>, not <robot>")
    links: dict[str, LinkGeometry] = {}
    for el in root.findall("link"):
        lk = LinkGeometry(el.get("name", ""))
        for v in el.findall("visual"):
            s = _shape(v, p.parent, scale)
            if s is not None:
                lk.visuals.append(s)
        for c in el.findall("collision"):
            s = _shape(c, p.parent, scale)
            if s is not None:
                lk.collisions.append(s)
        m = el.find("inertial/mass")
        lk.mass = float(m.get("value", 0)) if m is not None else 0.0
        io = el.find("inertial/origin")
        if io is not None:
            xyz = _floats(io.get("xyz"), 3)
            lk.com = (xyz[0] * scale, xyz[1] * scale, xyz[2] * scale)
        links[lk.name] = lk
    joints = []
    children = set()
    for el in root.findall("joint"):
        lim = el.find("limit")
        jtype = el.get("type", "fixed")
        lo, hi = (-math.inf, math.inf) if jtype == "continuous" else (0.0, 0.0)
        effort, vel = math.inf, math.inf
        if lim is not None:
            if jtype != "continuous":
                lo, hi = float(lim.get("lower", 0)), float(lim.get("upper", 0))
            effort = float(lim.get("effort", math.inf))
            vel = float(lim.get("velocity", math.inf))
        if jtype == "prismatic":
            lo, hi = lo * scale, hi * scale
        parent = el.find("parent").get("link", "")  # type: ignore[union-attr]
        child = el.find("child").get("link", "")  # type: ignore[union-attr]
        children.add(child)
        joints.append(JointInfo(el.get("name", ""), jtype, parent, child, lo, hi, effort, vel))
    roots = [n for n in links if n not in children]
    if len(roots) != 1:
        raise BackendError(f"{str(p)!r} must have exactly one root link; found {roots}")
    for lk in links.values():
        for s in lk.visuals + lk.collisions:
            if s.kind == "mesh" and not Path(s.filename).is_file():
                raise BackendError(
                    f"mesh {s.filename!r} named by link {lk.name!r} of {str(p)!r} does not exist"
                )
    return UrdfGeometry(p, links, joints, roots[0])


def shape_mesh(shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """Triangle mesh of ``shape`` in its link frame: vertices (V, 3), triangles (F, 3)."""
    import trimesh

    if shape.kind == "box":
        m = trimesh.creation.box(extents=shape.size)
    elif shape.kind == "cylinder":
        m = trimesh.creation.cylinder(radius=shape.radius, height=shape.length, sections=32)
    elif shape.kind == "sphere":
        m = trimesh.creation.icosphere(subdivisions=3, radius=shape.radius)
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
    from mantra.geometry.se3 import transform_points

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
        for m in link.iter("mesh"):
            m.set("filename", _resolve_mesh(m.get("filename", ""), src.parent))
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
