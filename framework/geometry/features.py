"""The object model O(v, r) (thesis section 5.2.1, Fig. 5.1).

Every point of a cloud gets an outward normal, principal curvatures ``(k1, k2)`` with
``k1 >= k2 >= 0`` and the first principal direction, and hence a frame ``v = (p, q)``:
``z`` = normal, ``x`` = first principal direction, ``y = z x x`` (right-handed).

Curvatures follow PCL's ``PrincipalCurvaturesEstimation`` (the estimator of Kopicki et
al. 2015 used by the thesis): PCA of the neighbours' normals projected on the tangent
plane, within a radius (1 cm by default); the eigenvectors give the principal directions.
PCL reports the raw eigenvalues of that covariance, which depend on the neighbourhood
size (~ k^2 rho^2 / 4 for a disk of radius rho); we divide each eigenvalue by the variance
of the neighbours' tangent positions along the same direction and take the square root,
which turns it into a curvature in 1/m (a sphere of radius R gives ~1/R, a plane 0) for
any sampling density or radius.

Neighbours come from a uniform voxel grid of cell size = radius (27-cell stencil), and
both passes (normals, then curvatures) are numba-compiled loops; numba is imported
lazily (``pip install mantra[vision]``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.errors import BackendError, ValidationError
from mantra.geometry.pointcloud import load_point_cloud, validate_cloud

_KERNELS: dict[str, Any] = {}


def _numba_kernels() -> dict[str, Any]:
    """Compile (once, cached on disk) and return the numba kernels."""
    if _KERNELS:
        return _KERNELS
    try:
        import numba
    except ImportError:  # pragma: no cover - depends on the environment
        raise BackendError(
            "object-model features need numba; install it with: pip install 'mantra[vision]'"
        ) from None
    from mantra.geometry import _feature_kernels as fk

    _KERNELS.update(fk.compile_kernels(numba))
    return _KERNELS


def build_grid(points: np.ndarray, cell: float) -> tuple[np.ndarray, ...]:
    """Voxel grid of ``points`` ``(N, 3)`` with cubic cells of side ``cell``.

    Returns ``order`` (point indices sorted by cell), ``keys`` (sorted unique cell keys),
    ``starts`` (``len(keys) + 1`` offsets into ``order``), the integer cell coordinates
    ``(N, 3)`` and the grid extents ``(3,)``. Cell lookup is by binary search on ``keys``.
    """
    lo = points.min(axis=0)
    ijk = np.floor((points - lo) / cell).astype(np.int64)
    ext = ijk.max(axis=0) + 3  # one spare cell each side for the stencil
    ijk += 1
    key = ijk[:, 0] + ext[0] * (ijk[:, 1] + ext[1] * ijk[:, 2])
    order = np.argsort(key, kind="stable")
    sk = key[order]
    keys, starts = np.unique(sk, return_index=True)
    starts = np.append(starts, len(sk)).astype(np.int64)
    return order.astype(np.int64), keys, starts, ijk, ext.astype(np.int64)


def check_spans_surface(P: np.ndarray, what: str = "the cloud") -> None:
    """Reject clouds with no surface to grasp: all points (nearly) one point, or on one
    line (spread below 1 um, or below 1e-6 of the largest spread, across it). A flat
    patch (one face seen by one camera) is a surface and is accepted.

    Parameters
    ----------
    P : array of shape (N, 3)
    """
    sd = np.linalg.svd(P - P.mean(axis=0), compute_uv=False) / np.sqrt(len(P))
    if sd[0] < 1e-6:
        raise ValidationError(
            f"{what} has no extent: its {len(P)} points lie within {sd[0]:.1e} m of one "
            "point (a failed capture or a unit error?); pass a cloud of the object's "
            "surface, in metres")
    if sd[1] < max(1e-6, 1e-6 * sd[0]):
        raise ValidationError(
            f"{what} is degenerate: its {len(P)} points lie on a line (spread {sd[0]:.2e} m "
            f"along it, {sd[1]:.1e} m across); a grasp needs a surface: pass a cloud of the "
            "object's surface")


def estimate_features(points: Any, radius: float = 0.01, normals: Any = None,
                      viewpoint: Any = None) -> dict[str, np.ndarray]:
    """Normals, principal curvatures and directions of a cloud (see module doc).

    Parameters
    ----------
    points : array-like of shape (N, 3)
    radius : float, default 0.01
        Neighbourhood radius (metres).
    normals : array-like of shape (N, 3), optional
        Known normals (re-oriented, not re-estimated).
    viewpoint : array-like of shape (3,) or (N, 3), optional
        Orient each normal towards it (the camera that saw the point: one for all
        points, or one per point for a cloud stitched from several views). Default:
        away from the centroid, a fallback for clouds without sensor origins (user
        files) that is wrong on concave parts (a mug's inner wall).

    Returns
    -------
    dict with ``normals`` (N, 3), ``curvatures`` (N, 2), ``directions`` (N, 3),
    ``frames`` (N, 7) and ``n_neighbours`` (N,).
    """
    P = validate_cloud(points, min_points=3)
    if not (np.isfinite(radius) and radius > 0):
        raise ValidationError(f"radius must be a positive number (metres); got {radius!r}")
    check_spans_surface(P)
    N = P.shape[0]
    k = _numba_kernels()
    order, keys, starts, ijk, ext = build_grid(P, float(radius))
    if normals is None:
        nrm = np.empty((N, 3))
        counts = np.empty(N, dtype=np.int64)
        k["normals"](P, order, keys, starts, ijk, ext, float(radius), nrm, counts)
        if np.median(counts) < 5:
            span = float(np.max(np.ptp(P, axis=0)))
            units = (f"; the cloud spans {span:.3g} units: if it is in millimetres, divide "
                     "it by 1000 (mantra works in metres)" if span > 5.0 else "")
            raise ValidationError(
                f"radius={radius} m is too small for this cloud: the median point has "
                f"{int(np.median(counts))} neighbours (need >= 5); increase radius or use a "
                f"denser cloud{units}"
            )
    else:
        nrm = np.array(normals, dtype=np.float64)
        if nrm.shape != P.shape or not np.all(np.isfinite(nrm)):
            raise ValidationError(
                f"normals must be a finite array of shape {P.shape}; got {np.shape(normals)}"
            )
        ln = np.linalg.norm(nrm, axis=1, keepdims=True)
        if np.any(ln < 1e-12):
            bad = np.flatnonzero(ln[:, 0] < 1e-12)
            raise ValidationError(
                f"normals of {len(bad)} points are zero vectors (first: row {int(bad[0])}); "
                "pass unit normals, or no normals to have them estimated")
        nrm /= ln
        counts = np.zeros(N, dtype=np.int64)
    # orientation: towards the viewpoint, else away from the centroid ("outward")
    if viewpoint is not None:
        vp = np.asarray(viewpoint, dtype=float)
        if vp.shape not in ((3,), P.shape) or not np.all(np.isfinite(vp)):
            raise ValidationError(
                f"viewpoint must be a finite array of shape (3,) or {P.shape} (one sensor "
                f"origin per point); got shape {vp.shape}")
        flip = np.einsum("ij,ij->i", nrm, np.broadcast_to(vp, P.shape) - P) < 0
    else:
        flip = np.einsum("ij,ij->i", nrm, P - P.mean(axis=0)) < 0
    nrm[flip] *= -1.0
    curv = np.empty((N, 2))
    dirs = np.empty((N, 3))
    frames = np.empty((N, 7))
    counts2 = np.empty(N, dtype=np.int64)
    k["curvatures"](P, nrm, order, keys, starts, ijk, ext, float(radius), curv, dirs, frames,
                    counts2)
    return {"normals": nrm, "curvatures": curv, "directions": dirs, "frames": frames,
            "n_neighbours": counts2 if normals is not None else counts}


def estimate_normals(points: Any, radius: float = 0.01, viewpoint: Any = None
                     ) -> np.ndarray:
    """Normals ``(N, 3)`` only: the first PCA pass of :func:`estimate_features`, oriented
    the same way (towards ``viewpoint``, else away from the centroid). What Open3D's
    ``estimate_normals`` computes, for a like-for-like comparison."""
    P = validate_cloud(points, min_points=3)
    if not (np.isfinite(radius) and radius > 0):
        raise ValidationError(f"radius must be a positive number (metres); got {radius!r}")
    check_spans_surface(P)
    k = _numba_kernels()
    order, keys, starts, ijk, ext = build_grid(P, float(radius))
    nrm = np.empty((P.shape[0], 3))
    counts = np.empty(P.shape[0], dtype=np.int64)
    k["normals"](P, order, keys, starts, ijk, ext, float(radius), nrm, counts)
    ref = (np.asarray(viewpoint, dtype=float).reshape(3)[None, :] - P if viewpoint is not None
           else P - P.mean(axis=0))
    nrm[np.einsum("ij,ij->i", nrm, ref) < 0] *= -1.0
    return nrm


class ObjectModel:
    """O(v, r): a cloud of feature frames ``v`` (N, 7) with features ``r = (k1, k2)``.

    Build with :meth:`from_points`. Attributes: ``points`` (N, 3), ``normals`` (N, 3)
    (outward), ``curvatures`` (N, 2) ``k1 >= k2``, ``directions`` (N, 3) first principal
    direction, ``frames`` (N, 7) poses ``[p, q]``.
    """

    def __init__(self, points: np.ndarray, normals: np.ndarray, curvatures: np.ndarray,
                 directions: np.ndarray, frames: np.ndarray, radius: float) -> None:
        self.points = points
        self.normals = normals
        self.curvatures = curvatures
        self.directions = directions
        self.frames = frames
        self.radius = radius

    @classmethod
    def from_points(cls, points: Any, radius: float = 0.01, normals: Any = None,
                    viewpoint: Any = None) -> ObjectModel:
        """Compute the object model of a cloud ``(N, 3)`` (see :func:`estimate_features`)."""
        f = estimate_features(points, radius=radius, normals=normals, viewpoint=viewpoint)
        P = validate_cloud(points)
        return cls(P, f["normals"], f["curvatures"], f["directions"], f["frames"], radius)

    def __len__(self) -> int:
        return self.points.shape[0]

    @property
    def principal_directions(self) -> np.ndarray:
        """First and second principal directions ``(N, 2, 3)`` (frame x and y axes)."""
        second = np.cross(self.normals, self.directions)
        return np.stack([self.directions, second], axis=1)

    @property
    def features(self) -> np.ndarray:
        """``r = [k1, k2]`` of every point, shape ``(N, 2)``."""
        return self.curvatures

    def sample(self, n: int, rng: Any = None, weights: Any = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """Draw ``(v, r) ~ O`` with replacement, uniformly or with ``weights`` ``(N,)``.

        Returns
        -------
        poses : array of shape (n, 7)
        features : array of shape (n, 2)
        """
        g = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        N = len(self)
        p = None
        if weights is not None:
            w = np.asarray(weights, dtype=float)
            if w.shape != (N,) or not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
                raise ValidationError(
                    f"weights must be finite, >= 0, not all zero, of shape ({N},); got "
                    f"shape {w.shape}"
                )
            p = w / w.sum()
        if int(n) < 1:
            raise ValidationError(f"n must be >= 1; got {n!r}")
        idx = g.choice(N, size=int(n), p=p)
        return self.frames[idx].copy(), self.curvatures[idx].copy()


def object_model_from_file(path: Any, radius: float = 0.01, viewpoint: Any = None
                           ) -> ObjectModel:
    """Load a cloud (``.ply``/``.pcd``/``.npz``) and build its :class:`ObjectModel`;
    normals stored in the file are re-oriented and used, not re-estimated."""
    points, normals = load_point_cloud(path)
    return ObjectModel.from_points(points, radius=radius, normals=normals, viewpoint=viewpoint)
