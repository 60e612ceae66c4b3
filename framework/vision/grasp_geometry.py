"""The hand's geometry as active vision sees it (thesis sections 6.1.1-6.1.4).

- :func:`grasp_contacts`: the planned contacts Omega of a grasp on the fused cloud
  Gamma_t: cloud points near the contact links' surfaces at the last step of the
  trajectory, weighted by ``exp(-d / scale)`` (the weight "falls off exponentially as the
  distance from the planned finger position increases"), and the normals f_r of the
  finger-link surfaces involved (eq. 6.4);
- :func:`swept_points`: the points the hand's link surfaces pass through along the reach
  and closing (Lambda_c of eq. 6.15), without the planned contact region
  (:func:`without_contact_region`) and the table (the thesis estimates "the probability of
  an unexpected collision", "disregarding the collision with the final contact points");
- :func:`arm_swept_points`: the same with an arm carrying the hand
  (:class:`mantra.motion.arm_reach.ArmReach`): the arm's moving links and the hand at every
  step from the arm's home configuration to the grasp, then the closing.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.geometry import se3
from mantra.geometry.hand_surface import link_surface, world_link_poses
from mantra.interfaces.view_utility import GraspContacts
from mantra.motion.reach import reach_trajectory, trajectory_arrays


def oriented_normals(points: np.ndarray, normals: np.ndarray, origins: np.ndarray
                     ) -> np.ndarray:
    """Normals ``(N, 3)`` flipped to face the camera ``origins`` ``(N, 3)`` that saw each
    point: a surface seen by a camera faces it, so these are outward normals."""
    n = np.asarray(normals, dtype=float).copy()
    flip = np.einsum("ij,ij->i", np.asarray(origins) - np.asarray(points), n) < 0
    n[flip] *= -1.0
    return n


def _world_surface(hand: Any, links: Any, wrist: np.ndarray, joints: np.ndarray,
                   n_per_link: int) -> tuple[Any, np.ndarray, np.ndarray]:
    """Link surface samples and their normals in the world, ``(B, M, 3)`` each, for
    wrist poses ``(B, 7)`` and joints ``(B, n_joints)``."""
    surf = link_surface(hand, links, n_per_link=n_per_link)
    poses = world_link_poses(hand, wrist, joints)  # (B, L, 7)
    pts = surf.world_points(poses)
    B = len(poses)
    R = se3.to_matrix(poses[:, surf.link_index].reshape(-1, 7))[:, :3, :3]
    R = R.reshape(B, len(surf.points), 3, 3)
    nrm = np.einsum("bmij,mj->bmi", R, surf.normals)
    return surf, pts, nrm


def grasp_contacts(hand: Any, grasp: Any, points: np.ndarray, normals: np.ndarray,
                   distance: float = 0.01, max_contacts: int = 1500,
                   n_per_link: int = 512) -> GraspContacts | None:
    """Planned contacts Omega of ``grasp`` on the cloud ``points`` ``(N, 3)`` with outward
    ``normals`` ``(N, 3)``.

    Parameters
    ----------
    hand : BaseHand
    grasp : Grasp
        Its ``wrist_pose`` and ``joints`` are the last step of the trajectory.
    distance : float, default 0.01
        Cloud points within this distance (m) of a contact link's surface are contacts;
        the weight is ``exp(-3 d / distance)``, normalised to sum 1.
    max_contacts : int
        Keep at most this many contacts (the heaviest).

    Returns
    -------
    GraspContacts, or None when no cloud point is near the contact links (no Omega).
    """
    from scipy.spatial import cKDTree

    P = np.asarray(points, dtype=float)
    if len(P) == 0:
        return None
    links = list(hand.contact_links)
    surf, pts, nrm = _world_surface(hand, links, np.asarray(grasp.wrist_pose)[None],
                                    np.asarray(grasp.joints)[None], n_per_link)
    pts, nrm = pts[0], nrm[0]
    d, _ = cKDTree(pts).query(P)
    near = np.nonzero(d < distance)[0]
    if len(near) == 0:
        return None
    w = np.exp(-3.0 * d[near] / distance)
    if len(near) > max_contacts:
        keep = np.argsort(-w)[:max_contacts]
        near, w = near[keep], w[keep]
    # f_r: the mean outward normal of each link's samples that touch the cloud
    dl, _ = cKDTree(P).query(pts)
    F = []
    for k in range(len(surf.links)):
        m = (surf.owner == k) & (dl < distance)
        if m.any():
            f = nrm[m].mean(axis=0)
            if np.linalg.norm(f) > 1e-9:
                F.append(f / np.linalg.norm(f))
    if not F:
        return None
    return GraspContacts(P[near], np.asarray(normals, dtype=float)[near], w / w.sum(),
                         np.asarray(F))


def swept_points(hand: Any, grasp: Any, contacts: GraspContacts | None = None, *,
                 table_height: float = 0.0, margin: float = 0.01, n_approach: int = 20,
                 n_close: int = 4, n_per_link: int = 192) -> np.ndarray:
    """Points ``(K, 3)`` the hand's link surfaces sweep from the pre-grasp to the closed
    grasp (the reach of :func:`mantra.motion.reach.reach_trajectory` along the grasp's
    own approach, then the closing), without those within ``margin`` of the planned
    contacts or below ``table_height + margin``.

    The closing counts as well as the approach: a finger closing into a part of the object
    the cloud has not shown yet is the "unexpected collision" of section 6.1.4; only the
    contact region, where the hand is meant to touch the object at the grasp pose, is
    left out (:func:`without_contact_region`)."""

    T = np.asarray(grasp.trajectory, dtype=float)
    d = float(np.linalg.norm(T[1, :3] - T[0, :3]))
    traj = reach_trajectory(grasp.wrist_pose, grasp.pregrasp_joints, grasp.joints, d, 0.0,
                            n_approach=n_approach, n_close=n_close, n_lift=1)
    W, Q = trajectory_arrays(traj[:-1])  # the lift step (0 m here) adds nothing
    _, pts, _ = _world_surface(hand, None, W, Q, n_per_link)
    S = pts.reshape(-1, 3)
    S = S[S[:, 2] >= table_height + margin]
    return without_contact_region(S, None if contacts is None else contacts.points, margin)


def without_contact_region(points: np.ndarray, contact_points: Any, margin: float = 0.01
                           ) -> np.ndarray:
    """``points`` ``(K, 3)`` farther than ``margin`` from every point of
    ``contact_points`` ``(M, 3)`` (none: all of them).

    The hand must touch the object at the end of the reach: the object surface its contact
    links touch at the grasp pose is the planned contact, not a collision (section 6.1.4,
    "disregarding the collision with the final contact points Omega")."""
    from scipy.spatial import cKDTree

    S = np.asarray(points, dtype=float).reshape(-1, 3)
    C = None if contact_points is None else np.asarray(contact_points, dtype=float)
    if C is None or len(C) == 0 or len(S) == 0:
        return S
    return S[cKDTree(C.reshape(-1, 3)).query(S)[0] > margin]


def contact_regions(hand: Any, grasp: Any, points: np.ndarray, distance: float = 0.01,
                    n_per_link: int = 128) -> dict[str, np.ndarray]:
    """Fig. 6.4's contact regions: for each contact link of ``grasp``, the indices of the
    cloud ``points`` ``(N, 3)`` within ``distance`` of that link's surface (a point near
    two links goes to the nearer)."""
    from scipy.spatial import cKDTree

    P = np.asarray(points, dtype=float)
    links = list(hand.contact_links)
    surf, pts, _ = _world_surface(hand, links, np.asarray(grasp.wrist_pose)[None],
                                  np.asarray(grasp.joints)[None], n_per_link)
    if len(P) == 0:
        return {}
    d, j = cKDTree(pts[0]).query(P)
    owner = surf.owner[j]
    return {ln: np.nonzero((d < distance) & (owner == k))[0]
            for k, ln in enumerate(surf.links) if np.any((d < distance) & (owner == k))}


def arm_swept_points(hand: Any, grasp: Any, reach: Any, *, table_height: float = 0.0,
                     margin: float = 0.01, n_close: int = 4, n_per_link: int = 192,
                     arm_spacing: float = 0.01, voxel: float = 0.0025
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Points ``(K, 3)`` an arm and the hand it carries sweep along an arm reach: Lambda_c
    of eq. 6.15 for the arm condition, and whether each is an arm point ``(K,)``.

    At every waypoint of ``reach`` (:class:`mantra.motion.arm_reach.ArmReach`: home,
    the joint-space transit, the pre-grasp and the Cartesian approach) the surfaces of
    the arm's moving links (:meth:`mantra.kinematics.arm.Arm.link_points`, about one
    point per ``arm_spacing`` squared; the base links fixed to the root never move, so no
    trajectory changes what they occupy) and of the hand at its wrist pose there (FK of
    the arm, hand at the pre-grasp ``h^t``); then the hand's closing at the grasp pose,
    as :func:`swept_points`. Hand points below ``table_height + margin`` are dropped as
    there (the support plane keeps the hand above the table); the arm's points are all
    kept (:func:`mantra.motion.arm_reach.plan_arm_reach` refuses a reach through the
    table). The voxels (of size ``voxel``) the arm and hand fill at home are left out:
    the robot is there when the reach starts. The contact region is removed by the
    caller (:func:`without_contact_region`).
    """
    W = np.asarray(reach.wrist, dtype=float)
    Qh = np.repeat(np.asarray(grasp.pregrasp_joints, dtype=float)[None], len(W), axis=0)
    _, hp, _ = _world_surface(hand, None, W, Qh, n_per_link)
    close = reach_trajectory(grasp.wrist_pose, grasp.pregrasp_joints, grasp.joints, 0.0, 0.0,
                             n_approach=1, n_close=n_close, n_lift=1)[2:-1]
    Wc, Qc = trajectory_arrays(close)
    _, cp, _ = _world_surface(hand, None, Wc, Qc, n_per_link)
    H = np.concatenate([hp.reshape(-1, 3), cp.reshape(-1, 3)])
    H = H[H[:, 2] >= table_height + margin]
    A = reach.arm.link_points(reach.q, spacing=arm_spacing).reshape(-1, 3)
    P = np.concatenate([A, H])
    flags = np.r_[np.ones(len(A), bool), np.zeros(len(H), bool)]
    # the voxels the robot fills at home are its own: nothing else can be there when the
    # reach starts (as the base links, which never move, they are not "unexpected")
    home = np.concatenate([reach.arm.link_points(reach.q[:1], spacing=arm_spacing)[0],
                           hp[0]])
    k_home = np.unique(np.floor(home / voxel).astype(np.int64), axis=0)
    from_home = _in_voxels(np.floor(P / voxel).astype(np.int64), k_home)
    return P[~from_home], flags[~from_home]


def _in_voxels(keys: np.ndarray, voxels: np.ndarray) -> np.ndarray:
    """Whether each integer voxel key ``(K, 3)`` is one of ``voxels`` ``(V, 3)``."""
    if not len(voxels) or not len(keys):
        return np.zeros(len(keys), bool)
    lo = np.minimum(keys.min(axis=0), voxels.min(axis=0))
    span = np.maximum(keys.max(axis=0), voxels.max(axis=0)) - lo + 1

    def pack(k: np.ndarray) -> np.ndarray:
        k = k - lo
        return (k[:, 0] * span[1] + k[:, 1]) * span[2] + k[:, 2]

    return np.isin(pack(keys), pack(voxels))
