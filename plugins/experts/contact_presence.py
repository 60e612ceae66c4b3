"""Contact-presence expert: a hard constraint that every demonstrated contact is made.

The contact query expert (eq. 5.17) is a product of per-link densities, so one link far
from every kernel costs a finite amount (floored at ``-1e4`` in logs, and far less for the
broad K_Q = 5 GMM query densities) that the other links' densities can outweigh: the
ranking then executes grasps with a pad in the air, under the object or in the table. On
the low objects of the Fig. 5.9 protocol (<= 4 cm tall, WSG 50, GMM, noise + opt;
``results/fig5_9/``) the executed grasps whose demonstrated contact centres (below) were
all within 10 mm of a sensed point lifted 129 of 133 times, those with one farther off 61
of 107 (``results/flat_objects/``, ``scripts/contact_centre_gaps.py``). With the support
plane checked over the whole reach (``reach_end``) beside it, the thesis' Fig. 5.9 noise +
opt trials lift 94.2% (GMM) and 97.7% (KDE) instead of 86.5% and 91.2%; with the Allegro's
tripod it lost (``results/flat_objects/README.md``), so it is not a default expert.

The demonstration says which links touch the object, and where: the links with a contact
model (section 5.2.2), each with its contact centre, the distance-weighted mean of the
object points it touched in the link frame (eq. 5.11's weights; the contact model's
``query_frame``). This expert rejects (``-inf``) a grasp when any demonstrated contact
centre is farther than ``max_distance`` from the sensed object at the grasp (the wrist pose
and the grasp joints ``h^f``); in the product of experts (eq. 5.21) that is rejection
sampling, like the kinematic-feasibility expert of section 5.2.4.3. A finger whose side
brushes the object's top edge while its pad, where the demonstration touched, is in the
air is a missing contact: the pad of a gripper tilted across a 3 cm tall box closes above
it. ``at: surface`` counts any point of the link's surface instead (looser).

With ``at: surface`` the distance is measured from each link's surface samples to the
nearest point of the object model's cloud: a distance grid of the cloud (its Euclidean
distance transform at ``max_distance / 4``, within
``resolution * sqrt(3)`` of the exact distance) decides every link that is clearly in or
clearly out, and a KD-tree of the cloud measures the few near the threshold exactly, so
the decision is the exact one. Beyond the thesis: not one of eq. 5.19's experts.

A grasp planned on a face the cameras never saw (the bottom face of an object on the
table) is rejected too: nothing there was sensed, so nothing says the contact is made.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field
from scipy.ndimage import distance_transform_edt
from scipy.spatial import cKDTree

from mantra import Params, hookimpl
from mantra.errors import ValidationError
from mantra.geometry import se3
from mantra.geometry.hand_surface import link_surface
from mantra.grasp.contact_model import IDENTITY
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps


class ContactPresenceExpert(BaseExpert):
    """Hard expert: every link that touched the object in the demonstration touches it.

    Parameters
    ----------
    max_distance : float, default 0.01
        Largest gap (m) between a demonstrated contact centre and the nearest sensed
        object point for the contact to count as made. The sensed cloud is sparse where a
        pad meets a low object: the table's removal takes the bottom 5-8 mm of it, and a
        pad's contact centre is the mean of a patch (on the demonstration itself 1-2 mm
        from the nearest point). On the stored trials above, centres 6-10 mm off lifted
        nearly as often as those nearer (42 of 46, against 87 of 87).
    at : "centre" or "surface", default "centre"
        Measure from each link's demonstrated contact centre, or from the nearest of its
        surface samples.
    n_per_link : int, default 128
        Surface samples per link (``at: surface``).
    max_angle : float or None, default None
        Also require each contact to face the object as it did in the demonstration: the
        angle (degrees) between the link's demonstrated contact normal
        (:attr:`~mantra.grasp.contact_model.ContactModel.contact_normal`, carried by the
        link to the grasp) and the sensed outward normal at the nearest object point to its
        contact centre is at most ``max_angle``. A pad whose centre is within
        ``max_distance`` of an object's top face while the demonstration touched a side
        face (a pad closing over a low object's top edge) is rejected. ``None``: not
        checked (``at: centre`` only).
    """

    name: ClassVar[str] = "contact_presence"
    hard: ClassVar[bool] = True

    class Params(Params):
        max_distance: float = Field(0.01, gt=0)
        at: Literal["centre", "surface"] = "centre"
        n_per_link: int = Field(128, ge=1)
        max_angle: float | None = Field(None, gt=0, le=180)

    #: most cells of the distance grid (float32: 80 MB); a coarser grid beyond
    MAX_CELLS: ClassVar[int] = 20_000_000

    def __init__(self, **params: Any) -> None:
        super().__init__(**params)
        if self.params.max_angle is not None and self.params.at != "centre":
            raise ValidationError(f"expert {self.name!r}: max_angle is measured at the "
                                  "demonstrated contact centres; use at: centre with it, or "
                                  "drop max_angle")
        self._key: Any = None
        self._tree: Any = None
        self._grid: Any = None

    def _cloud_tree(self, object_model: Any) -> Any:
        """A KD-tree of the object's cloud, kept for the last object (its distance grid,
        :meth:`_distance_grid`, is dropped when the object changes)."""
        P = np.asarray(object_model.points, dtype=float)
        key = (id(object_model), P.shape, float(P.sum()))
        if self._key != key:
            self._tree, self._grid, self._key = cKDTree(P), None, key
        return self._tree

    def _distance_grid(self, object_model: Any) -> tuple[np.ndarray, float, np.ndarray]:
        """``(origin, resolution, grid)`` of the object's cloud (``at: surface`` only, kept
        for the last object): ``grid[i, j, k]`` is the distance from the cell centre
        ``origin + resolution * (i, j, k)`` to the nearest cell holding a cloud point."""
        self._cloud_tree(object_model)
        if self._grid is None:
            P = np.asarray(object_model.points, dtype=float)
            res = self.params.max_distance / 4.0
            pad = self.params.max_distance + 2 * res
            lo, hi = P.min(axis=0) - pad, P.max(axis=0) + pad
            while np.prod(np.ceil((hi - lo) / res) + 1) > self.MAX_CELLS:
                res *= 1.25
            n = (np.ceil((hi - lo) / res) + 1).astype(int)
            empty = np.ones(n, dtype=bool)
            idx = np.rint((P - lo) / res).astype(int)
            empty[idx[:, 0], idx[:, 1], idx[:, 2]] = False
            self._grid = (lo, res, (distance_transform_edt(empty) * res).astype(np.float32))
        return self._grid

    def gaps(self, grasps: GraspBatch, context: ExpertContext) -> tuple[list[str], np.ndarray]:
        """``(links, gap)``: the demonstrated contact links (those of the grasp model that
        are links of the hand; with ``at: surface`` those with geometry) and, per grasp,
        each one's distance (m) to the sensed object, ``(B, len(links))``: from its
        contact centre (exact), or from the nearest of its surface samples (exact within
        ``resolution * sqrt(3)`` of ``max_distance``, the distance grid's elsewhere: the
        decision is exact, the far values are not)."""
        links, gap, _ = self.contacts(grasps, context)
        return links, gap

    def contacts(self, grasps: GraspBatch, context: ExpertContext
                 ) -> tuple[list[str], np.ndarray, np.ndarray | None]:
        """``(links, gap, angle)``: :meth:`gaps`, and with ``max_angle`` per grasp each
        link's angle (degrees, ``(B, len(links))``) between its demonstrated contact
        normal carried to the grasp and the sensed normal at the object point nearest its
        contact centre (0 for a link without a demonstrated normal); ``None`` without
        ``max_angle``."""
        hand = context.require("hand", self.name)
        obj = context.require("object_model", self.name)
        query = context.require("query", self.name)
        validate_grasps(grasps, len(hand.joint_names))
        wanted = [ln for ln in query.grasp_model.contact_models if ln in hand.link_names]
        B = len(grasps)
        check_angle = self.params.max_angle is not None  # at: centre (checked at init)
        if not wanted or B == 0 or len(obj.points) == 0:
            z = np.zeros((B, len(wanted)))
            return wanted, z, (z.copy() if check_angle else None)
        if self.params.at == "centre":
            frames = [np.asarray(query.grasp_model.contact_models[ln].query_frame, dtype=float)
                      for ln in wanted]
            if all(np.array_equal(f, IDENTITY) for f in frames):
                raise ValidationError(
                    f"expert {self.name!r}: the grasp model has no demonstrated contact "
                    "centres (a model file of schema version 1, whose query frames are the "
                    "link frames); learn it again, or use at: surface")
            lp = grasps.world_link_poses(hand)
            names = list(hand.link_names)
            C = np.stack([se3.transform_points(lp[:, names.index(ln)], np.tile(f[:3], (B, 1)))
                          for ln, f in zip(wanted, frames, strict=True)], axis=1)  # (B, L, 3)
            d, idx = self._cloud_tree(obj).query(C.reshape(-1, 3))
            gap = d.reshape(C.shape[:2])
            if not check_angle:
                return wanted, gap, None
            return wanted, gap, self._angles(query, obj, wanted, lp, names,
                                             idx.reshape(C.shape[:2]))
        surf = link_surface(hand, wanted, n_per_link=self.params.n_per_link)
        W = surf.world_points(grasps.world_link_poses(hand))  # (B, M, 3)
        lo, res, grid = self._distance_grid(obj)
        tree = self._cloud_tree(obj)
        u = np.rint((W - lo) / res).astype(np.int64)
        inside = np.all((u >= 0) & (u < np.array(grid.shape)), axis=-1)
        u = np.where(inside[..., None], u, 0)
        # outside the grid is farther than max_distance + 2 res from every point
        g = np.where(inside, grid[u[..., 0], u[..., 1], u[..., 2]], np.inf)
        links = list(surf.links)  # the links that have collision geometry
        gap = np.stack([g[:, surf.owner == k].min(axis=1) for k in range(len(links))], axis=1)
        # a sample and the cloud points are each within res * sqrt(3) / 2 of their cell
        # centres: where that could decide the threshold, measure exactly
        err = res * np.sqrt(3.0)
        near = np.argwhere(np.abs(gap - self.params.max_distance) <= err)
        for b, k in near:
            gap[b, k] = tree.query(W[b, surf.owner == k])[0].min()
        return links, gap, None

    def _angles(self, query: Any, obj: Any, links: list[str], link_poses: np.ndarray,
                names: list[str], nearest: np.ndarray) -> np.ndarray:
        """Angles (degrees, ``(B, L)``) between each link's demonstrated contact normal
        in the world (rotated by the link's pose at the grasp) and the sensed normal of
        its nearest object point ``nearest`` ``(B, L)``."""
        models = query.grasp_model.contact_models
        if all(models[ln].contact_normal is None for ln in links):
            raise ValidationError(
                f"expert {self.name!r}: max_angle needs the demonstrated contact normals, "
                "which this grasp model does not record (a model file written before "
                "they were); learn it again from its demonstration, or drop max_angle")
        normals = np.asarray(obj.normals, dtype=float)
        out = np.zeros(nearest.shape)
        for k, ln in enumerate(links):
            n_link = models[ln].contact_normal
            if n_link is None:  # the demonstrated normals cancel: no direction to keep
                continue
            R = se3.to_matrix(link_poses[:, names.index(ln)])[:, :3, :3]  # (B, 3, 3)
            n_world = R @ np.asarray(n_link, dtype=float)
            n_obj = normals[nearest[:, k]]
            n_obj = n_obj / np.maximum(np.linalg.norm(n_obj, axis=1, keepdims=True), 1e-12)
            cos = np.clip(np.sum(n_world * n_obj, axis=1), -1.0, 1.0)
            out[:, k] = np.degrees(np.arccos(cos))
        return out

    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        _, gap, angle = self.contacts(grasps, context)
        if gap.shape[1] == 0:
            return np.zeros(len(grasps))
        ok = (gap <= self.params.max_distance).all(axis=1)
        if angle is not None:
            ok &= (angle <= float(self.params.max_angle)).all(axis=1)
        return np.where(ok, 0.0, -np.inf)


@hookimpl
def mantra_register(registry):
    registry.add("expert", ContactPresenceExpert)
