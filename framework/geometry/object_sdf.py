"""A penetration-depth grid of an object cloud, for fast batched collision tests.

``D(x)`` approximates the depth of ``x`` inside the object (> 0 inside, < 0 outside near
the surface): the smallest distance behind the tangent planes of the ``k`` nearest cloud
points, ``D(x) = min_k -(x - p_k) . n_k`` with outward normals ``n_k``. Taking the minimum
over several neighbours keeps points just outside an edge outside (the plane of the face
they are in front of wins), and inside the object it is the distance to the nearest face.
``D`` is sampled once on a regular grid over the cloud's bounding box and read by
trilinear interpolation, which is exact for a flat face (``D`` is linear there); points
outside the grid are outside the object.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class DepthGrid:
    """``D`` sampled at ``origin + resolution * (i, j, k)``; shape ``values.shape``."""

    origin: np.ndarray
    resolution: float
    values: np.ndarray

    def depth(self, X: np.ndarray) -> np.ndarray:
        """Trilinear ``max(D(x), 0)`` at points ``(..., 3)`` (0 outside the grid)."""
        shape = X.shape[:-1]
        P = X.reshape(-1, 3)
        u = (P - self.origin) / self.resolution
        n = np.array(self.values.shape)
        inside = np.all((u >= 0) & (u <= n - 1), axis=1)
        out = np.zeros(len(P))
        if not np.any(inside):
            return out.reshape(shape)
        u = u[inside]
        i0 = np.minimum(np.floor(u).astype(np.int64), n - 2)
        f = u - i0
        V = self.values.ravel()
        sy, sz = n[2], 1
        sx = n[1] * n[2]
        base = i0[:, 0] * sx + i0[:, 1] * sy + i0[:, 2]
        fx, fy, fz = f[:, 0], f[:, 1], f[:, 2]
        gx, gy, gz = 1 - fx, 1 - fy, 1 - fz
        val = (V[base] * gx * gy * gz + V[base + sx] * fx * gy * gz
               + V[base + sy] * gx * fy * gz + V[base + sx + sy] * fx * fy * gz
               + V[base + sz] * gx * gy * fz + V[base + sx + sz] * fx * gy * fz
               + V[base + sy + sz] * gx * fy * fz + V[base + sx + sy + sz] * fx * fy * fz)
        out[inside] = np.maximum(val, 0.0)
        return out.reshape(shape)


def depth_grid(points: np.ndarray, normals: np.ndarray, tree: Any = None,
               resolution: float = 0.003, n_neighbours: int = 4,
               max_cells: int = 300_000, max_distance: float = 0.06) -> DepthGrid:
    """Sample ``D`` (see module doc) on a grid over the cloud's bounding box.

    Parameters
    ----------
    points, normals : arrays of shape (N, 3)
        The cloud and its outward unit normals.
    tree : scipy.spatial.cKDTree, optional
        Over ``points`` (built when not given).
    resolution : float, default 0.003
        Cell size (m); coarsened so that the grid has at most ``max_cells`` cells.
    n_neighbours : int, default 4
    max_distance : float, default 0.06
        Cells farther than this from every cloud point are outside (``D = -max_distance``).
        Bounding the neighbour search keeps it fast when the box holds stray points far
        from the object (a kd-tree query far from the data visits many nodes); it must
        exceed the deepest interior point of the objects (half their width).
    """
    from scipy.spatial import cKDTree

    P = np.asarray(points, dtype=float)
    N = np.asarray(normals, dtype=float)
    tree = tree if tree is not None else cKDTree(P)
    lo, hi = P.min(axis=0), P.max(axis=0)
    span = hi - lo
    res = max(float(resolution), float((np.prod(span + 2 * resolution) / max_cells) ** (1 / 3)))
    lo = lo - res
    n = np.ceil((span + 2 * res) / res).astype(int) + 1
    axes = [lo[a] + res * np.arange(n[a]) for a in range(3)]
    C = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    k = max(1, int(n_neighbours))
    _, j = tree.query(C, k=k, distance_upper_bound=max_distance)
    j = j.reshape(len(C), k)
    found = j < len(P)  # missing neighbours come back as index len(P)
    jj = np.where(found, j, 0)
    along = np.einsum("ckj,ckj->ck", C[:, None, :] - P[jj], N[jj])
    D = np.where(found, -along, np.inf).min(axis=1)
    D[~found.any(axis=1)] = -max_distance
    return DepthGrid(lo, res, D.reshape(tuple(n)))


_GRIDS: dict[tuple[Any, ...], DepthGrid] = {}


def cached_depth_grid(points: np.ndarray, normals: np.ndarray, tree: Any = None,
                      resolution: float = 0.003, n_neighbours: int = 4) -> DepthGrid:
    """:func:`depth_grid`, memoised on the cloud's content (a few recent clouds)."""
    P = np.ascontiguousarray(points, dtype=float)
    key = (P.shape, hash(P.tobytes()), hash(np.ascontiguousarray(normals, float).tobytes()),
           float(resolution), int(n_neighbours))
    if key not in _GRIDS:
        if len(_GRIDS) >= 8:
            _GRIDS.pop(next(iter(_GRIDS)))
        _GRIDS[key] = depth_grid(P, normals, tree, resolution, n_neighbours)
    return _GRIDS[key]
