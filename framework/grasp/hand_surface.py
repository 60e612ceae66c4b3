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
