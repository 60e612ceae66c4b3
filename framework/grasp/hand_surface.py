"""Hand link surfaces for contact and collision reasoning.

Links are represented by points sampled on their collision geometry
(``hand.sample_link_surface``), drawn once per hand with a fixed seed so everything built
on them is deterministic, and moved to the world by batched forward kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass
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
        P = np.asarray(link_poses, dtype=float)[:, self.link_index]  # (B, M, 7)
        B, M = P.shape[:2]
        R = se3.to_matrix(P.reshape(-1, 7))[:, :3, :3].reshape(B, M, 3, 3)
        return np.einsum("bmij,mj->bmi", R, self.points) + P[..., :3]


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


def primitive_penetration(prims: LinkPrimitives, link_poses: np.ndarray, tree: Any,
                          points: np.ndarray) -> np.ndarray:
    """Deepest object point inside each link's primitives, ``(B, len(prims.links))`` (m).

    The depth of a point inside an element is its distance to the element's surface.

    Parameters
    ----------
    link_poses : array (B, n_links, 7)
        World poses of all links.
    tree : scipy.spatial.cKDTree
        Over ``points`` (N, 3), the object cloud.
    """
    B = link_poses.shape[0]
    out = np.zeros((B, len(prims.links)))
    G = len(prims.kind)
    if G == 0:
        return out
    T = se3.to_matrix(link_poses[:, prims.link_index].reshape(-1, 7)).reshape(B, G, 4, 4)
    T = T @ prims.origin[None]  # element frames in the world
    centres = T[..., :3, 3].reshape(-1, 3)
    lists = tree.query_ball_point(centres, np.tile(prims.bound, B), return_sorted=False)
    counts = np.fromiter((len(x) for x in lists), dtype=np.int64, count=len(lists))
    if counts.sum() == 0:
        return out
    pair = np.repeat(np.arange(B * G), counts)  # (b * G + g) of every candidate point
    idx = np.fromiter((i for x in lists for i in x), dtype=np.int64, count=int(counts.sum()))
    Tf = T.reshape(-1, 4, 4)[pair]
    local = np.einsum("nji,nj->ni", Tf[:, :3, :3], points[idx] - Tf[:, :3, 3])
    g = pair % G
    kind, ext = prims.kind[g], prims.extent[g]
    a = np.abs(local)
    depth = np.full(len(idx), -1.0)
    box = kind == 0
    depth[box] = np.min(ext[box] - a[box], axis=1)
    cyl = kind == 1
    r = np.hypot(local[:, 0], local[:, 1])
    depth[cyl] = np.minimum(ext[cyl, 0] - r[cyl], ext[cyl, 1] - a[cyl, 2])
    sph = kind == 2
    depth[sph] = ext[sph, 0] - np.linalg.norm(local[sph], axis=1)
    cap = kind == 3
    zc = np.clip(local[cap, 2], -ext[cap, 1], ext[cap, 1])
    depth[cap] = ext[cap, 0] - np.linalg.norm(local[cap] - np.stack(
        [np.zeros_like(zc), np.zeros_like(zc), zc], axis=1), axis=1)
    depth = np.maximum(depth, 0.0)
    per_elem = np.zeros(B * G)
    np.maximum.at(per_elem, pair, depth)
    per_elem = per_elem.reshape(B, G)
    for k in range(len(prims.links)):
        m = prims.owner == k
        if np.any(m):
            out[:, k] = per_elem[:, m].max(axis=1)
    return out
