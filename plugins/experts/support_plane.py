"""Support-plane expert: a hard constraint that no hand link goes below the table.

The collision expert's table term is soft (``-k`` per metre of depth, 5000 by default), so
a grasp 5 cm inside the table costs about -250 while queued scores run from -500 to
-9000: it never decided the ranking, and the SoftHand's online queue executed grasps from
below the table (issue 23). Wherever a table is known the hand cannot be under it, so this
expert rejects (``-inf``) a grasp when any surface point of any hand link is more than
``tolerance`` below ``z = table_height`` at the grasp or at its pre-grasp (the wrist
retreated ``pregrasp_distance`` against the approach axis, the fingers at the demonstrated
pre-grasp ``h^t``). In the product of experts (eq. 5.21) that is rejection sampling, like
the kinematic-feasibility expert of section 5.2.4.3. Without a table
(``table_height=None``) it accepts every grasp. The open hand at the end of the reach may
meet the table (``reach_end`` checks it too; see the class).

Near a low object most samples of the query density put a finger in the table (on a
2.3 cm lego, 9 of the DLR/HIT II's 10 best samples were 6-24 mm under it), so rejection
alone left the annealing chains without a feasible start and active vision found no
grasp in 9 views. The expert therefore also projects (:class:`~mantra.interfaces.expert.
ProjectsGrasps`): a rejected grasp is lifted straight up until its lowest point is on the
plane, the nearest grasp it accepts with the same orientation and joints; synthesis does
that to its samples before ranking them.
"""

from __future__ import annotations

from typing import Annotated, Any, ClassVar

import numpy as np
from pydantic import Field

from mantra import Params, hookimpl
from mantra.geometry.hand_surface import link_extreme_surface
from mantra.interfaces.expert import BaseExpert, ExpertContext, GraspBatch, validate_grasps
from mantra.motion.reach import reach_waypoints


class SupportPlaneExpert(BaseExpert):
    """Hard expert: no hand link under the table at the grasp or at the pre-grasp.

    The plan (:func:`mantra.grasp.execution.synthesised_plan`) reaches from the pre-grasp
    pose to the grasp pose with the pre-grasp hand, then closes to the grasp joints. Two
    hand placements are checked by default: the grasp (wrist pose, joints ``h^f``) and the
    start of the reach (the pre-grasp pose, pre-grasp hand ``h^t``).

    The end of the reach (the grasp pose with the pre-grasp hand) is not checked by
    default: there the open fingers may meet the table, where they slide along it or stop
    (the SoftHand is built to use the table so). ``reach_end: true`` checks it too. The
    pre-grasp hand then opens less where the table needs it: ``h(g) = (1 - g) h^t +
    g h^f``, the line of the hand-configuration model (eq. 5.14) between pre-grasp and
    grasp, with the first ``g`` of ``pregrasp_closing`` that clears the table
    (:meth:`pregrasp_joints`). It is off because it measured worse. On the 60-object offline
    campaigns (same seeds) the SoftHand lifted 109 of 180 with it against 120 without
    (10 won, 21 lost), and the DLR/HIT II 124 of 180 either way (openings up to ``g = 1``).

    Parameters
    ----------
    table_height : float or None, default None
        Height of the support plane; ``None``: no plane, every grasp accepted.
    tolerance : float, default 0.002
        Depth (m) below the plane a link point may reach (a finger resting on the table).
    n_per_link : int, default 64
        Surface samples per link; each link's convex-hull vertices are checked too (its
        exact lowest points).
    approach_axis : 3 floats, default [0, 0, 1]
        The hand's approach axis in the wrist frame (as the synthesis' reach).
    pregrasp_distance : float, default 0.1
        Retreat (m) of the pre-grasp against the approach axis; 0 checks the grasp only.
    reach_end : bool, default False
        Also check the end of the reach, shaping the pre-grasp hand (see above).
    pregrasp_closing : list of floats in [0, 1], default [0, 0.25, 0.5]
        With ``reach_end``: the ``g`` tried, in order, for the pre-grasp hand; ``[0]``
        keeps ``h^t`` only. The hand keeps at least half its demonstrated opening: a hand
        that arrives nearly closed cannot wrap the object (with openings up to 1, plans at
        ``g = 1`` lifted 8 of 44 SoftHand and 6 of 27 DLR/HIT II offline grasps, those at
        ``g <= 0.5`` 83 of 112 and 105 of 135).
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
        reach_end: bool = False
        pregrasp_closing: list[Annotated[float, Field(ge=0.0, le=1.0)]] = Field(
            default_factory=lambda: [0.0, 0.25, 0.5], min_length=1)

    def _plan(self, grasps: GraspBatch, context: ExpertContext
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(low, g, pre)``: per grasp the lowest point (m) of its plan with the first
        pre-grasp hand of ``pregrasp_closing`` that clears the table (with the one that
        comes closest when none does), that ``g`` (NaN when none does) and that pre-grasp
        hand ``(B, n_joints)``.

        The pre-grasp pose is the grasp pose translated (``reach_waypoints``), so a hand
        configuration's lowest point there is its lowest point at the grasp pose plus the
        translation's z: one forward-kinematics batch covers both ends of the reach."""
        hand = context.require("hand", self.name)
        validate_grasps(grasps, len(hand.joint_names))
        # surface samples and every link's hull vertices: the lowest point of a convex
        # link is a hull vertex, which random samples of a large housing miss by mm
        surf = link_extreme_surface(hand, n_per_link=self.params.n_per_link)
        hf = np.asarray(grasps.joints, dtype=float)
        B = len(hf)
        low = surf.world_points(grasps.world_link_poses(hand))[..., 2].min(axis=1)
        if context.query is not None:
            ht = hand.project_to_coupling(
                context.query.grasp_model.hand_configuration.pregrasp)[0][None]
        else:  # no demonstrated pre-grasp: the grasp joints all the way
            ht = hf
        if self.params.pregrasp_distance <= 0 or B == 0:
            return low, np.where(np.isfinite(low), 0.0, np.nan), np.broadcast_to(ht, hf.shape).copy()
        W = np.asarray(grasps.wrist_poses, dtype=float)
        dz = reach_waypoints(W, self.params.approach_axis,
                             self.params.pregrasp_distance)[:, 0, 2] - W[:, 2]
        thr = (-np.inf if self.params.table_height is None
               else self.params.table_height - self.params.tolerance)
        if not self.params.reach_end:  # the grasp and the pre-grasp pose with h^t
            H = np.broadcast_to(ht, hf.shape)
            lp = surf.world_points(GraspBatch(W, np.array(H)).world_link_poses(hand))
            plan0 = np.minimum(low, lp[..., 2].min(axis=1) + dz)
            return plan0, np.where(plan0 >= thr, 0.0, np.nan), np.array(H)
        gs = np.asarray(self.params.pregrasp_closing, dtype=float)
        Q = (1.0 - gs)[:, None, None] * ht[None] + gs[:, None, None] * hf[None]  # (G, B, n)

        def plan_low(Qs: np.ndarray, rows: np.ndarray) -> np.ndarray:
            """Lowest point of the plans of grasps ``rows`` with the pre-grasp hands
            ``Qs`` ``(G', len(rows), n)``: one forward-kinematics batch."""
            Wg = np.broadcast_to(W[rows][None], (len(Qs), len(rows), 7)).reshape(-1, 7)
            lq = surf.world_points(GraspBatch(Wg, Qs.reshape(-1, hf.shape[1]))
                                   .world_link_poses(hand))[..., 2].min(axis=1)
            return np.minimum(low[rows][None], lq.reshape(len(Qs), len(rows))
                              + np.minimum(dz[rows], 0.0)[None])

        # the first opening for every grasp, the others only for the grasps it fails
        plan = np.full((len(gs), B), -np.inf)
        plan[:1] = plan_low(Q[:1], np.arange(B))
        rest = np.flatnonzero(plan[0] < thr)
        if len(gs) > 1 and len(rest):
            plan[1:, rest] = plan_low(Q[1:, rest], rest)
        ok = plan >= thr
        first = np.where(ok.any(axis=0), ok.argmax(axis=0), plan.argmax(axis=0))
        cols = np.arange(B)
        gam = np.where(ok.any(axis=0), gs[first], np.nan)
        return plan[first, cols], gam, Q[first, cols]

    def lowest_point(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """Height (m) of the lowest hand surface point of each grasp's checked plan (the
        grasp and the start of the reach; with ``reach_end`` its end too) with its
        pre-grasp hand (:meth:`pregrasp_joints`), ``(B,)``."""
        return self._plan(grasps, context)[0]

    def pregrasp_joints(self, grasps: GraspBatch, context: ExpertContext) -> np.ndarray:
        """The pre-grasp hand of each grasp's plan, ``(B, n_joints)``: ``h^t``, or with
        ``reach_end`` ``h(g)`` with the first ``g`` of ``pregrasp_closing`` that clears
        the table (:class:`~mantra.interfaces.expert.ShapesPregrasp`)."""
        if not self.params.reach_end:  # h^t whatever the table: no kinematics needed
            hand = context.require("hand", self.name)
            validate_grasps(grasps, len(hand.joint_names))
            hf = np.asarray(grasps.joints, dtype=float)
            if context.query is None:
                return hf.copy()
            ht = hand.project_to_coupling(
                context.query.grasp_model.hand_configuration.pregrasp)[0]
            return np.repeat(ht[None], len(hf), axis=0)
        return self._plan(grasps, context)[2]

    def project(self, grasps: GraspBatch, context: ExpertContext) -> GraspBatch:
        """The grasps with every rejected one lifted along +z until the lowest point of
        its plan is on the plane; accepted grasps are returned unchanged. A pure
        translation of the wrist moves every hand point by the same amount, so the lifted
        grasp's plan has its lowest point exactly at ``table_height``."""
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
