import numpy as np
import pytest

import mantra
from mantra.errors import ModelFileError, ValidationError
from mantra.geometry import se3
from mantra.grasp import (
    GraspModel,
    HandConfigurationModel,
    as_object_model,
    bundled_demo,
    learn,
    learn_grasp_model,
    load_demonstration,
)
from mantra.grasp.contact_model import contact_data


def test_wsg50_models_both_fingers(wsg_model_gmm):
    m = wsg_model_gmm
    assert m.hand == "wsg50" and m.density == "gmm"
    assert set(m.links) == {"left_finger", "right_finger"}
    for cm in m.contact_models.values():
        assert cm.n_points >= 10 and cm.total_weight > 0
        assert cm.density.n_features_ == 2


def test_links_without_contact_get_no_model():
    d = load_demonstration(bundled_demo("kg3_cylinder"))
    hand = mantra.registry.create("hand", "kg3", {})
    m = learn_grasp_model(d, hand, "gmm")
    om = as_object_model(d.points, normals=d.normals)
    data = contact_data(hand, om, d.grasp_wrist_pose, d.grasp_joints)
    assert set(m.links) == {ln for ln, v in data.items() if len(v[0]) >= 10}
    assert "palm" not in m.links  # the palm stays above the cylinder
    assert set(m.links) < set(hand.contact_links)


def test_relative_poses_recompose_to_the_link_pose(wsg50):
    d = load_demonstration(bundled_demo("wsg50_box"))
    om = as_object_model(d.points, normals=d.normals)
    data = contact_data(wsg50, om, d.grasp_wrist_pose, d.grasp_joints)
    fk = wsg50.forward_kinematics(d.grasp_joints[None])[0]
    for ln, (X, w, dist) in data.items():
        assert np.all(dist < 0.01) and np.all((w > 0) & (w <= 1))
        assert np.all(np.diff(w[np.argsort(dist)]) <= 1e-12)  # weight falls with distance
        s = se3.compose(d.grasp_wrist_pose, fk[wsg50.link_names.index(ln)])
        # eq. 5.11: u = v^-1 o s, so v = s o u^-1 must be the frame of an object point
        v = se3.compose(np.tile(s, (len(X), 1)), se3.inverse(X[:, :7]))
        idx = [int(np.argmin(np.linalg.norm(om.frames[:, :3] - p, axis=1))) for p in v[:, :3]]
        np.testing.assert_allclose(v[:, :3], om.frames[idx, :3], atol=1e-9)
        assert np.all(se3.quat_angle(v[:, 3:], om.frames[idx, 3:]) < 1e-6)
        np.testing.assert_allclose(X[:, 7:], om.features[idx])


@pytest.mark.parametrize("density", ["gmm", "kde"])
def test_save_load_round_trip(tmp_path, density, request):
    m = request.getfixturevalue(f"wsg_model_{density}")
    p = m.save(tmp_path / "model")
    assert p.suffix == ".npz"
    with np.load(p, allow_pickle=False) as z:
        assert "__meta__" in z.files
    back = GraspModel.load(p)
    assert back.links == m.links and back.density == density
    X = next(iter(m.contact_models.values())).density.sample(20, 0)
    for ln in m.links:
        np.testing.assert_allclose(back.contact_models[ln].density.score_samples(X),
                                   m.contact_models[ln].density.score_samples(X))
    np.testing.assert_allclose(back.hand_configuration.centres_, m.hand_configuration.centres_)


def test_load_rejects_bad_files(tmp_path):
    with pytest.raises(ModelFileError, match="does not exist"):
        GraspModel.load(tmp_path / "none.npz")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(ModelFileError, match="not a mantra grasp model"):
        GraspModel.load(bad)


def test_learning_is_deterministic():
    a = learn(bundled_demo("wsg50_box"), "gmm")
    b = learn(bundled_demo("wsg50_box"), "gmm")
    for ln in a.links:
        np.testing.assert_array_equal(a.contact_models[ln].density.means_,
                                      b.contact_models[ln].density.means_)


def test_no_contact_is_a_clear_error(wsg50):
    d = load_demonstration(bundled_demo("wsg50_box"))
    d.points = d.points + np.array([0.3, 0.0, 0.0])
    with pytest.raises(ValidationError, match="no hand link has at least"):
        learn_grasp_model(d, wsg50, "gmm")


def test_hand_configuration_model():
    lim = np.array([[0.0, 1.0], [-1.0, 1.0]])
    hc = HandConfigurationModel([0.1, -0.5], [0.7, 0.5], lim, beta=0.5)
    # kernels from half-way back to the pre-grasp to half-way past the grasp
    np.testing.assert_allclose(hc.centres_[0], [1.0, 1.0])  # gamma = -beta, clipped
    np.testing.assert_allclose(hc.centres_[-1], [0.4, 0.0])
    ll = hc.log_density(np.array([[0.7, 0.5], [0.1, -0.5], [0.0, -1.0]]))
    assert ll[0] > ll[1] > ll[2]
    S = hc.sample(500, 0)
    assert np.all((S >= lim[:, 0]) & (S <= lim[:, 1]))
    assert np.abs(np.median(S, axis=0) - [0.7, 0.5]).max() < 0.15
    with pytest.raises(ValidationError, match="'beta' parameter"):
        HandConfigurationModel([0, 0], [1, 1], lim, beta=-1)
