"""Collision expert (Kopicki et al. 2015; thesis eq. 5.19): ``W(h) = exp(-k * depth)``.

Every hand link is represented by points sampled on its collision geometry (meshes
included). With ``method="sdf"`` (default) the depth of each such point inside the object
is read from a penetration-depth grid of the cloud built once per object
(:mod:`mantra.geometry.object_sdf`: the distance behind the tangent planes of the nearest
cloud points, trilinearly interpolated), so scoring a batch is a few array lookups.

With ``method="points"`` two KD-tree tests are used instead, the deeper one counting per
link: (1) object points inside the collision primitives (boxes, cylinders, spheres,
capsules) of the ``primitive_links``, at their distance to the primitive's surface, found
by a ball query around each primitive; (2) link surface points behind the tangent plane
of their nearest object point (``(x - p) . n < 0``, ``n`` the outward normal), provided
the offset is mostly along that normal (tangential part below twice the cloud spacing)
and the point is also behind the planes of its other nearest object points -- near an
edge, a point outside one face can have its nearest neighbour on the other face -- the
depth being the smallest of those plane distances.

The log-value is ``-k * sum_links max_depth(link)``: collisions are penalised
exponentially by the degree of penetration of any link, softly, so optimisation can push
a hand out of the object. Optionally a support plane (table) ``z = table_height`` is
penetrated by points below it.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.geometry.hand_surface import (
    link_primitives,
    link_surface,
    primitive_penetration,
)
from mantra.geometry.object_sdf import cached_depth_grid
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps


class CollisionExpert(BaseExpert):
    """Soft expert penalising penetration of the object cloud (and table) by any link.

    Parameters
    ----------
    penalty : float, default 5000.0
        ``k`` in 1/m: a 1 mm penetration costs ``-5`` in log-value.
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
    """

    name: ClassVar[str] = "collision"
    hard: ClassVar[bool] = False

    class Params(Params):
        penalty: float = Field(5000.0, gt=0)
        method: Literal["sdf", "points"] = "sdf"
        n_per_link: int = Field(256, ge=1)
        resolution: float = Field(0.003, gt=0)
        band: float = Field(0.04, gt=0)
        n_neighbours: int = Field(4, ge=1)
        primitive_links: Literal["contact", "all", "none"] = "contact"
        table_height: float | None = None

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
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

    def penetration(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """Deepest penetration (m) of each link with geometry, ``(B, n_links_with_geometry)``."""

        hand = context.require("hand", self.name)
        obj = context.require("object_model", self.name)
        validate_grasps(grasps, len(hand.joint_names))
        surf = link_surface(hand, None, n_per_link=self.params.n_per_link)
        X = surf.world_points(grasps.world_link_poses(hand))  # (B, M, 3)
        B, M = X.shape[:2]
        tree, P, N = self._cloud(obj)
        if self.params.method == "sdf":
            if self._grid is None:
                self._grid = cached_depth_grid(P, N, tree, self.params.resolution,
                                               self.params.n_neighbours)
            depth = self._grid.depth(X)  # (B, M)
            if self.params.table_height is not None:
                depth = np.maximum(depth, np.maximum(0.0, self.params.table_height - X[..., 2]))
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
            k = self.params.n_neighbours
            d, j = tree.query(flat[cand], k=k, distance_upper_bound=self.params.band)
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
        if self.params.table_height is not None:
            depth = np.maximum(depth, np.maximum(0.0, self.params.table_height - X[..., 2]))
        starts = np.flatnonzero(np.r_[True, np.diff(surf.owner) != 0])
        per_link = np.maximum.reduceat(depth, starts, axis=1)  # links of surf.links order
        present = np.unique(surf.owner)  # reduceat rows follow the links that have samples
        out = np.zeros((B, len(surf.links)))
        out[:, present] = per_link
        if self.params.primitive_links != "none":
            names = (surf.links if self.params.primitive_links == "all" else
                     tuple(ln for ln in surf.links if ln in set(hand.contact_links)))
            prims = link_primitives(hand, names)
            inside = primitive_penetration(prims, grasps.world_link_poses(hand), tree, P,
                                           (self._lo, self._hi))
            cols = [surf.links.index(ln) for ln in prims.links]
            out[:, cols] = np.maximum(out[:, cols], inside)
        return out

    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        return -self.params.penalty * self.penetration(grasps, context).sum(axis=1)


@hookimpl
def mantra_register(registry):
    registry.add("expert", CollisionExpert)
