"""Safety exploration (Alg. 11-13) with the real utilities and occupancy map on a synthetic
scene: a 6 cm box on a table, depth scans by ray casting, a scripted reach trajectory.

The collision probability of eq. 6.15 must fall as the safety views clear the reach path,
and stay high for a path through the observed box (Alg. 13 then rejects it)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("numba")

from mantra import registry  # noqa: E402
from mantra.interfaces.view_utility import (  # noqa: E402
    CameraIntrinsics,
    GraspContacts,
    ViewContext,
)
from mantra.testing.view_utility_checks import box_scan  # noqa: E402
from mantra.vision.nbv import Candidate, Planner, active_grasp  # noqa: E402
from mantra.vision.occupancy import OccupancyMap  # noqa: E402
from mantra.vision.views import ViewSet  # noqa: E402

INTR = CameraIntrinsics(width=160, height=120, fx=400.0, fy=400.0, cx=79.5, cy=59.5,
                        near=0.05, far=1.5)
CENTER = np.array([0.0, 0.0, 0.03])
WORKSPACE = np.stack([CENTER - 0.6, CENTER + 0.6])


def _column(x, y, z0, z1, half=0.006, step=0.004):
    """Points of a square finger-like prism (half side ``half``) from z0 down to z1."""
    g = np.arange(-half, half + 1e-9, step)
    z = np.arange(z1, z0 + 1e-9, step)
    X, Y, Z = np.meshgrid(x + g, y + g, z, indexing="ij")
    return np.stack([X.ravel(), Y.ravel(), Z.ravel()], axis=1)


class BoxWorld:
    """The :class:`mantra.vision.nbv.World` of the box scene: ``capture`` ray-casts the box
    and table from the view and inserts the scan; every grasp found is ``swept``."""

    def __init__(self, swept: np.ndarray, voxel_size: float = 0.005) -> None:
        self.views = ViewSet.thesis(CENTER, intrinsics=INTR)
        self.n_views = len(self.views)
        self.map = OccupancyMap(voxel_size)
        self.swept = swept
        self.points: list[np.ndarray] = []
        self.contacts = GraspContacts(points=np.array([[0.03, 0.0, 0.03], [-0.03, 0.0, 0.03]]),
                                      normals=np.array([[1.0, 0, 0], [-1.0, 0, 0]]),
                                      weights=np.array([0.5, 0.5]),
                                      link_normals=np.array([[-1.0, 0, 0], [1.0, 0, 0]]))
        self.log: list[tuple[str, float]] = []  # (phase, p of the path) after every view
        self._utilities: dict[str, object] = {}

    def p(self) -> float:
        return self.map.collision_estimate(self.swept, workspace=WORKSPACE).probability

    def capture(self, view, phase):
        pose = self.views[view]
        scan = box_scan(pose, INTR, stride=2)
        self.map.insert_cloud(scan, pose[:3], max_range=1.5)
        self.points.append(scan[scan[:, 2] > 0.002])
        self.log.append((phase, self.p()))

    def find_grasp(self):
        return Candidate("grasp", len(self.points), self.contacts, self.swept)

    def collision_probability(self, candidate):
        return self.p()

    def score(self, utility, views, candidate, taken):
        if utility not in self._utilities:
            self._utilities[utility] = registry.create("view_utility", utility, {"stride": 4}
                                                       if utility != "contact" else {})
        P = np.concatenate(self.points)
        ctx = ViewContext(self.map, INTR, region=np.stack([P.min(axis=0), P.max(axis=0)]),
                          grasp=self.contacts, trajectory=self.swept,
                          views_taken=self.views[taken])
        return self._utilities[utility].score(self.views[views], ctx)


def test_safety_views_clear_the_reach_path_and_the_probability_falls():
    # a finger reaching down beside the box's +x face, from 20 cm above the table
    w = BoxWorld(_column(0.045, 0.0, 0.2, 0.01))
    plan = active_grasp(Planner(w, "nbv", alpha=0.1, beta=0.0, max_safety_views=6))
    rec = plan.cycles[0]
    assert rec.prior_collision_probability > 0.99  # phase 1 left the path unobserved
    assert len(rec.phase2_views) >= 1
    p2 = [p for ph, p in w.log if ph == "phase2"]
    assert all(b <= a + 1e-12 for a, b in zip([rec.prior_collision_probability] + p2, p2,
                                              strict=False))  # never rises
    assert plan.safe and plan.collision_probability < 0.01 and rec.accepted
    e = w.map.collision_estimate(w.swept, workspace=WORKSPACE)
    assert e.n_unknown == 0 and e.n_occupied == 0 and e.n_free == e.n_voxels
    # safety exploration stopped because no view had anything left to learn (u_2 <= beta),
    # not because it ran out of views
    assert len(rec.phase2_views) < 6


def test_a_path_through_the_observed_box_stays_unsafe_and_is_rejected():
    # a finger reaching down through the middle of the box's top face
    w = BoxWorld(_column(0.0, 0.0, 0.2, 0.04))
    plan = active_grasp(Planner(w, "nbv", alpha=0.5, beta=0.0, max_safety_views=4,
                                max_cycles=2))
    assert [c.accepted for c in plan.cycles] == [False, False]  # Alg. 13 cycles back
    assert not plan.safe and plan.collision_probability > 0.99
    e = w.map.collision_estimate(w.swept, workspace=WORKSPACE)
    assert e.n_occupied > 0  # the box top is seen: a known obstacle, not just unknown
    # the obstacle alone (its free and unknown voxels left out) is already unsafe
    lab = w.map.labels(w.swept)
    assert w.map.collision_estimate(w.swept[lab == 1]).probability > 0.9


def test_collision_probability_is_eq_6_15_over_the_swept_voxels():
    w = BoxWorld(_column(0.045, 0.0, 0.2, 0.01))
    w.capture(0, "phase1")
    e = w.map.collision_estimate(w.swept, workspace=WORKSPACE)
    keys = np.unique(w.map.voxel_key(w.swept), axis=0)
    c = (keys + 0.5) * w.map.voxel_size
    lab, prob = w.map.labels(c), w.map.probability(c)
    assert (e.n_voxels, e.n_unknown, e.n_occupied) == (len(keys), np.sum(lab == -1),
                                                       np.sum(lab == 1))
    assert e.n_unknown > 0
    kappa = np.sum(lab == -1) * np.log(0.5) + np.sum(np.log1p(-prob[lab == 1]))  # eq. 6.16
    assert e.kappa == pytest.approx(kappa) and e.probability == pytest.approx(-np.expm1(kappa))


def test_safety_gain_stays_positive_while_part_of_a_mostly_cleared_path_is_unknown():
    # twelve low views clear the lower part of the path many times over (clamped free);
    # the top of the reach is still unknown: some view must promise information (> 0)
    w = BoxWorld(_column(0.045, 0.0, 0.2, 0.01))
    low = [int(v) for v in np.argsort(w.views.positions[:, 2])[:12]]
    for v in low:
        w.capture(v, "phase1")
    e = w.map.collision_estimate(w.swept, workspace=WORKSPACE)
    assert e.n_unknown > 0 and e.n_free > 2 * e.n_unknown
    rest = np.array([i for i in range(w.n_views) if i not in low])
    s = w.score("safety", rest, w.find_grasp(), low)
    assert s.max() > 0  # the cleared voxels' negative gain made every view < 0 before
    # and the most promising view does clear part of what is unknown
    w.capture(int(rest[np.argmax(s)]), "phase2")
    assert w.map.collision_estimate(w.swept, workspace=WORKSPACE).n_unknown < e.n_unknown
