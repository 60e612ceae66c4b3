import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.interfaces.expert import ExpertContext, GraspBatch
from mantra.plugins.experts.contact_query import ContactQueryExpert
from mantra.testing import parametrize_with_checks
from mantra.testing.expert_checks import expert_fixture


@parametrize_with_checks([ContactQueryExpert])
def test_conformance(component, check):
    check(component)


def test_demonstrated_grasp_scores_higher_than_far_grasps():
    g, ctx = expert_fixture()
    v = ContactQueryExpert().log_value(GraspBatch(g.wrist_poses, g.joints), ctx)
    assert v[0] > v[-1] + 100 and v[0] > v[-2] + 100  # demo grasp vs 5 m away
    assert np.all(v >= 2 * ContactQueryExpert().params.floor)


def test_sums_the_links_query_densities():
    g, ctx = expert_fixture()
    batch = GraspBatch(g.wrist_poses[:3], g.joints[:3])
    v = ContactQueryExpert().log_value(batch, ctx)
    poses = batch.world_link_poses(ctx.hand)
    names = ctx.hand.link_names
    floor = ContactQueryExpert().params.floor
    # each Q_i scores the pose of its link's query frame (the link pose composed with it)
    manual = sum(np.maximum(d.score_samples(ctx.query.to_query_frame(
        ln, poses[:, names.index(ln)])), floor) for ln, d in ctx.query.densities.items())
    np.testing.assert_allclose(v, manual)


def test_needs_query_densities():
    g, ctx = expert_fixture()
    with pytest.raises(ValidationError, match="context.query"):
        ContactQueryExpert().log_value(g, ExpertContext(hand=ctx.hand))
