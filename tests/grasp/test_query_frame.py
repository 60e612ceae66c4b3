"""Query densities in a contact-centred frame (issue 22): each contact model records the
frame its Q_i lives in, saved in the model file; samplers and scorers use it the same
way for every density and every hand."""

import numpy as np
import pytest

from mantra import registry
from mantra.geometry import se3
from mantra.grasp import GraspModel, as_object_model, fit_query_densities, learn
from mantra.grasp.demonstration import demonstration_path as demo_path
from mantra.grasp.demonstration import load_demonstration
from mantra.grasp.sampling import sample_grasps
from mantra.interfaces.expert import GraspBatch

HAND_DEMOS = {"wsg50": "wsg50_box", "dlr_hit2": "dlr_hit2_tripod",
              "softhand": "softhand_box", "kg3": "kg3_cylinder",
              "allegro": "allegro_tripod", "robotiq_2f85": "robotiq_2f85_pinch",
              "jaco_hand": "jaco_hand_box"}


@pytest.fixture(scope="module")
def models():
    return {(h, d): learn(demo_path(demo), density=d)
            for h, demo in HAND_DEMOS.items() for d in ("gmm", "kde")}


def test_every_built_in_hand_has_a_default_demonstration_listed_here():
    assert set(HAND_DEMOS) == set(registry.names("hand"))


@pytest.mark.parametrize("hand", sorted(HAND_DEMOS))
@pytest.mark.parametrize("density", ["gmm", "kde"])
def test_frame_round_trip(models, hand, density):
    """A pose sampled in the query frame, taken to the world link pose and scored again,
    gives the same value; the frame sits on the demonstrated contact."""
    m = models[(hand, density)]
    demo = load_demonstration(demo_path(HAND_DEMOS[hand]))
    om = as_object_model(demo.points, normals=demo.normals)
    q = fit_query_densities(m, om, n_samples=120, rng=0)
    g = np.random.default_rng(1)
    for ln, dens in q.densities.items():
        T = m.contact_models[ln].query_frame
        assert np.allclose(T[3:], [0, 0, 0, 1]) and np.linalg.norm(T[:3]) < 0.12
        F = dens.sample(25, g)[:, :7]  # query-frame poses
        S = q.from_query_frame(ln, F)  # world link poses
        np.testing.assert_allclose(q.to_query_frame(ln, S), F, atol=1e-9)
        np.testing.assert_allclose(q.log_density(ln, S), dens.score_samples(F), rtol=1e-7,
                                   atol=1e-7)
        # the link frame is T^-1 away from the query frame
        np.testing.assert_allclose(se3.relative(F, S)[:, :3],
                                   np.broadcast_to(se3.inverse(T[None])[0, :3], (25, 3)),
                                   atol=1e-9)


def test_the_frame_is_the_weighted_contact_centre(models):
    """WSG 50: the pads' contact centre sits about 79 mm out along the finger."""
    m = models[("wsg50", "gmm")]
    for ln in ("left_finger", "right_finger"):
        c = m.contact_models[ln].query_frame[:3]
        assert 0.07 < c[2] < 0.09 and abs(c[0]) < 0.01, c


def test_the_frame_is_saved_and_old_models_load_with_the_link_frame(models, tmp_path):
    from mantra.npz_file import read_npz, write_npz

    m = models[("dlr_hit2", "gmm")]
    p = m.save(tmp_path / "m.npz")
    back = GraspModel.load(p)
    for ln, cm in m.contact_models.items():
        np.testing.assert_array_equal(back.contact_models[ln].query_frame, cm.query_frame)
    arrays, meta = read_npz(p, "grasp model")
    meta["schema_version"] = 1
    for lm in meta["contact_models"]:
        del lm["query_frame"]
    write_npz(tmp_path / "v1.npz", arrays, meta)
    old = GraspModel.load(tmp_path / "v1.npz")
    assert all(np.array_equal(cm.query_frame, [0, 0, 0, 0, 0, 0, 1])
               for cm in old.contact_models.values())


def test_link_frame_is_the_previous_behaviour(models):
    m = models[("wsg50", "gmm")]
    demo = load_demonstration(demo_path("wsg50_box"))
    om = as_object_model(demo.points, normals=demo.normals)
    link = fit_query_densities(m, om, n_samples=120, rng=0, frame="link")
    assert link.frames == {}
    contact = fit_query_densities(m, om, n_samples=120, rng=0)
    # the same Alg. 6 samples, moved to the contact frame
    for ln in link.links:
        np.testing.assert_allclose(contact.from_query_frame(ln, contact.samples[ln]),
                                   link.samples[ln], atol=1e-9)


def test_sampled_grasps_put_the_anchor_link_where_q_samples_it(models):
    m = models[("wsg50", "kde")]
    hand = registry.create("hand", "wsg50", {})
    demo = load_demonstration(demo_path("wsg50_box"))
    om = as_object_model(demo.points, normals=demo.normals)
    q = fit_query_densities(m, om, n_samples=120, rng=0)
    b = sample_grasps(q, hand, 40, rng=3, link="left_finger")
    s = b.link_poses[:, list(hand.link_names).index("left_finger")]
    # the KDE's kernels are narrow: each anchor's query frame is near an Alg. 6 sample
    f = q.to_query_frame("left_finger", s)
    d = np.linalg.norm(f[:, None, :3] - q.samples["left_finger"][None, :, :3], axis=2)
    assert np.median(d.min(axis=1)) < 0.02


def test_the_contact_normal_faces_the_demonstrated_face_and_is_saved(models, tmp_path):
    """WSG 50: each pad touched a side face of the box, whose outward normal points along
    the closing axis at the pad (the wrist's x axis), towards the pad; the normal is
    saved, and a file without it loads with None."""
    from mantra.errors import ModelFileError
    from mantra.npz_file import read_npz, write_npz

    m = models[("wsg50", "kde")]
    demo = load_demonstration(demo_path("wsg50_box"))
    hand = registry.create("hand", "wsg50", {})
    lp = GraspBatch(demo.grasp_wrist_pose[None], demo.grasp_joints[None]).world_link_poses(hand)[0]
    names = list(hand.link_names)
    sides = {}
    for ln in ("left_finger", "right_finger"):
        n = m.contact_models[ln].contact_normal
        assert n is not None and abs(np.linalg.norm(n) - 1.0) < 1e-9
        R = se3.to_matrix(lp[names.index(ln)])[:3, :3]
        c = se3.transform_points(lp[names.index(ln)][None],
                                 m.contact_models[ln].query_frame[None, :3])[0]
        n_world = R @ n
        # the pad sits on the side of the box the normal points to
        assert abs(n_world[0]) > 0.95 and np.sign(n_world[0]) == np.sign(c[0]), (n_world, c)
        sides[ln] = np.sign(c[0])
    assert sides["left_finger"] != sides["right_finger"]
    p = m.save(tmp_path / "m.npz")
    back = GraspModel.load(p)
    for ln, cm in m.contact_models.items():
        np.testing.assert_allclose(back.contact_models[ln].contact_normal, cm.contact_normal)
    arrays, meta = read_npz(p, "grasp model")
    for lm in meta["contact_models"]:
        del lm["contact_normal"]
    write_npz(tmp_path / "old.npz", arrays, meta)
    assert all(cm.contact_normal is None
               for cm in GraspModel.load(tmp_path / "old.npz").contact_models.values())
    meta["contact_models"][0]["contact_normal"] = [0.0, 0.0, 2.0]
    write_npz(tmp_path / "bad.npz", arrays, meta)
    with pytest.raises(ModelFileError, match="contact normal"):
        GraspModel.load(tmp_path / "bad.npz")
