"""URDF parsing and writing as free functions (xml.etree; no yourdfpy needed).

:func:`parse_urdf` reads links, joints (origins, axes, limits, mimic) and collision
geometry (box, cylinder, sphere, capsule, mesh) into a plain :class:`URDFModel`;
:class:`mantra.kinematics.tree.KinematicTree` is built from it. :func:`write_urdf` writes a
model back out (used for the round-trip conformance check). Every problem is a
:class:`~mantra.errors.KinematicsError` naming the file, the element and the fix.
"""

from __future__ import annotations

import math
import os
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mantra.errors import KinematicsError

#: joint types we model; ``floating``/``planar`` joints are rejected with a clear error
MOVABLE_TYPES = ("revolute", "continuous", "prismatic")
JOINT_TYPES = MOVABLE_TYPES + ("fixed",)


@dataclass
class Geometry:
    """One collision element of a link, in the link frame.

    ``kind`` is ``box`` (``size`` = 3 edge lengths), ``cylinder``/``capsule``
    (``radius``, ``length`` along the element's z), ``sphere`` (``radius``) or ``mesh``
    (``filename`` resolved to an absolute path, ``scale``). ``origin`` is a 4x4 transform.
    """

    kind: str
    origin: np.ndarray
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius: float = 0.0
    length: float = 0.0
    filename: str = ""
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass
class Link:
    name: str
    collisions: list[Geometry] = field(default_factory=list)


@dataclass
class Joint:
    """A URDF joint. ``origin`` is the 4x4 parent-link -> joint-frame transform."""

    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray
    axis: np.ndarray
    lower: float = -math.inf
    upper: float = math.inf
    effort: float = 0.0
    velocity: float = 0.0
    mimic_joint: str | None = None
    mimic_multiplier: float = 1.0
    mimic_offset: float = 0.0


@dataclass
class URDFModel:
    """Robot description: links and joints as read from a URDF file."""

    name: str
    links: list[Link]
    joints: list[Joint]
    path: str = ""
    header: str = ""

    def link(self, name: str) -> Link:
        for lk in self.links:
            if lk.name == name:
                return lk
        raise KinematicsError(
            f"unknown link {name!r} in robot {self.name!r}; known links: "
            f"{', '.join(lk.name for lk in self.links)}"
        )


# -- transforms ----------------------------------------------------------------------


def rpy_to_matrix(rpy: np.ndarray) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw to a 3x3 rotation, ``R = Rz(y) Ry(p) Rx(r)``."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def matrix_to_rpy(R: np.ndarray) -> np.ndarray:
    """Inverse of :func:`rpy_to_matrix` (pitch in [-pi/2, pi/2])."""
    sp = -float(R[2, 0])
    sp = max(-1.0, min(1.0, sp))
    p = math.asin(sp)
    if abs(sp) < 1.0 - 1e-12:
        r = math.atan2(R[2, 1], R[2, 2])
        y = math.atan2(R[1, 0], R[0, 0])
    else:  # gimbal lock: put everything in yaw
        r = 0.0
        y = math.atan2(-R[0, 1], R[1, 1])
    return np.array([r, p, y])


def origin_matrix(xyz: np.ndarray, rpy: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rpy_to_matrix(rpy)
    T[:3, 3] = xyz
    return T


# -- parsing -------------------------------------------------------------------------


def resolve_package_uri(uri: str, base_dir: str | os.PathLike[str],
                        package_dirs: dict[str, str] | None = None) -> str:
    """Absolute path of a mesh ``filename`` attribute.

    ``package://pkg/rest`` resolves through ``package_dirs[pkg]``, else through the
    ``ROS_PACKAGE_PATH`` directories, else by walking up from the URDF's folder to a
    directory named ``pkg`` (or whose child is ``pkg``); ``file://`` and relative paths
    resolve against the URDF's folder.
    """
    base = Path(base_dir)
    if uri.startswith("package://"):
        rest = uri[len("package://"):]
        pkg, _, sub = rest.partition("/")
        candidates: list[Path] = []
        if package_dirs and pkg in package_dirs:
            candidates.append(Path(package_dirs[pkg]) / sub)
        for root in filter(None, os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep)):
            candidates.append(Path(root) / pkg / sub)
        for parent in [base, *base.parents]:
            if parent.name == pkg:
                candidates.append(parent / sub)
            candidates.append(parent / pkg / sub)
        candidates.append(base / sub)
        for c in candidates:
            if c.exists():
                return str(c.resolve())
        return str(candidates[0] if candidates else base / sub)
    if uri.startswith("file://"):
        uri = uri[len("file://"):]
    p = Path(uri)
    return str(p if p.is_absolute() else (base / p).resolve())


def _floats(text: str | None, n: int, default: tuple[float, ...], where: str) -> np.ndarray:
    if text is None:
        return np.array(default, dtype=float)
    try:
        vals = np.array([float(v) for v in text.split()], dtype=float)
    except ValueError:
        raise KinematicsError(f"{where}: expected {n} numbers, got {text!r}") from None
    if vals.shape != (n,) or not np.all(np.isfinite(vals)):
        raise KinematicsError(f"{where}: expected {n} finite numbers, got {text!r}")
    return vals


def _origin(el: ET.Element | None, where: str) -> np.ndarray:
    if el is None:
        return np.eye(4)
    xyz = _floats(el.get("xyz"), 3, (0.0, 0.0, 0.0), f"{where} <origin xyz>")
    rpy = _floats(el.get("rpy"), 3, (0.0, 0.0, 0.0), f"{where} <origin rpy>")
    return origin_matrix(xyz, rpy)


def _attr_float(el: ET.Element, key: str, where: str, default: float | None = None) -> float:
    v = el.get(key)
    if v is None:
        if default is None:
            raise KinematicsError(f"{where}: missing attribute {key!r}")
        return default
    try:
        out = float(v)
    except ValueError:
        raise KinematicsError(f"{where}: attribute {key}={v!r} is not a number") from None
    if math.isnan(out):
        raise KinematicsError(f"{where}: attribute {key} is NaN")
    return out


def _geometry(col: ET.Element, where: str, base_dir: Path, package_dirs: dict[str, str] | None,
              mesh_policy: str) -> Geometry | None:
    origin = _origin(col.find("origin"), where)
    geom = col.find("geometry")
    if geom is None or len(geom) == 0:
        raise KinematicsError(f"{where}: <collision> without a <geometry> child; add a "
                              f"<box>, <cylinder>, <sphere> or <mesh>")
    g = geom[0]
    if g.tag == "box":
        size = _floats(g.get("size"), 3, (0, 0, 0), f"{where} <box size>")
        if np.any(size <= 0):
            raise KinematicsError(f"{where}: box size must be > 0, got {g.get('size')!r}")
        return Geometry("box", origin, size=(float(size[0]), float(size[1]), float(size[2])))
    if g.tag in ("cylinder", "capsule"):
        r = _attr_float(g, "radius", f"{where} <{g.tag}>")
        ln = _attr_float(g, "length", f"{where} <{g.tag}>")
        if r <= 0 or ln <= 0:
            raise KinematicsError(f"{where}: {g.tag} radius and length must be > 0")
        return Geometry(g.tag, origin, radius=r, length=ln)
    if g.tag == "sphere":
        r = _attr_float(g, "radius", f"{where} <sphere>")
        if r <= 0:
            raise KinematicsError(f"{where}: sphere radius must be > 0, got {r}")
        return Geometry("sphere", origin, radius=r)
    if g.tag == "mesh":
        fn = g.get("filename")
        if not fn:
            raise KinematicsError(f"{where}: <mesh> without a filename attribute")
        path = resolve_package_uri(fn, base_dir, package_dirs)
        scale = _floats(g.get("scale"), 3, (1.0, 1.0, 1.0), f"{where} <mesh scale>")
        if not os.path.exists(path):
            msg = (f"{where}: mesh file {fn!r} not found (looked for {path}); install the "
                   f"meshes, pass package_dirs for package:// URIs, or parse with "
                   f"mesh_policy='ignore'")
            if mesh_policy == "error":
                raise KinematicsError(msg)
            if mesh_policy == "warn":
                warnings.warn(msg + " -- dropping this collision element", stacklevel=4)
            return None
        return Geometry("mesh", origin, filename=path,
                        scale=(float(scale[0]), float(scale[1]), float(scale[2])))
    raise KinematicsError(f"{where}: unsupported geometry <{g.tag}>; use box, cylinder, "
                          f"capsule, sphere or mesh")


def parse_urdf_string(text: str, path: str = "<string>", *,
                      package_dirs: dict[str, str] | None = None,
                      mesh_policy: str = "error") -> URDFModel:
    """Parse URDF XML text; ``path`` is used for messages and relative mesh paths.

    Parameters
    ----------
    mesh_policy : {"error", "warn", "ignore"}, default "error"
        What to do with a collision mesh whose file does not exist.
    """
    if mesh_policy not in ("error", "warn", "ignore"):
        raise KinematicsError(f"mesh_policy must be 'error', 'warn' or 'ignore'; got {mesh_policy!r}")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise KinematicsError(f"malformed URDF {path}: XML parse error: {exc}; fix the XML "
                              f"syntax") from None
    if root.tag != "robot":
        raise KinematicsError(f"malformed URDF {path}: root element is <{root.tag}>, "
                              f"expected <robot>")
    base_dir = Path(path).parent if path != "<string>" else Path.cwd()
    header = ""
    stripped = text.lstrip()
    if stripped.startswith("<?xml"):
        stripped = stripped[stripped.find("?>") + 2:].lstrip()
    if stripped.startswith("<!--"):
        header = stripped[4:stripped.find("-->")].strip("\n")

    links: list[Link] = []
    seen: set[str] = set()
    for el in root.findall("link"):
        name = el.get("name")
        if not name:
            raise KinematicsError(f"malformed URDF {path}: a <link> has no name")
        if name in seen:
            raise KinematicsError(f"malformed URDF {path}: duplicate link {name!r}")
        seen.add(name)
        cols = []
        for i, col in enumerate(el.findall("collision")):
            g = _geometry(col, f"URDF {path}, link {name!r}, collision {i}", base_dir,
                          package_dirs, mesh_policy)
            if g is not None:
                cols.append(g)
        links.append(Link(name, cols))
    if not links:
        raise KinematicsError(f"malformed URDF {path}: no <link> elements")

    joints: list[Joint] = []
    jseen: set[str] = set()
    for el in root.findall("joint"):
        name = el.get("name")
        where = f"URDF {path}, joint {name!r}"
        if not name:
            raise KinematicsError(f"malformed URDF {path}: a <joint> has no name")
        if name in jseen:
            raise KinematicsError(f"malformed URDF {path}: duplicate joint {name!r}")
        jseen.add(name)
        jtype = el.get("type", "")
        if jtype not in JOINT_TYPES:
            raise KinematicsError(f"{where}: unsupported joint type {jtype!r}; supported: "
                                  f"{', '.join(JOINT_TYPES)}")
        p, c = el.find("parent"), el.find("child")
        if p is None or c is None or not p.get("link") or not c.get("link"):
            raise KinematicsError(f"{where}: needs <parent link=.../> and <child link=.../>")
        parent, child = p.get("link", ""), c.get("link", "")
        for lk in (parent, child):
            if lk not in seen:
                raise KinematicsError(f"{where}: refers to undefined link {lk!r}")
        origin = _origin(el.find("origin"), where)
        axis_el = el.find("axis")
        axis = _floats(axis_el.get("xyz") if axis_el is not None else None,
                       3, (1.0, 0.0, 0.0), f"{where} <axis xyz>")
        n = float(np.linalg.norm(axis))
        if jtype != "fixed" and n < 1e-12:
            raise KinematicsError(f"{where}: joint axis is zero; give a non-zero <axis xyz>")
        axis = axis / n if n > 0 else axis
        lower, upper, effort, velocity = -math.inf, math.inf, 0.0, 0.0
        lim = el.find("limit")
        if jtype in ("revolute", "prismatic"):
            if lim is None:
                raise KinematicsError(f"{where}: a {jtype} joint needs a <limit lower= upper=>")
            lower = _attr_float(lim, "lower", where, 0.0)
            upper = _attr_float(lim, "upper", where, 0.0)
            if lower > upper:
                raise KinematicsError(f"{where}: inverted joint limits lower={lower} > "
                                      f"upper={upper}; swap them")
        if lim is not None:
            effort = _attr_float(lim, "effort", where, 0.0)
            velocity = _attr_float(lim, "velocity", where, 0.0)
        j = Joint(name, jtype, parent, child, origin, axis, lower, upper, effort, velocity)
        mim = el.find("mimic")
        if mim is not None:
            j.mimic_joint = mim.get("joint")
            j.mimic_multiplier = _attr_float(mim, "multiplier", where, 1.0)
            j.mimic_offset = _attr_float(mim, "offset", where, 0.0)
        joints.append(j)

    names = {j.name for j in joints}
    for j in joints:
        if j.mimic_joint is not None and j.mimic_joint not in names:
            raise KinematicsError(f"URDF {path}, joint {j.name!r}: mimics unknown joint "
                                  f"{j.mimic_joint!r}")
    children = [j.child for j in joints]
    dup = {c for c in children if children.count(c) > 1}
    if dup:
        raise KinematicsError(f"malformed URDF {path}: link(s) {sorted(dup)} have more than "
                              f"one parent joint; a URDF must be a tree")
    roots = [lk.name for lk in links if lk.name not in set(children)]
    if len(roots) != 1:
        raise KinematicsError(f"malformed URDF {path}: expected exactly one root link, found "
                              f"{roots or 'none (the joints form a cycle)'}")
    return URDFModel(root.get("name", ""), links, joints, path, header)


def parse_urdf(path: str | os.PathLike[str], *, package_dirs: dict[str, str] | None = None,
               mesh_policy: str = "error") -> URDFModel:
    """Parse the URDF file at ``path`` (see :func:`parse_urdf_string`)."""
    p = Path(path)
    if not p.is_file():
        raise KinematicsError(f"URDF file {str(p)!r} does not exist")
    return parse_urdf_string(p.read_text(), str(p.resolve()), package_dirs=package_dirs,
                             mesh_policy=mesh_policy)


# -- writing -------------------------------------------------------------------------


def _fmt(v: np.ndarray | tuple[float, ...]) -> str:
    return " ".join(repr(float(x)) for x in v)


def _origin_el(parent: ET.Element, T: np.ndarray) -> None:
    ET.SubElement(parent, "origin", xyz=_fmt(T[:3, 3]), rpy=_fmt(matrix_to_rpy(T[:3, :3])))


def write_urdf(model: URDFModel) -> str:
    """URDF XML text of ``model``: links with their collision geometry, joints, limits, mimic.

    Only what :func:`parse_urdf` keeps is written: inertial and visual elements are not
    part of the model (mesh paths are written as absolute paths).
    """
    robot = ET.Element("robot", name=model.name)
    for lk in model.links:
        le = ET.SubElement(robot, "link", name=lk.name)
        for g in lk.collisions:
            ce = ET.SubElement(le, "collision")
            _origin_el(ce, g.origin)
            ge = ET.SubElement(ce, "geometry")
            if g.kind == "box":
                ET.SubElement(ge, "box", size=_fmt(g.size))
            elif g.kind in ("cylinder", "capsule"):
                ET.SubElement(ge, g.kind, radius=repr(g.radius), length=repr(g.length))
            elif g.kind == "sphere":
                ET.SubElement(ge, "sphere", radius=repr(g.radius))
            else:
                ET.SubElement(ge, "mesh", filename=g.filename, scale=_fmt(g.scale))
    for j in model.joints:
        je = ET.SubElement(robot, "joint", name=j.name, type=j.type)
        ET.SubElement(je, "parent", link=j.parent)
        ET.SubElement(je, "child", link=j.child)
        _origin_el(je, j.origin)
        ET.SubElement(je, "axis", xyz=_fmt(j.axis))
        if j.type in ("revolute", "prismatic") or j.effort or j.velocity:
            attrs = {"effort": repr(j.effort), "velocity": repr(j.velocity)}
            if j.type in ("revolute", "prismatic"):
                attrs.update(lower=repr(j.lower), upper=repr(j.upper))
            ET.SubElement(je, "limit", attrib=attrs)
        if j.mimic_joint is not None:
            ET.SubElement(je, "mimic", joint=j.mimic_joint, multiplier=repr(j.mimic_multiplier),
                          offset=repr(j.mimic_offset))
    ET.indent(robot)
    head = f"<!--\n{model.header}\n-->\n" if model.header else ""
    return '<?xml version="1.0"?>\n' + head + ET.tostring(robot, encoding="unicode") + "\n"
