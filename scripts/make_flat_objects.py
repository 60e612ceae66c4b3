"""Write a folder of flat household objects as meshes, the way a user brings them.

    python scripts/make_flat_objects.py results/flat_objects/meshes

Eight objects 2-4 cm tall as they lie on a table (issue 24's "thin flat objects": a packet
of butter, a sauce bottle on its side...), at their real sizes, authored in millimetres
(as CAD exports and many scans are) and written as OBJ, STL and PLY, so that
``mantra objects import`` has to detect the unit; a sidecar per object gives its weight. Two are open meshes, the way a scan of
an object lying on a table comes out: no underside. Every size is stated below; the
meshes are generated (no scanned data, CC0), so the folder can be rebuilt exactly.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import trimesh


def rounded_box(x: float, y: float, z: float, r: float) -> trimesh.Trimesh:
    """A box ``x * y * z`` (mm) with edges and corners rounded to radius ``r``."""
    core = trimesh.creation.box((x - 2 * r, y - 2 * r, z - 2 * r))
    ball = trimesh.creation.icosphere(subdivisions=2, radius=r)
    pts = (core.vertices[:, None, :] + ball.vertices[None]).reshape(-1, 3)
    return trimesh.convex.convex_hull(pts)


def soap_bar(x: float, y: float, z: float, e: float = 0.35) -> trimesh.Trimesh:
    """A superellipsoid (exponent ``e``: 1 an ellipsoid, towards 0 a box)."""
    s = trimesh.creation.icosphere(subdivisions=4, radius=1.0)
    v = s.vertices
    v = np.sign(v) * np.abs(v) ** e
    v = v / np.abs(v).max(axis=0) * (np.array([x, y, z]) / 2)
    return trimesh.convex.convex_hull(v)


def tapered_box(x: float, y0: float, y1: float, z0: float, z1: float, r: float
                ) -> trimesh.Trimesh:
    """A TV remote: ``x`` long, width ``y0 -> y1`` and height ``z0 -> z1`` along x."""
    pts = []
    for t, y, z in ((0.0, y0, z0), (1.0, y1, z1)):
        b = rounded_box(2 * r + 1e-3, y, z, r)
        pts.append(b.vertices + [(t - 0.5) * (x - 2 * r), 0, 0])
    return trimesh.convex.convex_hull(np.concatenate(pts))


def bottle_on_side(length: float, body_d: float, neck_d: float, neck_len: float
                   ) -> trimesh.Trimesh:
    """A sauce bottle lying down: body, shoulder and neck revolved about x."""
    R, r = body_d / 2, neck_d / 2
    body = length - neck_len - 0.25 * length
    prof = [(0.0, 0.0), (R - 3, 0.0), (R, 3.0), (R, body), (r + 1, body + 0.25 * length),
            (r, body + 0.25 * length + 2), (r, length - 2), (r - 1, length), (0.0, length)]
    m = trimesh.creation.revolve(np.array(prof), sections=48)
    m.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    m.apply_translation(-m.bounds.mean(axis=0))
    return m


def tuna_can(d: float, h: float) -> trimesh.Trimesh:
    """A can with rolled rims: a cylinder, rims 1 mm proud at both ends."""
    body = trimesh.creation.cylinder(radius=d / 2 - 1.0, height=h - 2.0, sections=64)
    rims = [trimesh.creation.cylinder(radius=d / 2, height=2.0, sections=64)
            .apply_translation([0, 0, s * (h / 2 - 1.0)]) for s in (-1, 1)]
    return trimesh.util.concatenate([body, *rims])


def open_underside(m: trimesh.Trimesh) -> trimesh.Trimesh:
    """The mesh without the faces that face the table (a scan of it lying down)."""
    keep = m.face_normals[:, 2] > -0.7
    out = m.copy()
    out.update_faces(keep)
    out.remove_unreferenced_vertices()
    return out


def objects() -> dict[str, tuple[trimesh.Trimesh, str, str, float]]:
    """id -> (mesh in mm, file extension, what it is, mass in grams)."""
    return {
        "butter_250g": (rounded_box(130, 70, 32, 3), "obj",
                        "a 250 g packet of butter, 130 x 70 x 32 mm", 250.0),
        "butter_scan": (open_underside(rounded_box(118, 64, 29, 4)), "ply",
                        "a smaller packet as a scan of it lying down (no underside), "
                        "118 x 64 x 29 mm; the scan is 28 mm tall", 200.0),
        "soap_bar": (soap_bar(90, 60, 28), "stl", "a bar of soap, 90 x 60 x 28 mm", 110.0),
        "tv_remote": (tapered_box(180, 50, 44, 24, 19, 6), "obj",
                      "a TV remote tapering from 50 x 24 to 44 x 19 mm, 180 mm long", 120.0),
        "sauce_bottle": (bottle_on_side(170, 38, 22, 40), "stl",
                         "a sauce bottle on its side, 170 mm long, 38 mm body", 200.0),
        "tuna_can": (tuna_can(86, 36), "obj", "a tuna can standing, 86 mm across, 36 mm tall", 185.0),
        "tea_box": (rounded_box(150, 62, 22, 1.5), "ply", "a box of tea bags lying flat, "
                    "150 x 62 x 22 mm", 60.0),
        "glasses_case": (open_underside(soap_bar(155, 58, 34, 0.6)), "obj",
                         "a glasses case as a scan of it lying down (no underside), "
                         "155 x 58 x 34 mm; the scan is 29 mm tall", 80.0),
    }


def main(out: str) -> None:
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    lines = ["# Flat household objects (generated)", "",
             "Written by `python scripts/make_flat_objects.py` (mantra): meshes in "
             "millimetres, generated from the sizes below, no scanned data.", ""]
    for oid, (mesh, ext, what, grams) in objects().items():
        mesh.export(d / f"{oid}.{ext}")
        # a sidecar with what a user knows of the object: its weight (the unit is left
        # for the import to detect)
        (d / f"{oid}.yaml").write_text(f"mass: {grams / 1000:.3f}\nnotes: {what}\n")
        lines.append(f"- `{oid}.{ext}`: {what}" + ("" if mesh.is_watertight else
                                                      " (open mesh)"))
    (d / "README.md").write_text("\n".join(lines) + "\n")
    (d / "LICENSE").write_text("CC0-1.0: these generated meshes are dedicated to the "
                               "public domain.\n")
    print(f"wrote {len(objects())} meshes to {d}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "flat_objects")
