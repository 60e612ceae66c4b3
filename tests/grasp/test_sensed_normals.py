"""Sensed-cloud normals point towards the camera that saw each point (right on concave
parts); clouds without sensor origins fall back to away-from-the-centroid."""

import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.grasp import as_object_model
from mantra.interfaces.sensor import PointCloud


def _inner_wall(n=4000, r=0.04, h=0.08):
    """The inside of a cup wall (a half cylinder seen through its opening) and the
    true normals, pointing to the axis (into the cup's hollow)."""
    g = np.random.default_rng(0)
    t = g.uniform(0.0, np.pi, n)
    z = g.uniform(0.0, h, n)
    P = np.stack([r * np.cos(t), r * np.sin(t), z], axis=1)
    # plus the outside of the far half of the wall (seen by a second camera)
    t2 = g.uniform(np.pi, 2 * np.pi, n)
    P2 = np.stack([r * np.cos(t2), r * np.sin(t2), g.uniform(0.0, h, n)], axis=1)
    N_in = -P[:, :2] / r
    N_out = P2[:, :2] / r
    pts = np.concatenate([P, P2])
    true = np.concatenate([np.c_[N_in, np.zeros(n)], np.c_[N_out, np.zeros(n)]])
    return pts, true


def test_normals_face_the_camera_that_saw_each_point():
    pts, true = _inner_wall()
    # camera 0 looks at the inner wall from inside the hollow's opening side; camera 1
    # at the outer far wall from outside
    cams = np.array([[0.0, -0.01, 0.04], [0.0, -0.5, 0.04]])
    view = np.r_[np.zeros(len(pts) // 2, int), np.ones(len(pts) // 2, int)]
    om = as_object_model(PointCloud(pts, view, cams), radius=0.012)
    agree = np.einsum("ij,ij->i", om.normals, true)
    assert np.mean(agree > 0.5) > 0.97
    # the centroid fallback gets the inner wall wrong
    om0 = as_object_model(pts, radius=0.012)
    inner = slice(0, len(pts) // 2)
    assert np.mean(np.einsum("ij,ij->i", om0.normals[inner], true[inner]) > 0) < 0.5


def test_bad_view_index_is_rejected():
    pts, _ = _inner_wall(200)
    with pytest.raises(ValidationError, match="view_index"):
        as_object_model(PointCloud(pts, np.full(len(pts), 3), np.zeros((2, 3))))


@pytest.mark.sim
def test_sensed_mug_normals_face_their_cameras():
    pytest.importorskip("pybullet")
    import mantra
    from mantra.objects import get_object
    from mantra.vision.sensing import sense_object

    b = mantra.registry.create("backend", "pybullet", {})
    try:
        b.reset()
        oid = b.load_object(get_object("mug"))
        pc = sense_object(b, oid, noise=False, rng=0, distance=0.5, height=0.35, n_views=4)
    finally:
        b.close()
    assert isinstance(pc, PointCloud) and len(pc.view_index) == len(pc.points)
    om = as_object_model(pc)
    to_cam = pc.camera_positions[pc.view_index] - pc.points
    assert np.all(np.einsum("ij,ij->i", om.normals, to_cam) > 0)
    # the centroid rule flips a good part of them (the mug's inside)
    om0 = as_object_model(pc.points)
    assert np.mean(np.einsum("ij,ij->i", om0.normals, to_cam) < 0) > 0.05
