"""Penetration is measured below the plugins (issue 21): the kernel never creates the
``collision`` expert by name, and an out-of-tree expert that measures penetration is the
one contact closure uses when it is in the expert set."""

from __future__ import annotations

from typing import ClassVar

import numpy as np

import mantra
from mantra.geometry.hand_penetration import HandPenetration, PointCloud
from mantra.geometry.primitives import box_surface
from mantra.grasp import as_object_model, synthesize
from mantra.interfaces.expert import (
    BaseExpert,
    ExpertContext,
    GraspBatch,
    MeasuresPenetration,
)


def _box():
    pts, nrm = box_surface([0.05, 0.07, 0.12], 3000, np.random.default_rng(0))
    return pts, nrm


def test_collision_expert_measures_what_hand_penetration_measures(wsg50):
    """The expert is ``-k * sum`` of the kernel's measurement, on both methods, table
    plane included."""
    pts, nrm = _box()
    rng = np.random.default_rng(1)
    W = np.tile([0.0, 0.0, 0.12, 1.0, 0.0, 0.0, 0.0], (64, 1))
    W[:, :3] += rng.uniform(-0.05, 0.05, (64, 3))
    lim = np.asarray(wsg50.joint_limits)
    Q = rng.uniform(lim[:, 0], lim[:, 1], (64, len(lim)))
    batch = GraspBatch(W, Q)
    ctx = ExpertContext(hand=wsg50, object_model=PointCloud(pts, nrm))
    for method in ("sdf", "points"):
        col = mantra.registry.create("expert", "collision",
                                     {"method": method, "table_height": 0.02})
        assert isinstance(col, MeasuresPenetration)
        ref = HandPenetration(method=method, table_height=0.02).depth(
            wsg50, ctx.object_model, batch.world_link_poses(wsg50))
        np.testing.assert_array_equal(col.penetration(batch, ctx), ref)
        np.testing.assert_array_equal(col.log_value(batch, ctx), -5000.0 * ref.sum(axis=1))
        assert (ref > 0).any() and (ref == 0).any()  # the batch has both kinds


class CountingCollision(BaseExpert):
    """An out-of-tree collision expert: the built-in's measurement, counting its calls."""

    name: ClassVar[str] = "counting_collision"
    calls = 0

    def __init__(self, **params):
        super().__init__(**params)
        self._measure = HandPenetration(n_per_link=64)

    def penetration(self, grasps, context):
        CountingCollision.calls += 1
        return self._measure.depth(context.hand, context.object_model,
                                   grasps.world_link_poses(context.hand))

    def log_value(self, grasps, context):
        return -5000.0 * self.penetration(grasps, context).sum(axis=1)


def test_contact_closure_measures_with_the_expert_set_s_own_penetration_expert(
        wsg50, wsg_model_gmm):
    """With no ``collision`` in the expert set, closing to contact uses the out-of-tree
    expert that measures penetration (no kernel file names either)."""
    mantra.registry.add("expert", CountingCollision)
    try:
        om = as_object_model(_box())
        cfg = {"n_candidates": 20, "n_iterations": 5, "n_results": 3, "close_to_contact": True}
        CountingCollision.calls = 0
        synthesize(wsg_model_gmm, om, wsg50, ["contact_query", "hand_configuration",
                                              "counting_collision"], cfg, rng=0)
        with_closure = CountingCollision.calls
        CountingCollision.calls = 0
        synthesize(wsg_model_gmm, om, wsg50, ["contact_query", "hand_configuration",
                                              "counting_collision"],
                   {**cfg, "close_to_contact": False}, rng=0)
        # closure measured with it: more calls than the ranking alone makes
        assert with_closure > CountingCollision.calls > 0
    finally:
        mantra.registry.remove("expert", "counting_collision")
