"""Surface samples of URDF collision elements and of a link's union of them.

Used by :meth:`mantra.interfaces.hand.URDFHand.sample_link_surface` (the points and
outward normals of contact models and of the finger-link normals of eq. 6.4). Primitive
elements are sampled by :mod:`mantra.geometry.primitives` in the element frame, then moved
by the element's ``origin``; meshes are sampled through trimesh (imported lazily).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mantra.errors import KinematicsError
from mantra.geometry.primitives import box_surface, cylinder_surface, sphere_surface


def geometry_area(geom: Any) -> float:
    """Surface area of a collision element (meshes: through trimesh)."""
    if geom.kind == "box":
        x, y, z = geom.size
        return 2 * (x * y + y * z + x * z)
    if geom.kind == "sphere":
        return 4 * math.pi * geom.radius ** 2
    if geom.kind == "cylinder":
        return 2 * math.pi * geom.radius * (geom.length + geom.radius)
    if geom.kind == "capsule":
        return 2 * math.pi * geom.radius * geom.length + 4 * math.pi * geom.radius ** 2
    return float(_load_mesh(geom).area)


def _load_mesh(geom: Any) -> Any:
    try:
        import trimesh
    except ModuleNotFoundError:
        raise KinematicsError("sampling a mesh collision element needs trimesh: "
                              "pip install 'mantra[sim]'") from None
    mesh = trimesh.load(geom.filename, force="mesh")
    mesh.apply_scale(np.asarray(geom.scale))
    return mesh


def points_inside_geometry(geom: Any, points: np.ndarray, margin: float = 1e-9) -> np.ndarray:
    """Whether link-frame ``points (n, 3)`` are strictly inside a primitive (meshes: False)."""
    R, t = geom.origin[:3, :3], geom.origin[:3, 3]
    p = (points - t) @ R  # into the element's frame
    if geom.kind == "box":
        return np.all(np.abs(p) < np.asarray(geom.size) / 2.0 - margin, axis=1)
    if geom.kind == "sphere":
        return np.linalg.norm(p, axis=1) < geom.radius - margin
    if geom.kind == "cylinder":
        return ((np.linalg.norm(p[:, :2], axis=1) < geom.radius - margin)
                & (np.abs(p[:, 2]) < geom.length / 2.0 - margin))
    if geom.kind == "capsule":
        z = np.clip(p[:, 2], -geom.length / 2.0, geom.length / 2.0)
        return np.linalg.norm(p - np.stack([0 * z, 0 * z, z], 1), axis=1) < geom.radius - margin
    return np.zeros(len(points), dtype=bool)


def sample_geometry_surface(geom: Any, n: int, g: np.random.Generator,
                            ) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points and outward unit normals ``(n, 3)`` on a collision element, in the link frame."""
    if geom.kind == "box":
        p, d = box_surface(np.asarray(geom.size, dtype=float), n, g)
    elif geom.kind == "sphere":
        p, d = sphere_surface(geom.radius, n, g)
    elif geom.kind in ("cylinder", "capsule"):
        p, d = cylinder_surface(geom.radius, geom.length, n, g, geom.kind == "capsule")
    else:
        import trimesh

        mesh = _load_mesh(geom)
        p, face = trimesh.sample.sample_surface(mesh, n, seed=int(g.integers(2 ** 31)))
        d = mesh.face_normals[face]
    R, t = geom.origin[:3, :3], geom.origin[:3, 3]
    return p @ R.T + t, d @ R.T


def sample_union_surface(geoms: list[Any], n: int, g: np.random.Generator, what: str = "link",
                         ) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points uniform on the surface of the union of collision elements, and normals.

    Elements are sampled in proportion to area; points buried inside another element of
    the union are rejected, and the draw repeats (up to 50 rounds) until ``n`` are kept.

    Parameters
    ----------
    geoms : list of Geometry
        At least one collision element (link frame).
    n : int
        Number of samples, >= 1.
    what : str
        Names the union in the error raised when the elements bury each other.

    Returns
    -------
    points, normals : arrays of shape (n, 3)
    """
    areas = np.array([geometry_area(gm) for gm in geoms])
    pts: list[np.ndarray] = []
    nrm: list[np.ndarray] = []
    have = 0
    for _ in range(50):
        counts = g.multinomial(2 * (n - have) + 8, areas / areas.sum())
        for k, (gm, c) in enumerate(zip(geoms, counts, strict=True)):
            if not c:
                continue
            p, d = sample_geometry_surface(gm, int(c), g)
            # drop points buried inside another element of the same link (e.g. the
            # half of a fingertip sphere inside its phalanx cylinder): not on the surface
            keep = np.ones(len(p), dtype=bool)
            for other_k, other in enumerate(geoms):
                if other_k != k:
                    keep &= ~points_inside_geometry(other, p)
            pts.append(p[keep])
            nrm.append(d[keep])
            have += int(keep.sum())
        if have >= n:
            break
    P, N = np.concatenate(pts), np.concatenate(nrm)
    if len(P) < n:
        raise KinematicsError(f"could not sample the surface of {what}: its collision "
                              f"elements are buried inside each other")
    order = g.permutation(len(P))[:n]
    return P[order], N[order]
