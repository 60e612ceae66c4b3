import numpy as np
import pytest

from mantra.interfaces.expert import ExpertContext, GraspBatch
from mantra.plugins.experts.contact_presence import ContactPresenceExpert
from mantra.testing import parametrize_with_checks
from mantra.testing.expert_checks import expert_fixture


@parametrize_with_checks([ContactPresenceExpert])
def test_conformance(component, check):
    check(component)


@pytest.mark.parametrize("at", ["centre", "surface"])
def test_the_demonstrated_grasp_makes_its_contacts_and_a_shifted_one_does_not(at):
    """The demonstration (row 0 of the fixture) touches the demonstrated object with both
    pads; the same grasp moved 3 cm sideways along the closing axis puts one pad in the
    object and the other 3 cm off it, and is rejected (at the contact centres both are
    off the surface: the buried one 1.5 cm inside); far grasps are rejected."""
    g, ctx = expert_fixture()
    e = ContactPresenceExpert(at=at)
    links, gap = e.gaps(GraspBatch(g.wrist_poses[:1], g.joints[:1]), ctx)
    assert sorted(links) == sorted(ctx.query.grasp_model.contact_models)
    assert np.all(gap[0] <= 0.003), gap
    assert e.log_value(GraspBatch(g.wrist_poses[:1], g.joints[:1]), ctx)[0] == 0.0
    # the closing axis: from one pad to the other, in the world
    lp = GraspBatch(g.wrist_poses[:1], g.joints[:1]).world_link_poses(ctx.hand)[0]
    names = list(ctx.hand.link_names)
    a, b = (lp[names.index(ln), :3] for ln in links)
    W = g.wrist_poses[:1].copy()
    W[0, :3] += 0.03 * (b - a) / np.linalg.norm(b - a)
    shifted = GraspBatch(W, g.joints[:1])
    _, gs = e.gaps(shifted, ctx)
    assert gs.max() > 0.02, gs
    if at == "surface":  # the other pad is in the object: its surface meets the cloud
        assert gs.min() < 0.005, gs
    assert e.log_value(shifted, ctx)[0] == -np.inf
    # the last two rows of the fixture are metres away from everything
    assert np.all(e.log_value(GraspBatch(g.wrist_poses[-2:], g.joints[-2:]), ctx) == -np.inf)


def _exact_gaps(e, batch, ctx):
    """Per grasp and demonstrated contact link, the exact smallest distance to the cloud
    (every surface sample against every point)."""
    from scipy.spatial import cKDTree

    from mantra.geometry.hand_surface import link_surface

    links = [ln for ln in ctx.query.grasp_model.contact_models]
    surf = link_surface(ctx.hand, links, n_per_link=e.params.n_per_link)
    W = surf.world_points(batch.world_link_poses(ctx.hand))
    d = cKDTree(ctx.object_model.points).query(W.reshape(-1, 3))[0].reshape(W.shape[:2])
    return np.stack([d[:, surf.owner == k].min(axis=1) for k in range(len(surf.links))], 1)


def test_decisions_are_those_of_the_exact_distance_at_every_threshold():
    """The distance grid only speeds the test up: at every threshold, including ones
    that fall between the grid's cells, the accepted grasps are exactly those whose every
    demonstrated contact link is within it of a cloud point."""
    g, ctx = expert_fixture()
    rng = np.random.default_rng(3)
    W = np.repeat(g.wrist_poses[:-2], 8, axis=0)
    W[:, :3] += rng.normal(0.0, 0.006, (len(W), 3))  # gaps spread around a few mm
    batch = GraspBatch(W, np.repeat(g.joints[:-2], 8, axis=0))
    exact = _exact_gaps(ContactPresenceExpert(), batch, ctx).max(axis=1)
    for cut in (0.001, 0.0027, 0.005, 0.0083, 0.015):
        e = ContactPresenceExpert(max_distance=cut, at="surface")
        v = e.log_value(GraspBatch(batch.wrist_poses, batch.joints), ctx)
        assert np.array_equal(v == 0.0, exact <= cut), cut
        assert set(np.unique(v)) <= {0.0, -np.inf}
    assert 0 < np.sum(exact <= 0.005) < len(exact)  # the batch tests both outcomes


def test_a_pad_in_the_air_beside_the_object_is_a_missing_contact():
    """Raised along the approach until the pads are above the demonstrated box's top face,
    the fingers' sides still graze it (``at: surface`` accepts) while the contact centres,
    where the demonstration touched, are in the air (``at: centre`` rejects)."""
    from mantra.geometry import se3

    g, ctx = expert_fixture()
    W0, q = g.wrist_poses[:1], g.joints[:1]
    approach = se3.to_matrix(W0)[0, :3, 2]  # mantra's approach axis: the wrist's +z
    centre, surface = ContactPresenceExpert(at="centre"), ContactPresenceExpert(at="surface")
    seen = []
    for back in np.arange(0.0, 0.08, 0.002):
        W = W0.copy()
        W[0, :3] -= back * approach
        b = GraspBatch(W, q)
        seen.append((centre.log_value(b, ctx)[0], surface.log_value(GraspBatch(W, q), ctx)[0]))
    assert seen[0] == (0.0, 0.0)
    assert (-np.inf, 0.0) in seen  # a retreat where only the centres have left the object
    # and never the other way round: a centre on the object means its link is on it
    assert (0.0, -np.inf) not in seen


def test_without_demonstrated_contacts_on_the_hand_every_grasp_is_accepted():
    """A grasp model whose contact links are not links of the hand has nothing to check."""
    g, ctx = expert_fixture()

    class _Model:
        contact_models = {"no_such_link": None}

    class _Query:
        grasp_model = _Model()

    c2 = ExpertContext(hand=ctx.hand, object_model=ctx.object_model, query=_Query())
    assert np.all(ContactPresenceExpert().log_value(GraspBatch(g.wrist_poses, g.joints), c2) == 0.0)


def test_a_model_without_contact_centres_is_refused_at_the_centre():
    """A schema-1 model file has the link frames as its query frames: no contact centre
    to measure from. The expert says so instead of measuring from the link origins."""
    import copy

    import pytest

    from mantra.errors import ValidationError
    from mantra.grasp.contact_model import IDENTITY

    g, ctx = expert_fixture()
    query = copy.copy(ctx.query)
    query.grasp_model = copy.deepcopy(ctx.query.grasp_model)
    for cm in query.grasp_model.contact_models.values():
        cm.query_frame = IDENTITY.copy()
    c2 = ExpertContext(hand=ctx.hand, object_model=ctx.object_model, query=query)
    batch = GraspBatch(g.wrist_poses[:1], g.joints[:1])
    with pytest.raises(ValidationError, match="no demonstrated contact centres"):
        ContactPresenceExpert().log_value(batch, c2)
    assert ContactPresenceExpert(at="surface").log_value(batch, c2)[0] == 0.0


def test_max_angle_rejects_a_pad_over_the_top_face_that_the_gap_alone_accepts():
    """The demonstration's pads touch the box's side faces near its top (z = 0.12 m).
    Raised 2 cm and closed 1 cm per jaw, both contact centres sit 5 mm above the top face:
    within max_distance, so the gap accepts the grasp, but the nearest sensed surface faces
    up while the demonstrated contacts faced sideways (about 80 degrees apart), so
    max_angle rejects it. The demonstration itself faces its contacts within 15 degrees."""
    g, ctx = expert_fixture()
    demo = GraspBatch(g.wrist_poses[:1], g.joints[:1])
    e = ContactPresenceExpert(max_angle=45.0)
    _, gap, angle = e.contacts(demo, ctx)
    assert np.all(gap <= 0.003) and np.all(angle < 15.0), (gap, angle)
    assert e.log_value(demo, ctx)[0] == 0.0
    W = g.wrist_poses[:1].copy()
    W[0, 2] += 0.0205
    over = GraspBatch(W, g.joints[:1] + 0.01)
    _, gap, angle = e.contacts(over, ctx)
    assert np.all(gap < 0.008), gap
    assert np.all(angle > 60.0), angle
    assert ContactPresenceExpert().log_value(over, ctx)[0] == 0.0
    assert e.log_value(over, ctx)[0] == -np.inf
    assert ContactPresenceExpert(max_angle=89.0).contacts(over, ctx)[2] is not None
    # without max_angle nothing is measured
    assert ContactPresenceExpert().contacts(over, ctx)[2] is None


def test_max_angle_needs_centres_and_recorded_normals():
    from dataclasses import replace
    from types import SimpleNamespace

    from mantra.errors import ValidationError

    with pytest.raises(ValidationError, match="at: centre"):
        ContactPresenceExpert(at="surface", max_angle=45.0)
    g, ctx = expert_fixture()
    gm = ctx.query.grasp_model
    old = replace(gm, contact_models={ln: replace(cm, contact_normal=None)
                                      for ln, cm in gm.contact_models.items()})
    ctx_old = ExpertContext(hand=ctx.hand, object_model=ctx.object_model,
                            query=SimpleNamespace(grasp_model=old))
    batch = GraspBatch(g.wrist_poses[:1], g.joints[:1])
    with pytest.raises(ValidationError, match="learn it again"):
        ContactPresenceExpert(max_angle=45.0).log_value(batch, ctx_old)
    assert ContactPresenceExpert().log_value(batch, ctx_old)[0] == 0.0
