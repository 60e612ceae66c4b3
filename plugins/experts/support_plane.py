"""Support-plane expert: a hard constraint that no hand link goes below the table.

The collision expert's table term is soft (``-k`` per metre of depth, 5000 by default), so
a grasp 5 cm inside the table costs about -250 while queued scores run from -500 to
-9000: it never decided the ranking, and the SoftHand's online queue executed grasps from
below the table (issue 23). Wherever a table is known the hand cannot be under it, so this
expert rejects (``-inf``) a grasp when any surface point of any hand link, at the grasp
and at its pre-grasp (the wrist retreated ``pregrasp_distance`` against the approach axis,
the fingers at the demonstrated pre-grasp ``h^t`` when the query gives it), is more than
``tolerance`` below ``z = table_height``; in the product of experts (eq. 5.21) that is
rejection sampling, like the kinematic-feasibility expert of section 5.2.4.3. Without a
table (``table_height=None``) it accepts every grasp.

Near a low object most samples of the query density put a finger in the table (on a
2.3 cm lego, 9 of the DLR/HIT II's 10 best samples were 6-24 mm under it), so rejection
alone left the annealing chains without a feasible start and active vision found no
grasp in 9 views. The expert therefore also projects (:class:`~mantra.interfaces.expert.
ProjectsGrasps`): a rejected grasp is lifted straight up until its lowest point is on the
plane, the nearest grasp it accepts with the same orientation and joints; synthesis does
that to its samples before ranking them.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.geometry.hand_surface import link_surface
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps
from mantra.motion.reach import reach_waypoints


class SupportPlaneExpert(BaseExpert):
    """Hard expert: every hand link stays above the table at the grasp and pre-grasp.

    Parameters
    ----------
    table_height : float or None, default None
        Height of the support plane; ``None``: no plane, every grasp accepted.
    tolerance : float, default 0.002
        Depth (m) below the plane a link point may reach (a finger resting on the table).
    n_per_link : int, default 64
        Surface samples per link.
    approach_axis : 3 floats, default [0, 0, 1]
        The hand's approach axis in the wrist frame (as the synthesis' reach).
    pregrasp_distance : float, default 0.1
        Retreat (m) of the pre-grasp against the approach axis; 0 checks the grasp only.
    """

    name: ClassVar[str] = "support_plane"
    hard: ClassVar[bool] = True

    class Params(Params):
        table_height: float | None = None
        tolerance: float = Field(0.002, ge=0)
        n_per_link: int = Field(64, ge=1)
        approach_axis: list[float] = Field(default_factory=lambda: [0.0, 0.0, 1.0],
                                           min_length=3, max_length=3)
        pregrasp_distance: float = Field(0.1, ge=0)

    def lowest_point(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """Height (m) of the lowest hand surface point of each grasp, ``(B,)``, over the
        grasp and its pre-grasp."""
        hand = context.require("hand", self.name)
        validate_grasps(grasps, len(hand.joint_names))
        surf = link_surface(hand, None, n_per_link=self.params.n_per_link)
        low = surf.world_points(grasps.world_link_poses(hand))[..., 2].min(axis=1)
        if self.params.pregrasp_distance > 0:
            W = reach_waypoints(grasps.wrist_poses, self.params.approach_axis,
                                self.params.pregrasp_distance)[:, 0]
            q = grasps.joints
            if context.query is not None:
                pre = hand.project_to_coupling(
                    context.query.grasp_model.hand_configuration.pregrasp)[0]
                q = np.repeat(pre[None], len(W), axis=0)
            pre_pts = surf.world_points(GraspBatch(W, q).world_link_poses(hand))
            low = np.minimum(low, pre_pts[..., 2].min(axis=1))
        return low

    def project(self, grasps: GraspBatch, context: ExpertContext) -> GraspBatch:
        """The grasps with every rejected one lifted along +z until its lowest point (grasp
        or pre-grasp) is on the plane; accepted grasps are returned unchanged. A pure
        translation of the wrist moves every hand point by the same amount, so the lifted
        grasp's lowest point is exactly ``table_height``."""
        hand = context.require("hand", self.name)
        validate_grasps(grasps, len(hand.joint_names))
        W = np.array(grasps.wrist_poses, dtype=float, copy=True)
        q = np.array(grasps.joints, dtype=float, copy=True)
        if self.params.table_height is None or len(W) == 0:
            return GraspBatch(W, q)
        low = self.lowest_point(grasps, context)
        lift = np.where(low < self.params.table_height - self.params.tolerance,
                        self.params.table_height - low, 0.0)
        W[:, 2] += lift
        lp = None
        if grasps.link_poses is not None:  # computed by lowest_point: translate, no new fk
            lp = np.array(grasps.link_poses, dtype=float, copy=True)
            lp[..., 2] += lift[:, None]
        return GraspBatch(W, q, lp)

    def log_value(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        hand = context.require("hand", self.name)
        validate_grasps(grasps, len(hand.joint_names))
        B = len(grasps.wrist_poses)
        if self.params.table_height is None or B == 0:
            return np.zeros(B)
        low = self.lowest_point(grasps, context)
        return np.where(low >= self.params.table_height - self.params.tolerance, 0.0, -np.inf)


@hookimpl
def mantra_register(registry: Any) -> None:
    registry.add("expert", SupportPlaneExpert)
