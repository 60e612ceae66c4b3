"""Hands described in MJCF (MuJoCo's XML): converted once into a URDF in the cache.

Everything mantra does with a hand (the kinematic tree and batched FK, link surfaces and
contact models, the collision expert, the derived copy of :mod:`hand_adapter`, every
simulation engine) reads a URDF. An MJCF hand is therefore turned into the URDF of the
same kinematic tree, so all of it works unchanged, in every engine, instead of teaching
each consumer a second format. The MJCF is read by MuJoCo's own compiler
(``mujoco.MjModel.from_xml_path``), which resolves what a hand-written reader would have
to re-implement (default classes and ``childclass``, ``<include>``, ``meshdir``, the five
orientation forms, ``fromto``, degrees or radians), and the compiled model is written out:

- one URDF link per MJCF body, named after it, below the hand's one top-level body (its
  frame is the wrist frame; the top-level body's own placement in the world is dropped);
- a body with one hinge (revolute; continuous when unlimited) or slide (prismatic) joint
  is the child of a URDF joint of that name, whose frame is the body frame moved to the
  MJCF joint's anchor (``jnt_pos``; the link's geometry is moved back by it, so the
  shapes stay where they are); a body without joints is fixed to its parent;
- geoms that collide (``contype | conaffinity`` not 0) become ``<collision>`` elements and
  every geom a ``<visual>`` one: boxes, spheres, cylinders and capsules as such, meshes as
  OBJ files of MuJoCo's compiled vertices (in the geom's frame) beside the URDF,
  ellipsoids as meshes;
- inertials from MuJoCo's compiled mass, centre of mass and principal inertia;
- a joint's effort is the force range of the actuator driving it (or its
  ``actuatorfrcrange``), else 0 (the engines' default, or the plugin's
  ``fingertip_force``).

Not convertible, refused with the reason: more than one top-level body, a body with
several joints or a ball or free joint below the root. Equality constraints and tendons
(MJCF's coupling of joints) are not carried over: mantra couples joints through the
plugin's synergies (docs/writing-a-hand.md).
"""

from __future__ import annotations

import hashlib
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from mantra.errors import KinematicsError
from mantra.geometry.se3 import to_matrix
from mantra.kinematics.urdf import matrix_to_rpy

#: MuJoCo's joint types (mjtJoint) and geom types (mjtGeom), by value
_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3
_PLANE, _HFIELD, _SPHERE, _CAPSULE, _ELLIPSOID, _CYLINDER, _BOX, _MESH = 0, 1, 2, 3, 4, 5, 6, 7


def _cache_dir() -> Path:
    base = Path(os.environ.get("MANTRA_CACHE") or Path.home() / ".cache" / "mantra")
    return base / "mjcf_urdfs"


def _fmt(v) -> str:
    return " ".join(f"{float(x):.9g}" for x in np.atleast_1d(v))


def _pose(pos, quat_wxyz) -> np.ndarray:
    q = np.asarray(quat_wxyz, dtype=float)
    return to_matrix(np.r_[np.asarray(pos, dtype=float), q[1], q[2], q[3], q[0]])


def _origin(parent: ET.Element, T: np.ndarray) -> None:
    ET.SubElement(parent, "origin", xyz=_fmt(T[:3, 3]), rpy=_fmt(matrix_to_rpy(T[:3, :3])))


def _obj_text(V: np.ndarray, F: np.ndarray) -> str:
    lines = [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in V]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in F]
    return "\n".join(lines) + "\n"


def mjcf_to_urdf(path: str | os.PathLike[str], cache_dir: str | os.PathLike[str] | None = None
                 ) -> Path:
    """The URDF of the MJCF hand at ``path``, written once into the cache (see the module
    docstring for what is converted and how); returns its path.

    Raises
    ------
    KinematicsError
        A missing file, an MJCF MuJoCo does not compile, or a tree mantra cannot express.
    """
    src = Path(path).resolve()
    if not src.is_file():
        raise KinematicsError(f"MJCF file {str(src)!r} does not exist; fix the hand's mjcf_file")
    try:
        import mujoco
    except ImportError:
        raise KinematicsError(f"reading the MJCF hand {str(src)!r} needs the 'mujoco' package: "
                              "pip install 'mantra[sim]'") from None
    try:
        m = mujoco.MjModel.from_xml_path(str(src))
    except ValueError as exc:
        raise KinematicsError(f"MuJoCo cannot compile the MJCF {str(src)!r}: {exc}") from None
    # compiling is quick: the converted files are made each time and written under a
    # name of their content, so an edited MJCF (or include, or mesh) is a new folder
    meshes: dict[str, str] = {}
    text = _urdf_text(m, mujoco, src, meshes)
    digest = hashlib.sha1(str(src).encode() + text.encode())
    for name in sorted(meshes):
        digest.update(name.encode() + meshes[name].encode())
    out_dir = Path(cache_dir) if cache_dir else _cache_dir()
    folder = out_dir / f"{src.stem}_{digest.hexdigest()[:12]}"
    out = folder / f"{src.stem}.urdf"
    if out.is_file():
        return out
    folder.mkdir(parents=True, exist_ok=True)
    for name, body in meshes.items():
        (folder / name).write_text(body)
    tmp = out.with_suffix(f".tmp{os.getpid()}")
    tmp.write_text(text)
    tmp.replace(out)
    return out


def _name(m, kind, i: int, fallback: str) -> str:
    import mujoco

    return mujoco.mj_id2name(m, kind, i) or fallback


def _urdf_text(m, mujoco, src: Path, meshes: dict[str, str]) -> str:
    obj = mujoco.mjtObj
    roots = [b for b in range(1, m.nbody) if m.body_parentid[b] == 0]
    if len(roots) != 1:
        raise KinematicsError(
            f"MJCF {str(src)!r} has {len(roots)} top-level bodies; a hand has one (its base, "
            "with the fingers below it)")
    bodies = [_name(m, obj.mjOBJ_BODY, b, f"body{b}") for b in range(m.nbody)]
    robot = ET.Element("robot", name=src.stem)
    # the effort of each joint: its actuator's force range, else its actuatorfrcrange
    effort = np.zeros(m.njnt)
    for a in range(m.nu):
        if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and m.actuator_forcelimited[a]:
            j = m.actuator_trnid[a, 0]
            gear = abs(float(m.actuator_gear[a, 0])) or 1.0
            effort[j] = max(effort[j], gear * float(np.abs(m.actuator_forcerange[a]).max()))
    for j in range(m.njnt):
        if effort[j] == 0 and m.jnt_actfrclimited[j]:
            effort[j] = float(np.abs(m.jnt_actfrcrange[j]).max())
    anchor: dict[int, np.ndarray] = {}  # body -> link frame in the body frame
    for b in range(1, m.nbody):
        if b != roots[0] and m.body_parentid[b] == 0:
            continue
        name = bodies[b]
        nj = int(m.body_jntnum[b])
        j0 = int(m.body_jntadr[b])
        types = [int(m.jnt_type[j0 + k]) for k in range(nj)]
        if b == roots[0]:
            types = [t for t in types if t != _FREE]  # a free root joint: the hand floats
            if types:
                raise KinematicsError(f"MJCF {str(src)!r}: the hand's base {name!r} has joints; "
                                      "the base must be one rigid body")
            link_T = np.eye(4)
        else:
            if len(types) > 1 or (types and types[0] not in (_HINGE, _SLIDE)):
                raise KinematicsError(
                    f"MJCF {str(src)!r}: body {name!r} has joints of types {types} "
                    "(mjtJoint); mantra converts bodies with at most one hinge or slide joint")
            link_T = np.eye(4)
            if types:
                link_T[:3, 3] = m.jnt_pos[j0]
        anchor[b] = link_T
        link = ET.SubElement(robot, "link", name=name)
        inv = np.linalg.inv(link_T)
        if m.body_mass[b] > 0:
            inertial = ET.SubElement(link, "inertial")
            _origin(inertial, inv @ _pose(m.body_ipos[b], m.body_iquat[b]))
            ET.SubElement(inertial, "mass", value=f"{float(m.body_mass[b]):.9g}")
            ix, iy, iz = (float(v) for v in m.body_inertia[b])
            ET.SubElement(inertial, "inertia", ixx=f"{ix:.9g}", iyy=f"{iy:.9g}",
                          izz=f"{iz:.9g}", ixy="0", ixz="0", iyz="0")
        for g in np.flatnonzero(m.geom_bodyid == b):
            _geom(m, int(g), link, inv, meshes, name)
        if b == roots[0]:
            continue
        parent = int(m.body_parentid[b])
        # the body frame in its parent's body frame, then in the parent's link frame
        T = np.linalg.inv(anchor[parent]) @ _pose(m.body_pos[b], m.body_quat[b]) @ link_T
        if types:
            j = j0
            jname = _name(m, obj.mjOBJ_JOINT, j, f"joint{j}")
            limited = bool(m.jnt_limited[j])
            jtype = "prismatic" if types[0] == _SLIDE else ("revolute" if limited else "continuous")
            if types[0] == _SLIDE and not limited:
                raise KinematicsError(f"MJCF {str(src)!r}: slide joint {jname!r} has no range; "
                                      "give it range=\"lower upper\"")
        else:
            jname, jtype = f"{name}_fixed", "fixed"
        joint = ET.SubElement(robot, "joint", name=jname, type=jtype)
        ET.SubElement(joint, "parent", link=bodies[parent])
        ET.SubElement(joint, "child", link=name)
        _origin(joint, T)
        if types:
            ET.SubElement(joint, "axis", xyz=_fmt(m.jnt_axis[j]))
            lim: dict[str, str] = {"effort": f"{effort[j]:.9g}", "velocity": "0"}
            if jtype != "continuous":
                lim.update(lower=f"{float(m.jnt_range[j, 0]):.9g}",
                           upper=f"{float(m.jnt_range[j, 1]):.9g}")
            ET.SubElement(joint, "limit", attrib=lim)
    ET.indent(robot)
    header = (f"<!-- Converted by mantra.kinematics.mjcf from {src.name} (MuJoCo {mujoco.__version__}"
              "); do not edit: edit the MJCF. -->\n")
    return '<?xml version="1.0"?>\n' + header + ET.tostring(robot, encoding="unicode") + "\n"


def _geom(m, g: int, link: ET.Element, inv: np.ndarray, meshes: dict[str, str], body: str
          ) -> None:
    """The URDF ``<visual>`` (and, if it collides, ``<collision>``) of MJCF geom ``g``."""
    t = int(m.geom_type[g])
    size = m.geom_size[g]
    T = inv @ _pose(m.geom_pos[g], m.geom_quat[g])
    shape = ET.Element("geometry")
    if t == _BOX:
        ET.SubElement(shape, "box", size=_fmt(2 * size))
    elif t == _SPHERE:
        ET.SubElement(shape, "sphere", radius=f"{float(size[0]):.9g}")
    elif t in (_CYLINDER, _CAPSULE):
        ET.SubElement(shape, "cylinder" if t == _CYLINDER else "capsule",
                      radius=f"{float(size[0]):.9g}", length=f"{2 * float(size[1]):.9g}")
    elif t in (_MESH, _ELLIPSOID):
        if t == _MESH:
            k = int(m.geom_dataid[g])
            va, vn = int(m.mesh_vertadr[k]), int(m.mesh_vertnum[k])
            fa, fn = int(m.mesh_faceadr[k]), int(m.mesh_facenum[k])
            V = np.asarray(m.mesh_vert[va:va + vn], dtype=float)
            F = np.asarray(m.mesh_face[fa:fa + fn], dtype=int)
        else:
            import trimesh

            e = trimesh.creation.icosphere(subdivisions=3)
            V, F = np.asarray(e.vertices) * size[:3], np.asarray(e.faces)
        fname = f"{body}_geom{g}.obj".replace("/", "_")
        meshes[fname] = _obj_text(V, F)
        ET.SubElement(shape, "mesh", filename=fname)
    else:  # planes and height fields are scenery, not a hand's
        return
    collides = bool(m.geom_contype[g] or m.geom_conaffinity[g])
    for tag in ("visual", "collision") if collides else ("visual",):
        el = ET.SubElement(link, tag)
        _origin(el, T)
        el.append(shape)
