"""Force-closure quality expert (beyond the thesis): the Ferrari-Canny epsilon metric.

The thesis names insufficient grip force as its main failure; this soft expert favours
grasps whose contacts can resist any disturbance wrench. Contacts are the object points
within ``contact_distance`` of each contact link's surface (up to ``contacts_per_link``
of them, spread by farthest-point selection, so a flat pad gives a contact patch that can
resist torsion). Each contact gets a linearised Coulomb friction cone of ``n_edges``
forces ``f = n_in + mu (cos t t1 + sin t t2)`` and wrenches ``[f, (p - c) x f / rho]``
about the object centroid ``c`` (``rho`` the object's radius, making torques comparable to
forces). ``epsilon`` is the radius of the largest origin-centred ball inside the convex
hull of all wrenches (Ferrari & Canny 1992, L1 grasp wrench space), 0 when the origin is
outside (no force closure). The log-value is ``-kappa * max(0, 1 - epsilon / target)``,
finite: 0 for ``epsilon >= target``, ``-kappa`` without force closure.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.geometry.hand_surface import link_surface
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps


def friction_cone_wrenches(points: np.ndarray, inward_normals: np.ndarray, centre: np.ndarray,
                           rho: float, mu: float, n_edges: int) -> np.ndarray:
    """Wrenches ``(n * n_edges, 6)`` of linearised friction cones at contacts ``(n, 3)``."""
    n = inward_normals / np.linalg.norm(inward_normals, axis=1, keepdims=True)
    a = np.where(np.abs(n[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(n, t1)
    th = 2 * np.pi * np.arange(n_edges) / n_edges
    f = (n[:, None] + mu * (np.cos(th)[None, :, None] * t1[:, None]
                            + np.sin(th)[None, :, None] * t2[:, None]))  # (n, m, 3)
    tau = np.cross((points - centre)[:, None, :], f) / rho
    return np.concatenate([f, tau], axis=2).reshape(-1, 6)


def epsilon_quality(wrenches: np.ndarray) -> float:
    """Ferrari-Canny epsilon of a wrench set ``(n, 6)``: 0 without force closure."""
    from scipy.spatial import ConvexHull, QhullError

    if len(wrenches) < 7 or np.linalg.matrix_rank(wrenches, tol=1e-9) < 6:
        return 0.0
    try:
        hull = ConvexHull(wrenches)
    except (QhullError, ValueError):
        return 0.0
    # facets: normal . x + offset <= 0 inside, unit normals -> distance of origin = -offset
    eps = float(np.min(-hull.equations[:, -1]))
    return max(eps, 0.0)


def _spread(idx: np.ndarray, pts: np.ndarray, k: int) -> np.ndarray:
    """Up to ``k`` of the cloud indices ``idx``, chosen by farthest-point selection."""
    if len(idx) <= k:
        return idx
    chosen = [0]
    d = np.linalg.norm(pts[idx] - pts[idx[0]], axis=1)
    for _ in range(k - 1):
        j = int(np.argmax(d))
        chosen.append(j)
        d = np.minimum(d, np.linalg.norm(pts[idx] - pts[idx[j]], axis=1))
    return idx[chosen]


class ForceClosureExpert(BaseExpert):
    """Soft expert: Ferrari-Canny epsilon of the grasp's contacts with friction cones.

    Parameters
    ----------
    friction : float, default 0.5
        Coulomb coefficient ``mu``.
    n_edges : int, default 8
        Edges of the linearised friction cone.
    contact_distance : float, default 0.005
        Object points this close (m) to a contact link's surface are contacts.
    contacts_per_link : int, default 4
    target : float, default 0.1
        ``epsilon`` at which the expert is satisfied.
    kappa : float, default 4.0
        Log-value without force closure is ``-kappa``.
    n_per_link : int, default 64
        Surface samples per contact link.
    """

    name: ClassVar[str] = "force_closure"
    hard: ClassVar[bool] = False

    class Params(Params):
        friction: float = Field(0.5, gt=0)
        n_edges: int = Field(8, ge=3)
        contact_distance: float = Field(0.005, gt=0)
        contacts_per_link: int = Field(4, ge=1)
        target: float = Field(0.1, gt=0)
        kappa: float = Field(4.0, gt=0)
        n_per_link: int = Field(64, ge=1)

    def epsilon(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """The epsilon metric of each grasp, ``(B,)`` (>= 0)."""
        from scipy.spatial import cKDTree

        hand = context.require("hand", self.name)
        obj = context.require("object_model", self.name)
        validate_grasps(grasps, len(hand.joint_names))
        P = np.asarray(obj.points, dtype=float)
        N = np.asarray(obj.normals, dtype=float)
        centre = P.mean(axis=0)
        rho = float(np.max(np.linalg.norm(P - centre, axis=1))) or 1.0
        surf = link_surface(hand, list(hand.contact_links), n_per_link=self.params.n_per_link)
        X = surf.world_points(grasps.world_link_poses(hand))  # (B, M, 3)
        d, idx = cKDTree(P).query(X.reshape(-1, 3), k=1,
                                  distance_upper_bound=self.params.contact_distance)
        d, idx = d.reshape(X.shape[:2]), idx.reshape(X.shape[:2])
        out = np.zeros(len(grasps))
        p = self.params
        for b in range(len(grasps)):
            chosen = []
            for k in range(len(surf.links)):
                m = (surf.owner == k) & np.isfinite(d[b])
                if np.any(m):
                    chosen.append(_spread(np.unique(idx[b, m]), P, p.contacts_per_link))
            if len(chosen) < 2:
                continue  # one link cannot hold an object against every wrench
            c = np.concatenate(chosen)
            W = friction_cone_wrenches(P[c], -N[c], centre, rho, p.friction, p.n_edges)
            out[b] = epsilon_quality(W)
        return out

    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        eps = self.epsilon(grasps, context)
        return -self.params.kappa * np.maximum(0.0, 1.0 - eps / self.params.target)


@hookimpl
def mantra_register(registry):
    registry.add("expert", ForceClosureExpert)
