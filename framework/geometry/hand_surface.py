"""Hand link surfaces for contact and collision reasoning.

Links are represented by points sampled on their collision geometry
(``hand.sample_link_surface``), drawn once per hand with a fixed seed so everything built
on them is deterministic, and moved to the world by batched forward kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import chain
from typing import Any

import numpy as np

from mantra.errors import KinematicsError
from mantra.geometry import se3

_CACHE: dict[tuple[Any, ...], Any] = {}


def _hand_key(hand: Any) -> tuple[Any, ...]:
    params = hand.get_params() if hasattr(hand, "get_params") else {}
    return (type(hand).__module__, type(hand).__qualname__, getattr(hand, "name", ""),
            repr(sorted(params.items())))


def surface_links(hand: Any) -> list[str]:
    """Links of ``hand`` that have collision geometry (in ``hand.link_names`` order)."""
    key = ("links",) + _hand_key(hand)
    if key not in _CACHE:
        out = []
        for ln in hand.link_names:
            geoms = hand.collision_geometry(ln) if hasattr(hand, "collision_geometry") else [1]
            if geoms:
                out.append(ln)
        _CACHE[key] = out
    return list(_CACHE[key])


@dataclass(frozen=True)
class LinkSurface:
    """Surface samples of a set of links, concatenated.

    Attributes
    ----------
    links : list of str
    link_index : int array of shape (M,)
        Index into ``hand.link_names`` of the link each sample belongs to.
    owner : int array of shape (M,)
        Index into ``links`` of each sample.
    points, normals : arrays of shape (M, 3)
        In the frame of their link.
    """

    links: tuple[str, ...]
    link_index: np.ndarray
    owner: np.ndarray
    points: np.ndarray
    normals: np.ndarray

    def world_points(self, link_poses: np.ndarray) -> np.ndarray:
        """Samples in the world for link poses ``(B, n_links, 7)``: ``(B, M, 3)``."""
        LP = np.asarray(link_poses, dtype=float)
        B, L = LP.shape[:2]
        used = np.unique(self.link_index)  # rotation matrices per link, not per sample
        R = se3.to_matrix(LP[:, used].reshape(-1, 7))[:, :3, :3].reshape(B, len(used), 3, 3)
        out = np.empty((B, len(self.points), 3))
        for u, li in enumerate(used):
            m = self.link_index == li
            out[:, m] = self.points[m] @ np.swapaxes(R[:, u], 1, 2) + LP[:, li, None, :3]
        return out


def link_surface(hand: Any, links: list[str] | tuple[str, ...] | None = None,
                 n_per_link: int = 64, seed: int = 0) -> LinkSurface:
    """Deterministic surface samples of ``links`` (default: every link with geometry)."""
    links = tuple(links if links is not None else surface_links(hand))
    key = ("surface", links, int(n_per_link), int(seed)) + _hand_key(hand)
    if key not in _CACHE:
        rng = np.random.default_rng(seed)
        names = list(hand.link_names)
        pts, nrm, li, own = [], [], [], []
        for k, ln in enumerate(links):
            try:
                out = hand.sample_link_surface(ln, n_per_link, rng)
            except KinematicsError:
                continue  # a link without collision geometry cannot touch anything
            p, d = (out if isinstance(out, tuple) else (out, np.zeros_like(out)))
            pts.append(np.asarray(p, dtype=float))
            nrm.append(np.asarray(d, dtype=float))
            li.append(np.full(len(p), names.index(ln)))
            own.append(np.full(len(p), k))
        if not pts:
            raise KinematicsError(f"none of the links {list(links)} of hand "
                                  f"{getattr(hand, 'name', '?')!r} has collision geometry")
        _CACHE[key] = LinkSurface(links, np.concatenate(li), np.concatenate(own),
                                  np.concatenate(pts), np.concatenate(nrm))
    return _CACHE[key]


def link_hull_points(hand: Any, links: list[str] | tuple[str, ...] | None = None,
                     max_per_link: int = 1024) -> LinkSurface:
    """The convex-hull vertices of each link's collision elements (default: every link
    with geometry; ``hand.link_hull_vertices``), in their link frames, as a
    :class:`LinkSurface` (zero normals).

    A convex body's lowest point along any direction is one of its hull's vertices, so
    these give a link's extreme points exactly where random surface samples
    (:func:`link_surface`) fall short of them: 64 samples on a 75 mm gripper housing miss
    its lowest point by several millimetres. Hulls with more than ``max_per_link``
    vertices keep an even subset of them.
    """
    links = tuple(links if links is not None else surface_links(hand))
    key = ("hull", links, int(max_per_link)) + _hand_key(hand)
    if key not in _CACHE:
        names = list(hand.link_names)
        pts, li, own = [], [], []
        for k, ln in enumerate(links):
            V = np.asarray(hand.link_hull_vertices(ln), dtype=float).reshape(-1, 3)
            if not len(V):
                continue
            if len(V) > max_per_link:
                V = V[np.linspace(0, len(V) - 1, max_per_link).astype(int)]
            pts.append(V)
            li.append(np.full(len(V), names.index(ln)))
            own.append(np.full(len(V), k))
        if not pts:
            raise KinematicsError(f"none of the links {list(links)} of hand "
                                  f"{getattr(hand, 'name', '?')!r} has collision geometry")
        P = np.concatenate(pts)
        _CACHE[key] = LinkSurface(links, np.concatenate(li), np.concatenate(own), P,
                                  np.zeros_like(P))
    return _CACHE[key]


def link_extreme_surface(hand: Any, n_per_link: int = 64) -> LinkSurface:
    """:func:`link_surface` of every link with geometry plus each link's hull vertices
    (:func:`link_hull_points`): surface samples that include every link's extreme
    points, for the lowest point of a hand above a plane."""
    key = ("extreme", int(n_per_link)) + _hand_key(hand)
    if key not in _CACHE:
        a = link_surface(hand, None, n_per_link=n_per_link)
        b = link_hull_points(hand, a.links)
        order = np.argsort(np.r_[a.owner, b.owner], kind="stable")  # samples link by link
        _CACHE[key] = LinkSurface(
            a.links, np.r_[a.link_index, b.link_index][order], np.r_[a.owner, b.owner][order],
            np.r_[a.points, b.points][order], np.r_[a.normals, b.normals][order])
    return _CACHE[key]


def world_link_poses(hand: Any, wrist_poses: np.ndarray, joints: np.ndarray) -> np.ndarray:
    """``fk(h)`` of eq. 5.16: world poses ``(B, n_links, 7)`` of every link.

    Parameters
    ----------
    wrist_poses : array of shape (B, 7)
    joints : array of shape (B, n_joints)
    """
    W = np.asarray(wrist_poses, dtype=float)
    fk = np.asarray(hand.forward_kinematics(np.asarray(joints, dtype=float)))
    B, L = fk.shape[:2]
    out = se3.compose(np.repeat(W, L, axis=0), fk.reshape(-1, 7))
    return out.reshape(B, L, 7)


def world_link_surfaces(hand: Any, wrist_pose: np.ndarray, joints: np.ndarray,
                        links: list[str] | None = None, n: int = 200) -> dict[str, np.ndarray]:
    """World-frame surface samples ``(n, 3)`` of ``links`` (default: contact links) at one
    hand posture ``(wrist_pose (7,), joints (n_joints,))``."""
    links = list(links if links is not None else hand.contact_links)
    surf = link_surface(hand, links, n_per_link=n)
    poses = world_link_poses(hand, np.asarray(wrist_pose, float)[None],
                             np.asarray(joints, float)[None])
    world = surf.world_points(poses)[0]
    return {ln: world[surf.owner == k] for k, ln in enumerate(surf.links)
            if np.any(surf.owner == k)}


#: primitive kinds handled exactly by :func:`primitive_penetration`
_KINDS = {"box": 0, "cylinder": 1, "sphere": 2, "capsule": 3}


@dataclass(frozen=True)
class LinkPrimitives:
    """Box/cylinder/sphere/capsule collision elements of a set of links.

    Attributes
    ----------
    links : tuple of str
    link_index : int array (G,)
        Index into ``hand.link_names``.
    owner : int array (G,)
        Index into ``links``.
    kind : int array (G,)
        0 box, 1 cylinder, 2 sphere, 3 capsule.
    origin : array (G, 4, 4)
        Element frame in its link frame.
    extent : array (G, 3)
        Box half sizes; cylinder/capsule ``(radius, half length, 0)``; sphere ``(r, 0, 0)``.
    bound : array (G,)
        Radius of a sphere about the element's centre containing it.
    """

    links: tuple[str, ...]
    link_index: np.ndarray
    owner: np.ndarray
    kind: np.ndarray
    origin: np.ndarray
    extent: np.ndarray
    bound: np.ndarray


def link_primitives(hand: Any, links: list[str] | tuple[str, ...] | None = None) -> LinkPrimitives:
    """The primitive collision elements of ``links`` (meshes are left out)."""
    links = tuple(links if links is not None else surface_links(hand))
    key = ("primitives", links) + _hand_key(hand)
    if key not in _CACHE:
        names = list(hand.link_names)
        rows = []
        for k, ln in enumerate(links):
            for gm in hand.collision_geometry(ln):
                if gm.kind not in _KINDS:
                    continue
                if gm.kind == "box":
                    ext = np.asarray(gm.size, dtype=float) / 2
                    bound = float(np.linalg.norm(ext))
                elif gm.kind == "sphere":
                    ext = np.array([gm.radius, 0.0, 0.0])
                    bound = float(gm.radius)
                else:
                    ext = np.array([gm.radius, gm.length / 2, 0.0])
                    bound = float(np.hypot(gm.radius, gm.length / 2) + (
                        gm.radius if gm.kind == "capsule" else 0.0))
                rows.append((names.index(ln), k, _KINDS[gm.kind], np.asarray(gm.origin, float),
                             ext, bound))
        if rows:
            li, own, kd, org, ext, bd = zip(*rows, strict=True)
            prim = LinkPrimitives(links, np.array(li), np.array(own), np.array(kd),
                                  np.stack(org), np.stack(ext), np.array(bd))
        else:
            prim = LinkPrimitives(links, np.zeros(0, int), np.zeros(0, int), np.zeros(0, int),
                                  np.zeros((0, 4, 4)), np.zeros((0, 3)), np.zeros(0))
        _CACHE[key] = prim
    return _CACHE[key]


def _element_depth(x: np.ndarray, prims: LinkPrimitives, g: Any) -> np.ndarray:
    """Signed depth (> 0 inside) of points ``x`` (n, 3), in element frames, in element(s)
    ``g`` (one index, or one per point)."""
    ext, code = prims.extent[g], prims.kind[g]
    if np.ndim(g) == 0:
        ext, code = np.broadcast_to(ext, x.shape), np.full(len(x), int(code))
    d = np.empty(len(x))
    for c in np.unique(code):
        m = code == c
        xm, em = (x, ext) if m.all() else (x[m], ext[m])
        if c == 0:  # box
            v = np.min(em - np.abs(xm), axis=1)
        elif c == 1:  # cylinder along z
            v = np.minimum(em[:, 0] - np.hypot(xm[:, 0], xm[:, 1]), em[:, 1] - np.abs(xm[:, 2]))
        elif c == 2:  # sphere
            v = em[:, 0] - np.sqrt(np.einsum("ij,ij->i", xm, xm))
        else:  # capsule: distance to the axis segment
            zc = np.clip(xm[:, 2], -em[:, 1], em[:, 1])
            v = em[:, 0] - np.sqrt(xm[:, 0] ** 2 + xm[:, 1] ** 2 + (xm[:, 2] - zc) ** 2)
        if m.all():
            d = v
        else:
            d[m] = v
    return d


def primitive_penetration(prims: LinkPrimitives, link_poses: np.ndarray, tree: Any,
                          points: np.ndarray, bounds: tuple[np.ndarray, np.ndarray] | None = None
                          ) -> np.ndarray:
    """Deepest object point inside each link's primitives, ``(B, len(prims.links))`` (m).

    The depth of a point inside an element is its distance to the element's surface.

    Parameters
    ----------
    link_poses : array (B, n_links, 7)
        World poses of all links.
    tree : scipy.spatial.cKDTree
        Over ``points`` (N, 3), the object cloud.
    bounds : (lo (3,), hi (3,)), optional
        The cloud's bounding box, if known (saves recomputing it).
    """
    B = link_poses.shape[0]
    out = np.zeros((B, len(prims.links)))
    G = len(prims.kind)
    if G == 0:
        return out
    T = se3.to_matrix(link_poses[:, prims.link_index].reshape(-1, 7)).reshape(B, G, 4, 4)
    T = T @ prims.origin[None]  # element frames in the world
    centres = T[..., :3, 3].reshape(-1, 3)
    # early out: elements whose world bounding box misses the cloud's cannot contain points
    half = np.where(prims.kind[:, None] == 0, prims.extent,
                    np.where(prims.kind[:, None] == 2, prims.extent[:, :1],
                             np.stack([prims.extent[:, 0], prims.extent[:, 0],
                                       prims.extent[:, 1] + np.where(
                                           prims.kind == 3, prims.extent[:, 0], 0.0)], 1)))
    reach = np.einsum("bgij,gj->bgi", np.abs(T[..., :3, :3]), half).reshape(-1, 3)
    lo, hi = bounds if bounds is not None else (points.min(axis=0), points.max(axis=0))
    live = np.nonzero(np.all((centres + reach >= lo) & (centres - reach <= hi), axis=1))[0]
    if len(live) == 0:
        return out
    lists = tree.query_ball_point(centres[live], np.tile(prims.bound, B)[live],
                                  return_sorted=False)
    Rt = np.swapaxes(T[..., :3, :3].reshape(-1, 3, 3), 1, 2)  # world -> element rotation
    per_elem = np.zeros(B * G)
    if len(live) <= 64:
        # few elements (annealing batches): one small product per element is faster than
        # gathering a rotation per candidate point
        for e, lst in zip(live, lists, strict=True):
            if lst:
                x = (points[lst] - centres[e]) @ Rt[e].T
                per_elem[e] = max(float(_element_depth(x, prims, e % G).max()), 0.0)
    else:
        # many elements (ranking large batches): one vectorised pass over all pairs
        counts = np.fromiter(map(len, lists), dtype=np.int64, count=len(lists))
        if counts.sum():
            idx = np.fromiter(chain.from_iterable(lists), dtype=np.int64,
                              count=int(counts.sum()))
            pair = np.repeat(live, counts)
            x = np.einsum("nij,nj->ni", Rt[pair], points[idx] - centres[pair])
            depth = _element_depth(x, prims, pair % G)
            nz = counts > 0
            starts = np.concatenate([[0], np.cumsum(counts)[:-1]])[nz]
            per_elem[live[nz]] = np.maximum(np.maximum.reduceat(depth, starts), 0.0)
    per_elem = per_elem.reshape(B, G)
    for k in range(len(prims.links)):
        m = prims.owner == k
        if np.any(m):
            out[:, k] = per_elem[:, m].max(axis=1)
    return out
