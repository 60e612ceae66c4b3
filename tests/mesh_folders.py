"""Folders of meshes like the ones users bring, made with trimesh for the import tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

#: sizes (m) the tests check against
BOX_CM = (3.0, 5.0, 8.0)             # written in cm
CYLINDER_MM = (20.0, 120.0)          # radius, length, written in mm
SCAN = (0.03, 0.08)                  # radius, height (m), bottom faces removed
OFFSET_BOX = (0.04, 0.06, 0.10)      # m; its collision mesh 2 mm higher
L_ARM = (0.08, 0.03)                 # m; an L of two 8 x 3 x 3 cm bars


def ell(arm: float, thick: float) -> trimesh.Trimesh:
    """A closed L: two ``arm x thick x thick`` bars meeting at a corner (non-convex)."""
    a = trimesh.creation.box(extents=[arm, thick, thick])
    a.apply_translation([arm / 2, thick / 2, thick / 2])
    b = trimesh.creation.box(extents=[thick, thick, arm])
    b.apply_translation([thick / 2, thick / 2, arm / 2])
    return trimesh.boolean.union([a, b])


def ell_parts(arm: float, thick: float) -> list[trimesh.Trimesh]:
    """The L as its two convex bars (overlapping in the corner cube)."""
    a = trimesh.creation.box(extents=[arm, thick, thick])
    a.apply_translation([arm / 2, thick / 2, thick / 2])
    b = trimesh.creation.box(extents=[thick, thick, arm])
    b.apply_translation([thick / 2, thick / 2, arm / 2])
    return [a, b]


def write_obj_parts(path: Path, parts: list[trimesh.Trimesh]) -> None:
    """One OBJ with an ``o`` group per part (how V-HACD decompositions are stored)."""
    lines, off = [], 0
    for k, m in enumerate(parts):
        lines.append(f"o part{k}")
        lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in m.vertices]
        lines += [f"f {i + 1 + off} {j + 1 + off} {k2 + 1 + off}" for i, j, k2 in m.faces]
        off += len(m.vertices)
    path.write_text("\n".join(lines) + "\n")


def open_scan(radius: float, height: float) -> trimesh.Trimesh:
    """A cylinder's surface without its bottom faces: a scan of an object standing on the
    turntable (not watertight)."""
    c = trimesh.creation.cylinder(radius=radius, height=height, sections=40).subdivide()
    keep = c.face_normals[:, 2] > -0.9
    m = trimesh.Trimesh(c.vertices, c.faces[keep])
    m.remove_unreferenced_vertices()
    assert not m.is_watertight
    return m


def cup(width: float = 0.06, height: float = 0.08, wall: float = 0.005) -> trimesh.Trimesh:
    """A square cup standing on z = 0: a ``width`` box, open at the top, with ``wall``
    thick sides and bottom (closed: a watertight non-convex mesh)."""
    outer = trimesh.creation.box(extents=[width, width, height])
    outer.apply_translation([0, 0, height / 2])
    inner = trimesh.creation.box(extents=[width - 2 * wall, width - 2 * wall, height])
    inner.apply_translation([0, 0, height / 2 + wall])
    return trimesh.boolean.difference([outer, inner])


def make_cup_folder(d: Path) -> Path:
    """A cup and, as its given collision mesh, the solid box it fits in (a collision
    geometry filled to the rim, as pybullet_data's mug_col.obj is)."""
    d.mkdir(parents=True, exist_ok=True)
    cup().export(d / "cup.obj")
    solid = trimesh.creation.box(extents=[0.06, 0.06, 0.08])
    solid.apply_translation([0, 0, 0.04])
    solid.export(d / "cup_collision.obj")
    return d


def make_mesh_folder(d: Path) -> Path:
    """A folder of eight objects, one for each case the importer handles (see the tests)."""
    d.mkdir(parents=True, exist_ok=True)
    trimesh.creation.box(extents=BOX_CM).export(d / "box_cm.stl")
    r, h = CYLINDER_MM
    trimesh.creation.cylinder(radius=r, height=h, sections=48).export(d / "cylinder_mm.obj")
    open_scan(*SCAN).export(d / "scan_open.ply")
    ell(*L_ARM).export(d / "ell.ply")
    # a visual mesh and its collision mesh, 2 mm apart
    trimesh.creation.box(extents=OFFSET_BOX).export(d / "offset_box.obj")
    col = trimesh.creation.box(extents=OFFSET_BOX)
    col.apply_translation([0, 0, 0.002])
    col.export(d / "offset_box_collision.obj")
    # the L in mm with its two convex parts in one OBJ beside it
    ell(1000 * L_ARM[0], 1000 * L_ARM[1]).export(d / "ell_mm.stl")
    write_obj_parts(d / "ell_mm_collision.obj", ell_parts(1000 * L_ARM[0], 1000 * L_ARM[1]))
    # a URDF whose two collision primitives (handle and head of a T) are the compound
    handle = trimesh.creation.cylinder(radius=0.012, height=0.12)
    handle.apply_translation([0, 0, 0.06])
    head = trimesh.creation.box(extents=[0.10, 0.03, 0.03])
    head.apply_translation([0, 0, 0.135])
    trimesh.util.concatenate([handle, head]).export(d / "tee.obj")
    (d / "tee.urdf").write_text(
        '<robot name="tee"><link name="tee">\n'
        '<visual><geometry><mesh filename="tee.obj"/></geometry></visual>\n'
        '<collision><origin xyz="0 0 0.06"/><geometry><cylinder radius="0.012" '
        'length="0.12"/></geometry></collision>\n'
        '<collision><origin xyz="0 0 0.135"/><geometry><box size="0.10 0.03 0.03"/>'
        "</geometry></collision>\n</link></robot>\n")
    (d / "tee.yaml").write_text("licence: CC-BY-4.0\nauthor: a test\nmass: 0.2\n")
    # a MuJoCo object: a visual mesh geom and a collision cylinder (Menagerie's classes)
    trimesh.creation.cylinder(radius=0.033, height=0.10).export(d / "can_visual.glb")
    (d / "can.xml").write_text(
        '<mujoco model="can"><asset><mesh name="can_vis" file="can_visual.glb"/></asset>\n'
        '<default><default class="visual"><geom contype="0" conaffinity="0" group="2"/>'
        '</default><default class="collision"><geom group="3"/></default></default>\n'
        '<worldbody><body name="can"><geom class="visual" type="mesh" mesh="can_vis"/>\n'
        '<geom class="collision" type="cylinder" size="0.033 0.05"/></body></worldbody>'
        "</mujoco>\n")
    (d / "LICENSE").write_text("MIT License\n\nCopyright (c) 2026 the mantra tests\n")
    return d


def make_box_folder(d: Path, units: str = "cm") -> Path:
    """One graspable box (5 x 5 x 8 cm) in ``units``."""
    d.mkdir(parents=True, exist_ok=True)
    s = {"m": 1.0, "cm": 100.0, "mm": 1000.0}[units]
    trimesh.creation.box(extents=np.array([0.05, 0.05, 0.08]) * s).export(d / "box.stl")
    return d
