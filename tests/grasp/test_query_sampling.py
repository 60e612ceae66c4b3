import numpy as np
import pytest

import mantra
from mantra.errors import ValidationError
from mantra.geometry import se3
from mantra.grasp import (
    as_object_model,
    bundled_demo,
    fit_query_densities,
    learn,
    load_demonstration,
    sample_grasps,
    synthesize,
)


@pytest.fixture(scope="module")
def demo_object():
    d = load_demonstration(bundled_demo("wsg50_box"))
    return d, as_object_model(d.points, normals=d.normals)


@pytest.mark.parametrize("density", ["gmm", "kde"])
def test_query_density_peaks_near_the_demonstrated_link_pose(density, demo_object, wsg50,
                                                             request):
    d, om = demo_object
    m = request.getfixturevalue(f"wsg_model_{density}")
    q = fit_query_densities(m, om, 300, rng=0)
    assert set(q.links) == set(m.links)
    fk = wsg50.forward_kinematics(d.grasp_joints[None])[0]
    for ln, dens in q.densities.items():
        s = se3.compose(d.grasp_wrist_pose, fk[wsg50.link_names.index(ln)])
        away = s.copy()
        away[2] += 0.2
        ll = dens.score_samples(np.stack([s, away]))
        assert ll[0] > ll[1] + 10
        np.testing.assert_allclose(q.weights[ln].sum(), 1.0)


def test_query_densities_are_deterministic(demo_object, wsg_model_gmm):
    _, om = demo_object
    a = fit_query_densities(wsg_model_gmm, om, 100, rng=3)
    b = fit_query_densities(wsg_model_gmm, om, 100, rng=3)
    for ln in a.links:
        np.testing.assert_array_equal(a.samples[ln], b.samples[ln])
    with pytest.raises(ValidationError, match="n_samples"):
        fit_query_densities(wsg_model_gmm, om, 5)


def test_sampled_grasps_put_the_anchor_link_on_its_query_sample(demo_object, wsg50,
                                                                wsg_model_gmm):
    _, om = demo_object
    q = fit_query_densities(wsg_model_gmm, om, 100, rng=0)
    ln = q.links[0]
    rng = np.random.default_rng(5)
    H = sample_grasps(q, wsg50, 20, rng, link=ln)
    # replay the same draws: the anchor link's world pose is exactly the Q_i sample
    rng2 = np.random.default_rng(5)
    S = q.from_query_frame(ln, q.densities[ln].sample(20, rng2)[:, :7])  # query -> link
    li = wsg50.link_names.index(ln)
    np.testing.assert_allclose(H.link_poses[:, li, :3], S[:, :3], atol=1e-9)
    assert np.all(se3.quat_angle(H.link_poses[:, li, 3:], S[:, 3:]) < 1e-6)
    lim = wsg50.joint_limits
    assert np.all((H.joints >= lim[:, 0]) & (H.joints <= lim[:, 1]))
    with pytest.raises(ValidationError, match="no query density"):
        sample_grasps(q, wsg50, 3, 0, link="base_link")


@pytest.mark.parametrize("demo", ["kg3_cylinder", "dlr_hit2_cylinder", "softhand_cylinder"])
def test_other_hands_synthesise_on_their_demo_object(demo):
    d = load_demonstration(bundled_demo(demo))
    hand = mantra.registry.create("hand", d.hand, {})
    m = learn(bundled_demo(demo), "gmm")
    assert len(m.contact_models) >= 2  # the grasp touches the object with several links
    om = as_object_model(d.points, normals=d.normals)
    cfg = {"n_candidates": 60, "n_iterations": 20, "keep_fraction": 0.1, "n_query_samples": 150}
    got = synthesize(m, om, hand, config=cfg, rng=0)
    assert got and np.all(np.isfinite([g.log_value for g in got]))
    assert got[0].joints.shape == (len(hand.joint_names),)
