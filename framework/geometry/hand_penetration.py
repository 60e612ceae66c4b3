"""How deep each hand link is inside an object cloud (and a support plane), batched.

The measurement behind the collision expert (thesis eq. 5.19, Kopicki et al. 2015) and
everything else that has to know whether a hand configuration penetrates an object:
closing a demonstrated hand onto the object (:mod:`mantra.grasp.demo_builder`), recording
a demonstration (:mod:`mantra.grasp.recording`) and closing synthesised grasps to contact
(:mod:`mantra.grasp.contact_closure`). It lives below the plugins so the kernel measures
penetration without creating an expert by name; the ``collision`` expert plugin is
``-k * sum_links depth``.

Every hand link is represented by points sampled on its collision geometry (meshes
included). With ``method="sdf"`` (default) the depth of each such point inside the object
is read from a penetration-depth grid of the cloud built once per object
(:mod:`mantra.geometry.object_sdf`: the distance behind the tangent planes of the nearest
cloud points, trilinearly interpolated), so measuring a batch is a few array lookups.

With ``method="points"`` two KD-tree tests are used instead, the deeper one counting per
link: (1) object points inside the collision primitives (boxes, cylinders, spheres,
capsules) of the ``primitive_links``, at their distance to the primitive's surface, found
by a ball query around each primitive; (2) link surface points behind the tangent plane
of their nearest object point (``(x - p) . n < 0``, ``n`` the outward normal), provided
the offset is mostly along that normal (tangential part below twice the cloud spacing)
and the point is also behind the planes of its other nearest object points -- near an
edge, a point outside one face can have its nearest neighbour on the other face -- the
depth being the smallest of those plane distances.

Optionally a support plane (table) ``z = table_height`` is penetrated by points below it.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from mantra.errors import ValidationError
from mantra.geometry.hand_surface import (
    link_primitives,
    link_surface,
    primitive_penetration,
)
from mantra.geometry.object_sdf import cached_depth_grid


class HandPenetration:
    """Deepest penetration of each hand link into an object cloud.

    Parameters
    ----------
    method : {"sdf", "points"}, default "sdf"
        Depth-grid lookups, or per-query KD-tree tests (slower, no grid).
    n_per_link : int, default 256
        Surface samples per link.
    resolution : float, default 0.003
        Cell size (m) of the depth grid (``method="sdf"``).
    band : float, default 0.04
        Points farther than this (m) from every object point are not tested (the normal of
        a distant point says nothing about inside/outside).
    n_neighbours : int, default 4
        A link point is inside only if it is behind the tangent planes of all its
        ``n_neighbours`` nearest object points (one neighbour misjudges points near edges).
    primitive_links : {"contact", "all", "none"}, default "contact"
        Links also tested by the exact primitive test (1) with ``method="points"``: the
        contact links, whose penetration decides contact, by default.
    table_height : float or None, default None
        Height of a support plane under the object; ``None`` for no plane.

    The KD-tree and the depth grid of the last object measured are kept, so repeated
    calls on one object are cheap.
    """

    def __init__(self, *, method: Literal["sdf", "points"] = "sdf", n_per_link: int = 256,
                 resolution: float = 0.003, band: float = 0.04, n_neighbours: int = 4,
                 primitive_links: Literal["contact", "all", "none"] = "contact",
                 table_height: float | None = None) -> None:
        if method not in ("sdf", "points"):
            raise ValidationError(f"penetration method {method!r}: use 'sdf' or 'points'")
        if primitive_links not in ("contact", "all", "none"):
            raise ValidationError(f"primitive_links {primitive_links!r}: use 'contact', "
                                  "'all' or 'none'")
        self.method, self.n_per_link, self.resolution = method, int(n_per_link), resolution
        self.band, self.n_neighbours = band, int(n_neighbours)
        self.primitive_links, self.table_height = primitive_links, table_height
        self._tree_key: Any = None
        self._tree: Any = None
        self._spacing = 0.0
        self._lo = self._hi = np.zeros(3)
        self._grid: Any = None

    def _cloud(self, object_model: Any) -> tuple[Any, np.ndarray, np.ndarray]:
        from scipy.spatial import cKDTree

        P = np.asarray(object_model.points, dtype=float)
        key = (id(object_model), P.shape, float(P.sum()))
        if self._tree_key != key:
            self._tree, self._tree_key = cKDTree(P), key
            nn = self._tree.query(P[:: max(1, len(P) // 500)], k=2)[0][:, 1]
            self._spacing = float(np.median(nn))
            self._lo, self._hi = P.min(axis=0), P.max(axis=0)
            self._grid = None
        return self._tree, P, np.asarray(object_model.normals, dtype=float)

    def depth(self, hand: Any, object_model: Any, link_poses: np.ndarray) -> np.ndarray:
        """Deepest penetration (m) of each link with geometry, ``(B, n_links_with_geometry)``.

        ``object_model`` has ``points`` and outward ``normals`` (``(P, 3)`` each);
        ``link_poses`` are the world link poses of B hand configurations, as
        ``GraspBatch.world_link_poses(hand)`` gives them."""

        surf = link_surface(hand, None, n_per_link=self.n_per_link)
        X = surf.world_points(link_poses)  # (B, M, 3)
        B, M = X.shape[:2]
        tree, P, N = self._cloud(object_model)
        if self.method == "sdf":
            if self._grid is None:
                self._grid = cached_depth_grid(P, N, tree, self.resolution, self.n_neighbours)
            depth = self._grid.depth(X)  # (B, M)
            if self.table_height is not None:
                depth = np.maximum(depth, np.maximum(0.0, self.table_height - X[..., 2]))
            starts = np.flatnonzero(np.r_[True, np.diff(surf.owner) != 0])
            out = np.zeros((B, len(surf.links)))
            out[:, np.unique(surf.owner)] = np.maximum.reduceat(depth, starts, axis=1)
            return out
        flat = X.reshape(-1, 3)
        depth = np.zeros(B * M)
        # only points inside the cloud's bounding box can be inside the object
        m = 2.0 * self._spacing
        inside = np.all((flat >= self._lo - m) & (flat <= self._hi + m), axis=1)
        cand = np.nonzero(inside)[0]
        if len(cand):
            k = self.n_neighbours
            d, j = tree.query(flat[cand], k=k, distance_upper_bound=self.band)
            d, j = d.reshape(len(cand), k), j.reshape(len(cand), k)
            valid = np.isfinite(d)
            jj = np.where(valid, j, 0)
            off = flat[cand][:, None, :] - P[jj]  # (C, k, 3)
            along = np.einsum("ckj,ckj->ck", off, N[jj])
            tangential = np.linalg.norm(off - along[..., None] * N[jj], axis=2)
            # behind every neighbour's tangent plane, and near the nearest one's normal line
            behind = np.where(valid, -along, np.inf).min(axis=1)
            ok = valid[:, 0] & (tangential[:, 0] <= 2.0 * self._spacing) & np.isfinite(behind)
            depth[cand] = np.where(ok, np.maximum(0.0, behind), 0.0)
        depth = depth.reshape(B, M)
        if self.table_height is not None:
            depth = np.maximum(depth, np.maximum(0.0, self.table_height - X[..., 2]))
        starts = np.flatnonzero(np.r_[True, np.diff(surf.owner) != 0])
        per_link = np.maximum.reduceat(depth, starts, axis=1)  # links of surf.links order
        present = np.unique(surf.owner)  # reduceat rows follow the links that have samples
        out = np.zeros((B, len(surf.links)))
        out[:, present] = per_link
        if self.primitive_links != "none":
            names = (surf.links if self.primitive_links == "all" else
                     tuple(ln for ln in surf.links if ln in set(hand.contact_links)))
            prims = link_primitives(hand, names)
            inside = primitive_penetration(prims, link_poses, tree, P, (self._lo, self._hi))
            cols = [surf.links.index(ln) for ln in prims.links]
            out[:, cols] = np.maximum(out[:, cols], inside)
        return out


class PointCloud:
    """A bare ``points`` / ``normals`` pair, the object model :meth:`HandPenetration.depth`
    needs when there is no fitted object model (a demonstration's cloud)."""

    def __init__(self, points: Any, normals: Any) -> None:
        self.points = np.asarray(points, dtype=float)
        self.normals = np.asarray(normals, dtype=float)
