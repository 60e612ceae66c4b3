"""Tracking a moving object from its clouds alone (section 5.8's moving object): the
tracker recovers a known motion, predicts ahead, ignores occluded frames and the hand's
own points; one moving-condition episode on an easy object lifts it."""

import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.geometry import se3
from mantra.grasp.object_tracking import CloudTracker, remove_hand_points


def _yawed(P, deg, about):
    a = np.deg2rad(deg)
    R = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    return (P - about) @ R.T + about


def _noisy(P, rng, sigma=0.0005):
    return P + rng.normal(0.0, sigma, P.shape)


def test_a_translated_cloud_is_tracked_and_predicted(box):
    """A box cloud carried at a known 5 cm/s along a known direction (30 Hz frames, 0.5 mm
    noise): the tracked motion matches the translation, the velocity the speed, and the
    prediction 0.5 s ahead (a reach) lands within 5 mm of where the box will be."""
    rng = np.random.default_rng(0)
    v = 0.05 * np.array([np.cos(0.7), np.sin(0.7), 0.0])
    trk = CloudTracker(box, 0.0)
    for k in range(1, 13):
        t = k / 30.0
        assert trk.observe(_noisy(box + v * t, rng), t)
    last = trk.frames[-1]
    assert np.linalg.norm(last.motion[:3] - v * last.t) < 0.002
    assert np.linalg.norm(trk.velocity - v) < 0.005
    t_c = last.t + 0.5
    c_true = box.mean(axis=0) + v * t_c
    assert np.linalg.norm(trk.predicted_centroid(t_c) - c_true) < 0.005
    # the prediction at t_c is a pose that takes the reference onto the moved cloud
    moved = se3.transform_points(trk.predict(t_c), box)
    assert np.abs(moved - (box + v * t_c)).max() < 0.006


def test_a_static_cloud_predicts_no_motion(box):
    rng = np.random.default_rng(1)
    trk = CloudTracker(box, 0.0)
    for k in range(1, 10):
        trk.observe(_noisy(box, rng), k / 30.0)
    assert np.linalg.norm(trk.velocity) < 0.003
    assert np.linalg.norm(trk.predicted_centroid(2.0) - box.mean(axis=0)) < 0.006


def test_a_yawed_and_moved_cloud_is_aligned(box):
    c = box.mean(axis=0)
    trk = CloudTracker(box, 0.0)
    target = _yawed(box, 10.0, c) + [0.02, -0.01, 0.0]
    assert trk.observe(target, 0.1)
    assert np.abs(se3.transform_points(trk.frames[-1].motion, box) - target).max() < 0.003


def test_occluded_frames_are_rejected_and_the_prediction_runs_on(box):
    """A frame keeping fewer than min_fraction of the points (the hand hides the
    object) is not used; the prediction extrapolates from the last used frame."""
    v = np.array([0.04, 0.0, 0.0])
    trk = CloudTracker(box, 0.0, min_fraction=0.5)
    for k in range(1, 9):
        trk.observe(box + v * k / 30.0, k / 30.0)
    n = len(trk.frames)
    order = np.argsort(box[:, 0])
    hidden = (box + v * 0.4)[order[: len(box) // 5]]  # a fifth of the box is seen
    assert not trk.observe(hidden, 0.4)
    assert trk.n_rejected == 1 and len(trk.frames) == n
    assert np.linalg.norm(trk.predicted_centroid(0.6) - (box.mean(axis=0) + v * 0.6)) < 0.004


def test_far_points_are_gated_out(box):
    """Points far from the object where it is predicted (the hand, clutter) do not pull
    the alignment."""
    rng = np.random.default_rng(2)
    trk = CloudTracker(box, 0.0)
    clutter = box.mean(axis=0) + [0.08, 0.0, 0.0] + rng.normal(0, 0.01, (len(box) // 2, 3))
    assert trk.observe(np.vstack([box + [0.005, 0, 0], clutter]), 0.1)
    assert np.linalg.norm(trk.frames[-1].motion[:3] - [0.005, 0, 0]) < 0.002


def test_bad_reference_is_rejected():
    with pytest.raises(ValidationError, match="reference"):
        CloudTracker(np.zeros((2, 3)), 0.0)
    with pytest.raises(ValidationError, match="window"):
        CloudTracker(np.zeros((10, 3)) + np.arange(10)[:, None], 0.0, window=1)


def test_hand_points_are_removed_object_points_kept(wsg50, box):
    """The self-filter drops points on the hand's links at its posture and keeps the
    object's: an object 10 cm away loses nothing."""
    from mantra.geometry.hand_surface import link_surface, world_link_poses

    wrist = np.array([0.0, 0.0, 0.3, 0.0, 1.0, 0.0, 0.0])  # hand above, pointing down
    q = np.asarray(wsg50.pregrasp_configuration(), dtype=float)
    surf = link_surface(wsg50, n_per_link=300, seed=7)  # other samples than the filter's
    H = surf.world_points(world_link_poses(wsg50, wrist[None], q[None]))[0]
    obj = box + [0.1, 0.0, 0.0] - [box[:, 0].mean(), box[:, 1].mean(), 0.0]
    kept = remove_hand_points(np.vstack([H, obj]), wsg50, wrist, q, radius=0.01)
    assert len(kept) == len(obj)
    np.testing.assert_allclose(kept, obj)


@pytest.mark.sim
@pytest.mark.slow
def test_a_moving_execution_on_a_cylinder_lifts_it():
    """The moving condition on an easy object: a cylinder carried on along x at 5 cm/s
    while the hand reaches (the campaign's carry_on condition); the tracker sees it move
    at that speed from the clouds, predicts it within 1 cm at contact, and the hand
    following it lifts it."""
    from mantra.eval.online_trial import run_online_episode

    res = run_online_episode("cylinder_030_090", seed=1, image_size=[320, 240],
                             path_length=0.06, max_updates=60, refresh_shift=0.01,
                             shift_refresh="move", direction_deg=0.0,
                             execution="moving", path_end="continue")
    assert res.converged and res.moving_at_convergence
    m = res.moving
    assert m["frames"] > 0 and abs(m["tracked_speed"] - 0.05) < 0.01
    assert m["tracking_error"] < 0.01
    assert res.success, res.reason
    # the object went on past where the grasp converged: it moved during the reach
    tr = m["trace"]
    assert tr["true_centroids"][-1][0] - tr["true_centroids"][0][0] > 0.01
    # without the tracking the hand goes where the grasp was planned: centimetres off
    blind = run_online_episode("cylinder_030_090", seed=1, image_size=[320, 240],
                               path_length=0.06, max_updates=60, refresh_shift=0.01,
                               shift_refresh="move", direction_deg=0.0,
                               execution="moving_untracked", path_end="continue")
    assert blind.n_updates == res.n_updates and blind.moving["frames_used"] == 0
    assert blind.moving["tracking_error"] > 0.01 > m["tracking_error"]
