"""The geometry of an imported object: units, collision parts, volume and mass.

Every function takes and returns ``trimesh.Trimesh`` meshes (imported lazily: trimesh
comes with ``mantra[sim]``). Collision geometry is a list of convex parts, because that is
what the engines collide: PyBullet and SAPIEN turn every mesh into its convex hull, so a
non-convex object needs several parts (a compound). The order of preference is

1. the parts the user gives (``*_collision.*`` files, a URDF's collision elements, an
   MJCF's collision geoms), taken as they are;
2. the bodies of the mesh itself, when it is made of closed convex bodies (a V-HACD
   decomposition saved as one OBJ is);
3. the convex hull, when no point of the surface lies deeper than ``concavity`` times the
   bounding-box diagonal inside it (the mesh is convex enough);
4. a convex decomposition: CoACD (``coacd``, the default) or V-HACD (``vhacdx``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from mantra.errors import ValidationError

#: metres per file unit
UNITS: dict[str, float] = {"m": 1.0, "cm": 0.01, "mm": 0.001}
#: an object a hand can grasp: longest side from 1 to 40 cm
GRASPABLE = (0.01, 0.40)
#: a mesh whose longest side is at most this many file units is taken to be in metres
METRES_UP_TO = 1.0


@dataclass
class UnitChoice:
    """The unit of a mesh's coordinates and why it was chosen."""

    unit: str
    scale: float  # metres per file unit
    how: str  # "auto", "option" or "sidecar"
    reason: str


def detect_units(longest: float) -> UnitChoice:
    """The unit that makes a mesh whose longest side is ``longest`` file units a
    graspable object (1-40 cm).

    A mesh up to 1 unit long is taken to be in metres (a 1 m object is not graspable, but
    no other unit makes it so). A longer one is in cm or mm: the one that puts it between
    1 and 40 cm, and when both do (15 units: 15 cm or 1.5 cm), the one nearer the middle
    of that range on a log scale (6.3 cm): cm.
    """
    if not math.isfinite(longest) or longest <= 0:
        raise ValidationError(f"a mesh of size {longest} has no extent")
    if longest <= METRES_UP_TO:
        note = ""
        if not GRASPABLE[0] <= longest <= GRASPABLE[1]:
            note = f"; {100 * longest:.1f} cm is outside 1-40 cm, check it"
        return UnitChoice("m", 1.0, "auto", f"longest side {longest:.4g} units <= 1: metres "
                          f"({100 * longest:.1f} cm){note}")
    mid = math.log(math.sqrt(GRASPABLE[0] * GRASPABLE[1]))

    def badness(u: str) -> tuple[float, float]:
        size = longest * UNITS[u]
        outside = max(0.0, math.log(GRASPABLE[0] / size), math.log(size / GRASPABLE[1]))
        return outside, abs(math.log(size) - mid)

    unit = min(("cm", "mm"), key=badness)
    size = longest * UNITS[unit]
    other = "mm" if unit == "cm" else "cm"
    alt = longest * UNITS[other]
    note = (f"; {other} ({100 * alt:.1f} cm) would also be graspable, check it"
            if GRASPABLE[0] <= alt <= GRASPABLE[1] else "")
    if badness(unit)[0] > 0:
        note = f"; no unit makes it 1-40 cm, check it{note}"
    return UnitChoice(unit, UNITS[unit], "auto", f"longest side {longest:.4g} units > 1: "
                      f"{unit} ({100 * size:.1f} cm){note}")


# -- reading ----------------------------------------------------------------------------


def _trimesh() -> Any:
    try:
        import trimesh
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ValidationError("importing meshes needs trimesh: pip install -c "
                              "requirements.lock 'mantra[sim]'") from exc
    return trimesh


def load_mesh(path: str | Path, parts: bool = False) -> Any:
    """The triangles of a mesh file, in its own units: one ``Trimesh`` (``parts=False``)
    or a list, one per ``o`` group of an OBJ / mesh of a GLB (``parts=True``).

    Raises
    ------
    ValidationError
        Unreadable file or no triangles (e.g. a PLY point cloud), naming the file.
    """
    trimesh = _trimesh()
    p = Path(path)
    fix = "fix or re-export it, or remove it from the folder"
    try:
        kw: dict[str, Any] = {"split_objects": True, "group_material": False} if (
            parts and p.suffix.lower() == ".obj") else {}
        loaded = trimesh.load(str(p), force=None if parts else "mesh", **kw)
    except Exception as exc:  # trimesh raises many kinds on a broken file
        raise ValidationError(f"mesh {str(p)!r} cannot be read ({type(exc).__name__}: "
                              f"{' '.join(str(exc).split())[:200]}); {fix}") from None
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh)]
    elif isinstance(loaded, trimesh.Trimesh):
        meshes = [loaded]
    else:
        meshes = []
    meshes = [m for m in meshes if len(m.faces)]
    if not meshes:
        raise ValidationError(f"mesh {str(p)!r} holds no triangles (a point cloud or an "
                              f"empty file?); {fix}")
    for m in meshes:
        if not np.all(np.isfinite(m.vertices)):
            raise ValidationError(f"mesh {str(p)!r} has non-finite vertices; {fix}")
    if parts:
        return meshes
    return meshes[0] if len(meshes) == 1 else trimesh.util.concatenate(meshes)


def from_arrays(V: np.ndarray, F: np.ndarray) -> Any:
    """A ``Trimesh`` of vertices ``V (n, 3)`` and triangles ``F (m, 3)``."""
    return _trimesh().Trimesh(np.asarray(V, dtype=float), np.asarray(F, dtype=np.int64))


def merge(meshes: list[Any]) -> Any:
    """One mesh of several."""
    return meshes[0] if len(meshes) == 1 else _trimesh().util.concatenate(meshes)


# -- convexity and collision parts --------------------------------------------------------


def hull_equations(points: np.ndarray) -> np.ndarray:
    """Facet planes ``(k, 4)`` of the convex hull of ``points (n, 3)``: ``n . x + d <= 0``
    inside. A flat point set raises :class:`ValidationError`."""
    try:
        return ConvexHull(np.asarray(points, dtype=float)).equations
    except (QhullError, ValueError) as exc:
        raise ValidationError(f"the geometry is flat or degenerate (no volume): "
                              f"{' '.join(str(exc).split())[:120]}") from None


def concavity(mesh: Any, n: int = 4000, seed: int = 0) -> float:
    """How far (in the mesh's units) the convex hull strays from the surface: 0 for a
    convex mesh; the depth of a mug's inside, of an L's notch.

    For a closed mesh, the largest distance from the hull's surface to the mesh's (what a
    hull collision would add: an L's notch filled in). An open mesh's hull also covers its
    holes, so there it is the largest depth of the surface inside the hull instead (a scan
    missing its bottom is convex if the rest of it is).
    """
    from scipy.spatial import cKDTree

    trimesh = _trimesh()
    eq = hull_equations(mesh.vertices)
    P = np.asarray(trimesh.sample.sample_surface(mesh, n, seed=seed)[0])
    P = np.concatenate([P, np.asarray(mesh.vertices)[:: max(1, len(mesh.vertices) // n)]])
    depth = np.empty(len(P))
    for i in range(0, len(P), 2000):  # distance to the nearest hull plane, inside >= 0
        depth[i:i + 2000] = (-(P[i:i + 2000] @ eq[:, :3].T + eq[:, 3])).min(axis=1)
    out = float(max(depth.max(), 0.0))
    if mesh.is_watertight:
        H = np.asarray(trimesh.sample.sample_surface(mesh.convex_hull, n, seed=seed)[0])
        dense = np.asarray(trimesh.sample.sample_surface(mesh, 20 * n, seed=seed + 1)[0])
        spacing = math.sqrt(mesh.area / len(dense))  # the samples' resolution
        gap = float(cKDTree(dense).query(H)[0].max())
        out = max(out, gap - spacing if gap > 2 * spacing else 0.0)
    return out


def convex_hull(mesh: Any) -> Any:
    """The convex hull of a mesh (of its vertices)."""
    hull_equations(mesh.vertices)  # a clear error for flat geometry
    return mesh.convex_hull


def convex_bodies(mesh: Any, tol: float) -> list[Any] | None:
    """The bodies of ``mesh`` when it has several and each is closed and convex (within
    ``tol`` of its hull): a decomposition saved as one mesh. Else ``None``."""
    if mesh.body_count < 2:
        return None
    bodies = mesh.split(only_watertight=False)
    if len(bodies) < 2 or len(bodies) > 64:
        return None
    for b in bodies:
        if not b.is_watertight or len(b.vertices) < 4 or concavity(b, n=500) > tol:
            return None
    return [convex_hull(b) for b in bodies]


def decompose(mesh: Any, method: str, concavity_ratio: float, max_parts: int,
              seed: int = 0) -> list[Any]:
    """Convex parts of a non-convex mesh with CoACD (``method="coacd"``) or V-HACD
    (``"vhacd"``); each part is returned as its convex hull.

    ``concavity_ratio`` is CoACD's threshold (largest concavity of a part, as a fraction of
    the bounding-box diagonal); V-HACD gets ``max_parts`` hulls and, for an open mesh, its
    ray-cast fill (flood fill leaks through holes).
    """
    trimesh = _trimesh()
    V, F = np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)
    if method == "coacd":
        try:
            import coacd
        except ImportError:
            raise ValidationError(
                "convex decomposition with CoACD needs the 'coacd' package: pip install -c "
                "requirements.lock 'mantra[sim]' (or choose --collision vhacd or hull)"
            ) from None
        coacd.set_log_level("error")
        res = coacd.run_coacd(coacd.Mesh(V, F), threshold=float(concavity_ratio),
                              max_convex_hull=int(max_parts), seed=int(seed),
                              preprocess_mode="auto")
        raw = [trimesh.Trimesh(np.asarray(v), np.asarray(f)) for v, f in res]
    elif method == "vhacd":
        try:
            kw = {"maxConvexHulls": int(max_parts), "findBestPlane": True,
                  "fillMode": "flood" if mesh.is_watertight else "raycast"}
            raw = [trimesh.Trimesh(**d) for d in
                   trimesh.decomposition.convex_decomposition(mesh, **kw)]
        except ImportError:
            raise ValidationError(
                "convex decomposition with V-HACD needs the 'vhacdx' package: pip install "
                "-c requirements.lock vhacdx (or choose --collision coacd or hull)") from None
    else:
        raise ValidationError(f"unknown decomposition {method!r}; use coacd or vhacd")
    parts = []
    for r in raw:
        if len(r.vertices) < 4:
            continue
        try:
            hull_equations(r.vertices)
        except ValidationError:
            continue  # a flat sliver
        parts.append(r.convex_hull)
    if not parts:
        raise ValidationError(f"{method} returned no convex part")
    total = sum(p.volume for p in parts)
    return [p for p in parts if p.volume > 1e-4 * total] or parts


@dataclass
class Collision:
    """Collision parts (convex meshes, object frame, metres) and how they were made."""

    parts: list[Any]
    method: str  # provided, urdf, mjcf, bodies, hull, coacd, vhacd
    notes: list[str] = field(default_factory=list)


# -- volume, centre of mass ----------------------------------------------------------------


def union_volume(parts: list[Any], n: int = 200_000, seed: int = 0) -> tuple[float, np.ndarray]:
    """Volume and centroid of the union of convex ``parts`` (overlaps counted once).

    One convex part: exact. Several: Monte Carlo over their bounding box, ``n`` points
    (relative error ~ 1 / sqrt(n * fill), well under 1 % here)."""
    if len(parts) == 1:
        return float(parts[0].volume), np.asarray(parts[0].center_mass, dtype=float)
    eqs = [hull_equations(p.vertices) for p in parts]
    lo = np.min([p.bounds[0] for p in parts], axis=0)
    hi = np.max([p.bounds[1] for p in parts], axis=0)
    rng = np.random.default_rng(seed)
    X = lo + (hi - lo) * rng.random((n, 3))
    inside = np.zeros(n, dtype=bool)
    for eq in eqs:
        todo = ~inside
        inside[todo] = np.all(X[todo] @ eq[:, :3].T + eq[:, 3] <= 1e-12, axis=1)
    frac = inside.mean()
    if frac == 0:
        raise ValidationError("the collision parts have no volume")
    return float(frac * np.prod(hi - lo)), X[inside].mean(axis=0)


def surface_samples(meshes: list[Any], n: int, seed: int = 0) -> np.ndarray:
    """``n`` points spread over the surfaces of ``meshes`` by area, ``(n, 3)``."""
    m = merge(meshes)
    return np.asarray(_trimesh().sample.sample_surface(m, n, seed=seed)[0], dtype=float)


def surface_gap(visual: Any, parts: list[Any], n: int = 3000, seed: int = 0
                ) -> tuple[float, float]:
    """How far the visual surface is from the collision surface: the 95th percentile and
    the largest distance (metres) over ``n`` visual samples.

    A sample outside every part is as far as the nearest part's farthest face plane (exact
    off the parts' edges); one inside a single convex part, as far as that part's nearest
    face plane; one inside a compound, as far as the nearest of dense collision samples.
    """
    from scipy.spatial import cKDTree

    P = surface_samples([visual], n, seed)
    signed = np.stack([(P @ eq[:, :3].T + eq[:, 3]).max(axis=1)
                       for eq in (hull_equations(p.vertices) for p in parts)], axis=1)
    inside = (signed < -1e-7).any(axis=1)  # strictly inside a part (on one: distance 0)
    d = np.where(inside, 0.0, np.maximum(signed.min(axis=1), 0.0))
    if inside.any():
        if len(parts) == 1:
            d[inside] = -signed[inside, 0]
        else:
            C = surface_samples(parts, 20 * n, seed + 1)
            d[inside] = cKDTree(C).query(P[inside])[0]
    return float(np.percentile(d, 95)), float(d.max())


def filled_fraction(visual: Any, parts: list[Any], depth: float, n: int = 3000,
                    seed: int = 0) -> float:
    """The fraction of the visual surface (``n`` samples by area) lying more than ``depth``
    (metres, file units) inside a collision part: a collision geometry that fills a cavity
    the visual mesh shows open (a cup filled to its rim, a hollow base closed) puts its
    inner surface there, where a simulated camera sees a surface the physics has not."""
    P = surface_samples([visual], n, seed)
    signed = np.stack([(P @ eq[:, :3].T + eq[:, 3]).max(axis=1)
                       for eq in (hull_equations(p.vertices) for p in parts)], axis=1)
    return float((signed.min(axis=1) < -depth).mean())


def inertia_diagonal(parts: list[Any], mass: float) -> np.ndarray:
    """Inertia diagonal (kg m^2) about the centre of mass of the parts' hull with ``mass``
    (what the backends give the object, :func:`mantra.kinematics.urdf_geometry.hull_inertia`)."""
    hull = merge(parts).convex_hull
    hull.density = mass / hull.volume
    return np.clip(np.diag(np.asarray(hull.moment_inertia)), 1e-9, None)
