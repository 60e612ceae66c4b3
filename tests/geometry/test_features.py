"""Tests of the object model O(v, r): normals, principal curvatures and frames."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from mantra.errors import ValidationError
from mantra.geometry.features import ObjectModel, estimate_features


def sphere(n, R, seed=0, centre=(0.0, 0.0, 0.0)):
    v = np.random.default_rng(seed).normal(size=(n, 3))
    return np.asarray(centre) + R * v / np.linalg.norm(v, axis=1, keepdims=True)


def cylinder(n, R, h=0.2, seed=0):
    g = np.random.default_rng(seed)
    th = g.uniform(0, 2 * np.pi, n)
    return np.c_[R * np.cos(th), R * np.sin(th), g.uniform(-h / 2, h / 2, n)]


@pytest.mark.parametrize("R", [0.03, 0.08])
def test_sphere_curvature_is_one_over_radius(R):
    om = ObjectModel.from_points(sphere(int(40000 * (R / 0.05) ** 2), R), radius=0.01)
    k = np.median(om.curvatures, axis=0)
    np.testing.assert_allclose(k, [1 / R, 1 / R], rtol=0.05)
    assert np.all(om.curvatures[:, 0] >= om.curvatures[:, 1])


def test_plane_curvature_is_zero_and_normals_consistent():
    g = np.random.default_rng(1)
    P = np.c_[g.uniform(-0.1, 0.1, (20000, 2)), np.zeros(20000)]
    om = ObjectModel.from_points(P, radius=0.01, viewpoint=[0, 0, 1])
    assert np.max(om.curvatures) < 1e-6
    assert np.all(om.normals[:, 2] > 0.999)  # towards the viewpoint


def test_cylinder_principal_curvatures_and_direction():
    R = 0.04
    om = ObjectModel.from_points(cylinder(40000, R), radius=0.01)
    inner = np.abs(om.points[:, 2]) < 0.08  # away from the rims
    k = np.median(om.curvatures[inner], axis=0)
    assert abs(k[0] - 1 / R) < 0.05 / R and k[1] < 0.1 / R
    # first principal direction goes around the axis, perpendicular to it
    assert np.median(np.abs(om.directions[inner, 2])) < 0.05


def test_normals_point_outward():
    om = ObjectModel.from_points(sphere(20000, 0.05, centre=(0.3, -0.2, 0.1)), radius=0.01)
    radial = om.points - np.array([0.3, -0.2, 0.1])
    cos = np.einsum("ij,ij->i", om.normals, radial) / np.linalg.norm(radial, axis=1)
    assert np.all(cos > 0.99)


def test_frames_are_right_handed_unit_and_match_fields():
    om = ObjectModel.from_points(cylinder(20000, 0.05), radius=0.012)
    assert om.frames.shape == (len(om), 7)
    np.testing.assert_allclose(np.linalg.norm(om.frames[:, 3:], axis=1), 1.0, atol=1e-12)
    M = Rotation.from_quat(om.frames[:, 3:]).as_matrix()
    np.testing.assert_allclose(np.linalg.det(M), 1.0, atol=1e-9)
    np.testing.assert_allclose(M[:, :, 2], om.normals, atol=1e-9)
    np.testing.assert_allclose(M[:, :, 0], om.directions, atol=1e-9)
    np.testing.assert_allclose(om.frames[:, :3], om.points)
    np.testing.assert_allclose(om.principal_directions[:, 1], M[:, :, 1], atol=1e-9)
    assert om.features.shape == (len(om), 2)


def test_sampling_uniform_and_weighted():
    om = ObjectModel.from_points(sphere(5000, 0.05), radius=0.015)
    poses, feats = om.sample(100, np.random.default_rng(0))
    assert poses.shape == (100, 7) and feats.shape == (100, 2)
    w = np.zeros(len(om))
    w[7] = 1.0
    poses, feats = om.sample(10, 0, weights=w)
    assert np.all(poses == om.frames[7]) and np.all(feats == om.curvatures[7])
    with pytest.raises(ValidationError):
        om.sample(5, 0, weights=-w)


def test_given_normals_are_oriented_not_reestimated():
    P = sphere(5000, 0.05)
    om = ObjectModel.from_points(P, radius=0.015, normals=-P / 0.05)  # inward given
    np.testing.assert_allclose(om.normals, P / 0.05, atol=1e-12)


@pytest.mark.parametrize("bad, match", [
    (np.zeros((0, 3)), "empty"),
    (np.zeros((10, 2)), "shape"),
    (np.array([[0, 0, np.nan]] * 10), "NaN"),
    (np.zeros((2, 3)), "at least"),
])
def test_bad_clouds_raise(bad, match):
    with pytest.raises(ValidationError, match=match):
        ObjectModel.from_points(bad)


def test_too_small_radius_raises():
    with pytest.raises(ValidationError, match="radius"):
        estimate_features(sphere(500, 0.05), radius=1e-4)
    with pytest.raises(ValidationError, match="radius"):
        estimate_features(sphere(500, 0.05), radius=-1.0)


@settings(max_examples=10, deadline=None)
@given(st.floats(-np.pi, np.pi), st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))
def test_features_are_rigid_motion_invariant(angle, x, y, z):
    P = cylinder(6000, 0.04, seed=3)
    a = ObjectModel.from_points(P, radius=0.015)
    Rm = Rotation.from_rotvec(angle * np.array([x, y, z + 1e-3]) /
                              np.linalg.norm([x, y, z + 1e-3]))
    b = ObjectModel.from_points(Rm.apply(P) + [x, y, z], radius=0.015)
    np.testing.assert_allclose(b.curvatures, a.curvatures, rtol=1e-5, atol=1e-5)
    np.testing.assert_allclose(b.normals, Rm.apply(a.normals), atol=1e-6)


def test_object_model_from_npz_file(tmp_path):
    from mantra.geometry.features import object_model_from_file

    P = sphere(5000, 0.05)
    np.savez(tmp_path / "s.npz", points=P)
    om = object_model_from_file(tmp_path / "s.npz", radius=0.015)
    np.testing.assert_allclose(np.median(om.curvatures, 0), [20, 20], rtol=0.1)
