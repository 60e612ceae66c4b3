"""Using a published hand URDF as it is: what a hand plugin declares instead of editing it.

Published hand models follow their own conventions: a floating ``world`` root with helper
joints (the Robotiq 2F-85 of ``pybullet-grasper``), fingers along +z and the palm facing
+x (the Allegro hand), a ``palm`` frame inside the palm rather than on its surface, links
without an ``<inertial>`` (PyBullet then gives them 1 kg and unit inertia) or with an
inertia tensor no rigid body has. mantra's conventions (``docs/writing-a-hand.md``: the
wrist frame's +z is the approach axis, the palm frame on the palm surface with the wrist's
axes) are then met by a *declaration* on the plugin class, never by editing the file:

- ``wrist_link``: the link that is the hand's base (every link outside its subtree, e.g. a
  ``world`` root with helper joints, is dropped);
- ``approach_axis`` / ``finger_axis``: the hand's approach direction (mantra's +z) and the
  direction its fingers extend (mantra's +y), in the wrist link's own frame;
- ``palm_position``: the palm centre in the wrist link's frame (a palm frame link with the
  wrist's axes is added there);
- ``inertial_fix = "collision_volume"``: links without a usable inertial get their mass
  from the volume of their collision geometry at ``link_density``, and tensors that no
  rigid body has are replaced by the collision volume's at the link's mass.

:func:`adapt_hand_urdf` writes the derived URDF (mesh paths absolute) into mantra's cache
and returns its path with a list of what it changed; the source file is only read.
:func:`inertial_problems` lists the inertial defects of a URDF (``mantra hand check``).
"""

from __future__ import annotations

import hashlib
import json
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import KinematicsError
from mantra.kinematics.urdf import (
    matrix_to_rpy,
    origin_matrix,
    parse_urdf_string,
    resolve_package_uri,
)

#: mass (kg) given to a link with neither an inertial nor collision geometry (a frame
#: such as a fingertip or palm marker): negligible against a 5 g phalanx, non-zero so no
#: engine treats the link as static
VIRTUAL_LINK_MASS = 1e-4
#: default density (kg/m^3) of ``inertial_fix = "collision_volume"``: aluminium-and-
#: plastic finger links (the Allegro's published masses over its collision boxes give
#: 1,000-5,000 kg/m^3; the Robotiq's 1,500-4,000)
DEFAULT_LINK_DENSITY = 2000.0
INERTIAL_FIXES = ("", "collision_volume")


@dataclass(frozen=True)
class HandDeclaration:
    """What a hand plugin declares about its published URDF (see the module docstring)."""

    wrist_link: str = ""
    approach_axis: tuple[float, float, float] | None = None
    finger_axis: tuple[float, float, float] | None = None
    palm_position: tuple[float, float, float] | None = None
    palm_link: str = ""
    inertial_fix: str = ""
    link_density: float = DEFAULT_LINK_DENSITY

    @property
    def changes_urdf(self) -> bool:
        return bool(self.wrist_link or self.approach_axis is not None
                    or self.palm_position is not None or self.inertial_fix)

    def key(self) -> str:
        return json.dumps([self.wrist_link, self.approach_axis, self.finger_axis,
                           self.palm_position, self.palm_link, self.inertial_fix,
                           self.link_density])


@dataclass
class InertialProblem:
    """One link whose inertial an engine cannot use as written."""

    link: str
    what: str  # "missing", "zero mass", "impossible tensor"
    detail: str = ""
    has_collision: bool = False

    def __str__(self) -> str:
        return f"{self.link} ({self.what}{': ' + self.detail if self.detail else ''})"


@dataclass
class Adaptation:
    """The derived URDF and what was changed to make it."""

    path: str
    changes: list[str] = field(default_factory=list)


# -- frames ----------------------------------------------------------------------------


def _unit(v: Any, what: str) -> np.ndarray:
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.shape != (3,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) < 1e-9:
        raise KinematicsError(f"{what} must be a non-zero 3-vector; got {v!r}")
    return a / np.linalg.norm(a)


def wrist_rotation(approach_axis: Any, finger_axis: Any = None) -> np.ndarray:
    """Rotation ``R`` (3x3) whose columns are mantra's wrist x, y, z axes in the wrist
    link's own frame: z along ``approach_axis``, y along ``finger_axis`` made orthogonal
    to it (default: the link axis most orthogonal to the approach), x = y x z."""
    z = _unit(approach_axis, "approach_axis")
    if finger_axis is None:
        e = np.eye(3)[int(np.argmin(np.abs(z)))]
        y = e - (e @ z) * z
    else:
        f = _unit(finger_axis, "finger_axis")
        y = f - (f @ z) * z
        if np.linalg.norm(y) < 1e-6:
            raise KinematicsError(f"finger_axis {finger_axis!r} is parallel to approach_axis "
                                  f"{approach_axis!r}; give the direction the fingers extend "
                                  f"across the palm")
    y = y / np.linalg.norm(y)
    return np.stack([np.cross(y, z), y, z], axis=1)


# -- inertials -------------------------------------------------------------------------


def _inertia_matrix(el: ET.Element) -> np.ndarray:
    g = {k: float(el.get(k, "0") or 0) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
    return np.array([[g["ixx"], g["ixy"], g["ixz"]],
                     [g["ixy"], g["iyy"], g["iyz"]],
                     [g["ixz"], g["iyz"], g["izz"]]])


def tensor_problem(inertia: np.ndarray) -> str:
    """Why ``inertia`` (3x3) is no rigid body's inertia tensor, ``""`` if it is one:
    symmetric positive definite with principal moments obeying the triangle inequality
    (each at most the sum of the other two)."""
    if not np.all(np.isfinite(inertia)):
        return "not finite"
    ev = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    if ev.min() <= 0:
        return f"principal moments {np.array2string(ev, precision=3)} not all positive"
    if ev.max() > ev.sum() - ev.max() + 1e-12 * ev.max():
        return (f"principal moments {np.array2string(ev, precision=3)} break the triangle "
                f"inequality")
    return ""


def _link_inertial(el: ET.Element) -> tuple[float | None, np.ndarray | None]:
    ie = el.find("inertial")
    if ie is None:
        return None, None
    m = ie.find("mass")
    t = ie.find("inertia")
    mass = float(m.get("value", "0") or 0) if m is not None else 0.0
    return mass, (_inertia_matrix(t) if t is not None else None)


def inertial_problems(path: str | os.PathLike[str], links: list[str] | None = None
                      ) -> list[InertialProblem]:
    """The links of the URDF at ``path`` (or only ``links``) whose ``<inertial>`` an engine
    cannot use: missing (PyBullet then loads 1 kg with unit inertia, SAPIEN computes one),
    zero mass on a moving link, or a tensor no rigid body has."""
    root = ET.parse(path).getroot()
    wanted = set(links) if links is not None else None
    out: list[InertialProblem] = []
    for el in root.findall("link"):
        name = el.get("name", "")
        if wanted is not None and name not in wanted:
            continue
        has_col = el.find("collision") is not None
        mass, tensor = _link_inertial(el)
        if mass is None:
            out.append(InertialProblem(name, "missing", "", has_col))
        elif mass <= 0:
            out.append(InertialProblem(name, "zero mass", "", has_col))
        elif tensor is None:
            out.append(InertialProblem(name, "impossible tensor", "no <inertia>", has_col))
        else:
            why = tensor_problem(tensor)
            if why:
                out.append(InertialProblem(name, "impossible tensor", why, has_col))
    return out


def _collision_mass_properties(link: Any) -> tuple[float, np.ndarray, np.ndarray] | None:
    """``(volume, centre of mass (3,), inertia about it (3x3) per unit density)`` of the
    convex hulls of a parsed link's collision elements (what the engines collide), or
    ``None`` without collision geometry."""
    import trimesh

    from mantra.kinematics.urdf_geometry import shape_mesh

    parts = []
    for g in link.collisions:
        V, F = shape_mesh(g)  # in the link frame, the element's origin and scale applied
        if len(V) < 4:
            continue
        hull = trimesh.convex.convex_hull(np.asarray(V, dtype=float))
        if hull.volume > 1e-12:
            parts.append(hull)
    if not parts:
        return None
    mesh: Any = trimesh.util.concatenate(parts)
    mesh.density = 1.0
    vol = float(sum(p.volume for p in parts))
    return vol, np.asarray(mesh.center_mass, float), np.asarray(mesh.moment_inertia, float)


def _set_inertial(el: ET.Element, mass: float, com: np.ndarray, inertia: np.ndarray) -> None:
    for old in el.findall("inertial"):
        el.remove(old)
    ie = ET.Element("inertial")
    ET.SubElement(ie, "origin", xyz=" ".join(repr(float(x)) for x in com), rpy="0 0 0")
    ET.SubElement(ie, "mass", value=repr(float(mass)))
    ET.SubElement(ie, "inertia", ixx=repr(float(inertia[0, 0])), ixy=repr(float(inertia[0, 1])),
                  ixz=repr(float(inertia[0, 2])), iyy=repr(float(inertia[1, 1])),
                  iyz=repr(float(inertia[1, 2])), izz=repr(float(inertia[2, 2])))
    el.insert(0, ie)


# -- the derived URDF ------------------------------------------------------------------


def _origin_T(el: ET.Element | None) -> np.ndarray:
    if el is None:
        return np.eye(4)
    xyz = [float(x) for x in (el.get("xyz") or "0 0 0").split()]
    rpy = [float(x) for x in (el.get("rpy") or "0 0 0").split()]
    return origin_matrix(np.array(xyz), np.array(rpy))


def _put_origin(parent: ET.Element, T: np.ndarray) -> None:
    o = parent.find("origin")
    if o is None:
        o = ET.Element("origin")
        parent.insert(0, o)
    o.set("xyz", " ".join(repr(float(x)) for x in T[:3, 3]))
    o.set("rpy", " ".join(repr(float(x)) for x in matrix_to_rpy(T[:3, :3])))


def _child(joint: ET.Element) -> str:
    c = joint.find("child")
    return c.get("link", "") if c is not None else ""


def _parent(joint: ET.Element) -> str:
    p = joint.find("parent")
    return p.get("link", "") if p is not None else ""


def _cache_dir() -> Path:
    base = Path(os.environ.get("MANTRA_CACHE") or Path.home() / ".cache" / "mantra")
    out = base / "adapted_urdfs"
    out.mkdir(parents=True, exist_ok=True)
    return out


def adapt_hand_urdf(path: str | os.PathLike[str], decl: HandDeclaration,
                    package_dirs: dict[str, str] | None = None,
                    needed_links: tuple[str, ...] = ()) -> Adaptation:
    """The URDF at ``path`` with ``decl`` applied, written into the cache (the source is
    only read). Without anything to change, the source path itself.

    Raises
    ------
    KinematicsError
        An unknown ``wrist_link``, a needed link (contact or palm link) outside its
        subtree, a ``palm_position`` with a ``palm_link`` the URDF already has, an unknown
        ``inertial_fix``.
    """
    src = Path(path).resolve()
    if not decl.changes_urdf:
        return Adaptation(str(src))
    if decl.inertial_fix not in INERTIAL_FIXES:
        raise KinematicsError(f"inertial_fix must be one of {INERTIAL_FIXES[1:]} or empty; got "
                              f"{decl.inertial_fix!r}")
    if not (np.isfinite(decl.link_density) and decl.link_density > 0):
        raise KinematicsError(f"link_density must be a positive density in kg/m^3; got "
                              f"{decl.link_density!r}")
    text = src.read_text()
    digest = hashlib.sha1((str(src) + text + decl.key()
                           + json.dumps(sorted((package_dirs or {}).items()))).encode()
                          ).hexdigest()[:12]
    out = _cache_dir() / f"{src.stem}_{digest}.urdf"
    changes_file = out.with_suffix(".changes.json")
    if out.is_file() and changes_file.is_file():
        return Adaptation(str(out), json.loads(changes_file.read_text()))

    root = ET.fromstring(text)
    links = {el.get("name", ""): el for el in root.findall("link")}
    joints = root.findall("joint")
    children: dict[str, list[ET.Element]] = {}
    parent_of: dict[str, str] = {}
    for j in joints:
        p, c = j.find("parent"), j.find("child")
        if p is None or c is None:
            continue
        children.setdefault(p.get("link", ""), []).append(j)
        parent_of[c.get("link", "")] = p.get("link", "")
    old_root = next((n for n in links if n not in parent_of), "")
    wrist = decl.wrist_link or old_root
    if wrist not in links:
        raise KinematicsError(f"wrist_link {wrist!r} is not a link of {src}; links: "
                              f"{', '.join(links)}")
    changes: list[str] = []

    # 1. the wrist link becomes the root: drop every link outside its subtree
    keep: set[str] = set()
    stack = [wrist]
    while stack:
        n = stack.pop()
        keep.add(n)
        stack += [_child(j) for j in children.get(n, [])]
    missing = [lk for lk in needed_links if lk and lk not in keep
               and not (decl.palm_position is not None and lk == decl.palm_link)]
    if missing:
        raise KinematicsError(f"links {missing} are not below wrist_link {wrist!r} in {src}: "
                              f"the wrist link must be the hand's base, with every finger "
                              f"and the palm below it")
    dropped = [n for n in links if n not in keep]
    for n in dropped:
        root.remove(links[n])
    dropped_j = []
    for j in joints:
        child = _child(j)
        if child not in keep or child == wrist:
            dropped_j.append(j.get("name", ""))
            root.remove(j)
    if dropped:
        changes.append(f"root {wrist!r} (dropped links {dropped} and joints {dropped_j} "
                       f"above it)")

    # 2. mantra's wrist axes: re-express the wrist link's elements and child joints
    if decl.approach_axis is not None:
        R = wrist_rotation(decl.approach_axis, decl.finger_axis)
        M = np.eye(4)
        M[:3, :3] = R.T  # source frame -> mantra wrist frame
        el = links[wrist]
        for tag in ("visual", "collision", "inertial"):
            for sub in el.findall(tag):
                _put_origin(sub, M @ _origin_T(sub.find("origin")))
        for j in root.findall("joint"):
            if _parent(j) == wrist:
                _put_origin(j, M @ _origin_T(j.find("origin")))
        changes.append(f"wrist frame: approach axis {list(decl.approach_axis)} -> +z"
                       + (f", finger axis {list(decl.finger_axis)} -> +y"
                          if decl.finger_axis is not None else ""))
    else:
        M = np.eye(4)

    # 3. the palm frame on the palm surface, with the wrist's axes
    if decl.palm_position is not None:
        name = decl.palm_link or "mantra_palm"
        if name in links:
            raise KinematicsError(f"palm_link {name!r} is already a link of {src}; with "
                                  f"palm_position, name a new link (e.g. 'mantra_palm')")
        p = M[:3, :3] @ np.asarray(decl.palm_position, dtype=float)
        lk = ET.SubElement(root, "link", name=name)
        _set_inertial(lk, VIRTUAL_LINK_MASS, np.zeros(3), np.eye(3) * 1e-9)
        j = ET.SubElement(root, "joint", name=f"{name}_joint", type="fixed")
        ET.SubElement(j, "parent", link=wrist)
        ET.SubElement(j, "child", link=name)
        ET.SubElement(j, "origin", xyz=" ".join(repr(float(x)) for x in p), rpy="0 0 0")
        changes.append(f"palm frame {name!r} at {np.round(p, 4).tolist()} m in the wrist frame")

    # 4. mesh paths absolute (the derived file lives in the cache)
    for m in root.iter("mesh"):
        m.set("filename", resolve_package_uri(m.get("filename", ""), src.parent, package_dirs))

    # 5. inertials an engine can use
    if decl.inertial_fix == "collision_volume":
        tmp_text = ET.tostring(root, encoding="unicode")
        # mesh paths are absolute by now; the source path only names the file in messages
        model = parse_urdf_string(tmp_text, str(src), mesh_policy="error")
        by_name = {lk.name: lk for lk in model.links}
        fixed = []
        for el in root.findall("link"):
            name = el.get("name", "")
            mass, tensor = _link_inertial(el)
            bad_mass = mass is None or mass <= 0
            bad_tensor = tensor is None or bool(tensor_problem(tensor))
            if not (bad_mass or bad_tensor):
                continue
            props = _collision_mass_properties(by_name[name])
            if props is None:
                if bad_mass:
                    _set_inertial(el, VIRTUAL_LINK_MASS, np.zeros(3), np.eye(3) * 1e-9)
                    fixed.append(f"{name}: {VIRTUAL_LINK_MASS:g} kg (no collision geometry)")
                else:
                    ie = el.find("inertial")
                    com = _origin_T(ie.find("origin") if ie is not None else None)[:3, 3]
                    _set_inertial(el, float(mass), com, np.eye(3) * float(mass) * 1e-5)  # type: ignore[arg-type]
                    fixed.append(f"{name}: tensor of a 1 cm sphere at {mass:g} kg")
                continue
            vol, com, unit_inertia = props
            m_new = float(mass) if not bad_mass else vol * decl.link_density  # type: ignore[arg-type]
            if not bad_mass:  # keep the published mass and centre of mass
                ie = el.find("inertial")
                com = _origin_T(ie.find("origin") if ie is not None else None)[:3, 3]
            _set_inertial(el, m_new, com, unit_inertia * (m_new / vol))
            fixed.append(f"{name}: {m_new * 1000:.3g} g" + (
                f" from {vol * 1e6:.3g} cm^3 at {decl.link_density:g} kg/m^3" if bad_mass
                else " (published), tensor from the collision volume"))
        if fixed:
            changes.append("inertials from the collision volume: " + "; ".join(fixed))

    ET.indent(root)
    body = ('<?xml version="1.0"?>\n'
            f"<!-- derived by mantra from {src} (unchanged); "
            f"{'; '.join(changes).replace('--', '-')} -->\n"
            + ET.tostring(root, encoding="unicode") + "\n")
    tmp = out.with_suffix(f".tmp{os.getpid()}")
    tmp.write_text(body)
    tmp.replace(out)
    tmpc = changes_file.with_suffix(f".tmp{os.getpid()}")
    tmpc.write_text(json.dumps(changes))
    tmpc.replace(changes_file)
    return Adaptation(str(out), changes)


__all__ = ["Adaptation", "DEFAULT_LINK_DENSITY", "HandDeclaration", "InertialProblem",
           "adapt_hand_urdf", "inertial_problems", "tensor_problem",
           "wrist_rotation"]
