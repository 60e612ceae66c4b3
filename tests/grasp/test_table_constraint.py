"""A known table is a hard constraint (issue 23): no hand link below it, in synthesis, in
the expert set every capability's runner uses (offline, online queue, active vision), and
in a recorded demonstration."""

from __future__ import annotations

import numpy as np
import pytest

import mantra
from mantra.geometry.primitives import box_surface
from mantra.grasp import as_object_model, synthesize
from mantra.grasp.pipeline import GraspRunner, expert_specs
from mantra.grasp.synthesis import build_experts, default_experts
from mantra.interfaces.expert import ExpertContext, GraspBatch

DOWN = [1.0, 0.0, 0.0, 0.0]  # wrist rotated pi about x: the WSG 50 approaches along -z


def _plane(**params):
    return mantra.registry.create("expert", "support_plane", params)


def test_support_plane_rejects_a_hand_below_the_table(wsg50):
    q = wsg50.pregrasp_configuration()
    above = GraspBatch(np.array([[0.0, 0.0, 0.25, *DOWN]]), q[None])
    # the fingertips reach 0.1535 m below the wrist: 3 cm into a table at z = 0
    below = GraspBatch(np.array([[0.0, 0.0, 0.1235, *DOWN]]), q[None])
    ctx = ExpertContext(hand=wsg50)
    plane = _plane(table_height=0.0, pregrasp_distance=0.0)
    assert plane.hard
    assert plane.log_value(above, ctx)[0] == 0.0
    assert plane.log_value(below, ctx)[0] == -np.inf
    low = plane.lowest_point(below, ctx)[0]
    assert -0.035 < low < -0.025, low
    # no table: everything accepted; the tolerance admits a finger resting on the table
    assert _plane().log_value(below, ctx)[0] == 0.0
    assert _plane(table_height=0.0, tolerance=0.04,
                  pregrasp_distance=0.0).log_value(below, ctx)[0] == 0.0


def test_support_plane_checks_the_pregrasp_too(wsg50):
    """A grasp from below: the hand at the grasp clears the table, its pre-grasp (10 cm
    back along the approach axis) is under it."""
    q = wsg50.pregrasp_configuration()
    up = [0.0, 0.0, 0.0, 1.0]  # approach along +z: from below
    g = GraspBatch(np.array([[0.0, 0.0, 0.05, *up]]), q[None])
    ctx = ExpertContext(hand=wsg50)
    assert _plane(table_height=0.0, pregrasp_distance=0.0).log_value(g, ctx)[0] == 0.0
    assert _plane(table_height=0.0).log_value(g, ctx)[0] == -np.inf


def test_every_capability_s_expert_set_has_the_table_as_a_hard_constraint(wsg50):
    """Offline synthesis, the online queue (online_trial: runner.expert_set()) and the
    active-vision episode (SimulatedWorld's GraspRunner) all take the runner's set; a
    config's own expert list gets the support plane when a table is known."""
    runner = GraspRunner(wsg50, table_height=0.01)
    (sp,) = [e for e in build_experts(runner.expert_set()) if e.name == "support_plane"]
    assert sp.hard and sp.params.table_height == 0.01
    specs = expert_specs(["contact_query", "collision"], 0.01)
    assert [s["name"] for s in specs] == ["contact_query", "collision", "support_plane"]
    assert specs[-1]["params"]["table_height"] == 0.01
    assert [s["name"] for s in expert_specs(["contact_query"], None)] == ["contact_query"]
    assert all(e.params.table_height is None for e in build_experts(default_experts())
               if e.name == "support_plane")
    # the thesis' Fig. 5.9 protocol: eq. 5.19's experts alone (support_plane: false)
    thesis = build_experts(default_experts(0.0, support_plane=False))
    assert [e.name for e in thesis] == ["contact_query", "hand_configuration", "collision"]
    assert thesis[-1].params.table_height == 0.0


@pytest.mark.slow
def test_synthesised_grasps_stay_above_the_table(wsg50, wsg_model_gmm):
    """On a flat box (2.5 cm tall) the soft table term of the collision expert alone lets
    jaws 6-11 mm into the table; with the support plane every ranked grasp keeps each link
    above it, at the grasp and its pre-grasp."""
    pts, nrm = box_surface([0.12, 0.08, 0.025], 3000, np.random.default_rng(0))
    om = as_object_model((pts + [0.0, 0.0, 0.0125], nrm))
    cfg = {"n_candidates": 200, "n_iterations": 20, "n_results": 10}
    plane = _plane(table_height=0.0)
    ctx = ExpertContext(hand=wsg50)

    def lowest(grasps):
        W = np.array([g.wrist_pose for g in grasps])
        Q = np.array([g.joints for g in grasps])
        return plane.lowest_point(GraspBatch(W, Q), ctx)

    soft = [e for e in default_experts(0.0) if not (isinstance(e, dict)
                                                    and e["name"] == "support_plane")]
    assert "support_plane" not in soft
    free = synthesize(wsg_model_gmm, om, wsg50, soft, cfg, rng=1)
    assert lowest(free).min() < -0.004  # the constraint binds on this object
    grasps = synthesize(wsg_model_gmm, om, wsg50, default_experts(0.0), cfg, rng=1)
    assert grasps
    assert np.all(lowest(grasps) >= -0.002)
    assert np.isfinite([g.log_value for g in grasps]).all()
