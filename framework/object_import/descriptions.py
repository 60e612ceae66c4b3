"""Visual and collision geometry of an object's URDF or MuJoCo MJCF description.

Both give meshes in the description's frame (its one link, its one body) and units, one
per element: a URDF ``<collision>`` (a mesh element: one per ``o`` group of an OBJ),
an MJCF collision ``<geom>``. An object is one rigid body: several links or bodies are
refused.

MJCF: geoms of the worldbody and of one body (nested bodies are refused); ``box``,
``sphere``, ``cylinder``, ``capsule``, ``ellipsoid`` and ``mesh`` types, placed by
``pos`` and ``quat`` / ``euler`` (``<compiler angle eulerseq>``) / ``axisangle`` or by
``fromto``; ``<default>`` classes are applied. A geom is visual only when its ``contype``
and ``conaffinity`` are both 0 (MuJoCo Menagerie's ``visual`` class), else it collides.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from mantra.errors import MantraError, ValidationError
from mantra.object_import.geometry import _trimesh, load_mesh

Meshes = list[Any]  # trimesh.Trimesh, in the description's frame and units


def _apply(mesh: Any, T: np.ndarray) -> Any:
    m = mesh.copy()
    m.apply_transform(T)
    return m


# -- URDF -----------------------------------------------------------------------------------


def read_urdf(path: Path) -> tuple[Meshes, Meshes]:
    """``(visual meshes, collision parts)`` of a one-link URDF."""
    from mantra.kinematics.urdf_geometry import read_urdf_geometry, shape_mesh

    try:
        geom = read_urdf_geometry(path)
    except MantraError as exc:
        raise ValidationError(f"URDF {str(path)!r}: {' '.join(str(exc).split())}") from None
    links = [lk for lk in geom.links.values() if lk.collisions or lk.visuals]
    if len(links) != 1 or geom.joints and any(j.type != "fixed" for j in geom.joints):
        raise ValidationError(f"URDF {str(path)!r} has {len(geom.links)} links and "
                              f"{len(geom.joints)} joints; an object is one rigid link: merge "
                              "them into one link or remove the URDF from the folder")
    lk = links[0]

    def meshes(shapes: list[Any], split: bool) -> Meshes:
        out = []
        for s in shapes:
            if s.kind == "mesh" and split:
                S = np.diag([*s.scale, 1.0])
                out += [_apply(m, s.origin @ S) for m in load_mesh(s.filename, parts=True)]
            else:
                V, F = shape_mesh(s)
                out.append(_trimesh().Trimesh(V, F))
        return out

    return meshes(lk.visuals, False), meshes(lk.collisions, True)


# -- MJCF -----------------------------------------------------------------------------------


def _floats(s: str, n: int | None = None, what: str = "") -> np.ndarray:
    try:
        a = np.array([float(x) for x in s.split()])
    except ValueError:
        raise ValidationError(f"{what}: {s!r} is not a list of numbers") from None
    if n is not None and len(a) != n:
        raise ValidationError(f"{what}: expected {n} numbers, got {s!r}")
    return a


def _defaults(root: ET.Element) -> dict[str, dict[str, str]]:
    """Geom attributes per default class (``""``: the top default), nested classes
    inheriting from their parents."""
    out: dict[str, dict[str, str]] = {}

    def walk(el: ET.Element, inherited: dict[str, str], name: str) -> None:
        g = el.find("geom")
        attrs = {**inherited, **(g.attrib if g is not None else {})}
        out[name] = attrs
        for child in el.findall("default"):
            walk(child, attrs, child.get("class", name))

    for top in root.findall("default"):
        walk(top, {}, top.get("class", ""))
    return out


def _orientation(a: dict[str, str], angle_deg: bool, seq: str, what: str) -> np.ndarray:
    if "quat" in a:
        w, x, y, z = _floats(a["quat"], 4, what).tolist()
        return Rotation.from_quat([x, y, z, w]).as_matrix()
    if "euler" in a:
        e = _floats(a["euler"], 3, what)
        return Rotation.from_euler(seq, np.radians(e) if angle_deg else e).as_matrix()
    if "axisangle" in a:
        ax = _floats(a["axisangle"], 4, what)
        ang = math.radians(ax[3]) if angle_deg else ax[3]
        return Rotation.from_rotvec(ax[:3] / np.linalg.norm(ax[:3]) * ang).as_matrix()
    for k in ("xyaxes", "zaxis"):
        if k in a:
            raise ValidationError(f"{what}: orientation by '{k}' is not supported; give quat")
    return np.eye(3)


def _geom_mesh(a: dict[str, str], assets: dict[str, tuple[Path, np.ndarray]],
               angle_deg: bool, seq: str, what: str) -> Any:
    trimesh = _trimesh()
    kind = a.get("type", "sphere")
    size = _floats(a["size"], None, what) if "size" in a else None
    T = np.eye(4)
    if "fromto" in a:  # capsule/cylinder between two points
        p = _floats(a["fromto"], 6, what)
        a0, a1 = p[:3], p[3:]
        axis = a1 - a0
        length = float(np.linalg.norm(axis))
        R = Rotation.align_vectors([axis / length], [[0, 0, 1.0]])[0].as_matrix()
        T[:3, :3], T[:3, 3] = R, (a0 + a1) / 2
        half = length / 2
    else:
        T[:3, :3] = _orientation(a, angle_deg, seq, what)
        if "pos" in a:
            T[:3, 3] = _floats(a["pos"], 3, what)
        half = float(size[1]) if size is not None and len(size) > 1 else 0.0
    if kind == "mesh":
        name = a.get("mesh", "")
        if name not in assets:
            raise ValidationError(f"{what}: mesh {name!r} is not declared in <asset>")
        file, scale = assets[name]
        m = load_mesh(file)
        m.apply_transform(np.diag([*scale, 1.0]))
    elif size is None:
        raise ValidationError(f"{what}: a {kind} geom needs 'size'")
    elif kind == "box":
        m = trimesh.creation.box(extents=2 * size[:3])
    elif kind == "sphere":
        m = trimesh.creation.icosphere(subdivisions=3, radius=float(size[0]))
    elif kind == "ellipsoid":
        m = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
        m.apply_transform(np.diag([*size[:3], 1.0]))
    elif kind == "cylinder":
        m = trimesh.creation.cylinder(radius=float(size[0]), height=2 * half, sections=32)
    elif kind == "capsule":
        m = trimesh.creation.capsule(height=2 * half, radius=float(size[0]))
    else:
        raise ValidationError(f"{what}: geom type {kind!r} is not supported (box, sphere, "
                              "cylinder, capsule, ellipsoid, mesh)")
    m.apply_transform(T)
    return m


def read_mjcf(path: Path) -> tuple[Meshes, Meshes]:
    """``(visual meshes, collision parts)`` of a one-body MJCF (see the module docstring)."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ValidationError(f"MJCF {str(path)!r} cannot be read: {exc}") from None
    comp = root.find("compiler")
    comp_a = comp.attrib if comp is not None else {}
    angle_deg = comp_a.get("angle", "degree") == "degree"
    seq = comp_a.get("eulerseq", "xyz")
    meshdir = path.parent / comp_a.get("meshdir", "")
    defaults = _defaults(root)
    assets: dict[str, tuple[Path, np.ndarray]] = {}
    for m in root.iter("mesh"):
        if m.get("file"):
            f = meshdir / m.get("file", "")
            if not f.is_file():
                raise ValidationError(f"MJCF {str(path)!r}: mesh file {str(f)!r} does not exist")
            name = m.get("name") or Path(m.get("file", "")).stem
            scale = m.get("scale")
            assets[name] = (f, _floats(scale, 3, f"{path} mesh {name}") if scale
                            else np.ones(3))
    world = root.find("worldbody")
    if world is None:
        raise ValidationError(f"MJCF {str(path)!r} has no <worldbody>")
    bodies = world.findall("body")
    if len(bodies) > 1 or any(b.find("body") is not None for b in bodies):
        raise ValidationError(f"MJCF {str(path)!r} has several bodies; an object is one rigid "
                              "body: merge them or remove the MJCF from the folder")
    containers = [(world, np.eye(4), "")] + [
        (b, _body_pose(b, angle_deg, seq, str(path)), b.get("childclass", "")) for b in bodies]
    visual: Meshes = []
    collision: Meshes = []
    for el, T, childclass in containers:
        for i, g in enumerate(el.findall("geom")):
            cls = g.get("class", childclass)
            a = {**defaults.get("", {}), **defaults.get(cls, {}), **g.attrib}
            what = f"MJCF {path.name} geom #{i} ({a.get('name', a.get('type', 'sphere'))})"
            m = _geom_mesh(a, assets, angle_deg, seq, what)
            m.apply_transform(T)
            is_visual = a.get("contype", "1") == "0" and a.get("conaffinity", "1") == "0"
            (visual if is_visual else collision).append(m)
    if not visual and not collision:
        raise ValidationError(f"MJCF {str(path)!r} has no geoms")
    return visual, collision


def _body_pose(b: ET.Element, angle_deg: bool, seq: str, what: str) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = _orientation(b.attrib, angle_deg, seq, what)
    if "pos" in b.attrib:
        T[:3, 3] = _floats(b.attrib["pos"], 3, what)
    return T
