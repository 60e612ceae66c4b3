"""Tests of point-cloud loading and preprocessing."""

from __future__ import annotations

import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.geometry.pointcloud import (
    crop_box,
    fit_plane_ransac,
    load_point_cloud,
    preprocess_cloud,
    remove_plane,
    remove_statistical_outliers,
    save_point_cloud_npz,
    voxel_downsample,
)


def scene(seed=0):
    g = np.random.default_rng(seed)
    table = np.c_[g.uniform(-0.3, 0.3, (4000, 2)), 0.001 * g.standard_normal(4000)]
    v = g.normal(size=(2000, 3))
    ball = np.array([0, 0, 0.1]) + 0.05 * v / np.linalg.norm(v, axis=1, keepdims=True)
    return table, ball


def test_npz_round_trip(tmp_path):
    P = np.random.default_rng(0).normal(size=(50, 3))
    save_point_cloud_npz(tmp_path / "c.npz", P, normals=P / np.linalg.norm(P, axis=1)[:, None])
    Q, N = load_point_cloud(tmp_path / "c.npz")
    np.testing.assert_array_equal(P, Q)
    assert N.shape == (50, 3)
    np.savez(tmp_path / "p.npz", points=P)
    assert load_point_cloud(tmp_path / "p.npz")[1] is None


def test_ply_and_pcd_through_open3d(tmp_path):
    o3d = pytest.importorskip("open3d")
    P = np.random.default_rng(1).normal(size=(30, 3))
    pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(P))
    for ext in ("ply", "pcd"):
        o3d.io.write_point_cloud(str(tmp_path / f"c.{ext}"), pc)
        Q, _ = load_point_cloud(tmp_path / f"c.{ext}")
        np.testing.assert_allclose(Q, P, atol=1e-5)


def test_bad_files_raise(tmp_path):
    with pytest.raises(ValidationError, match="does not exist"):
        load_point_cloud(tmp_path / "missing.npz")
    np.savez(tmp_path / "nokey.npz", xyz=np.zeros((3, 3)))
    with pytest.raises(ValidationError, match="points"):
        load_point_cloud(tmp_path / "nokey.npz")
    np.savez(tmp_path / "nan.npz", points=np.array([[0.0, np.nan, 0.0]]))
    with pytest.raises(ValidationError, match="NaN"):
        load_point_cloud(tmp_path / "nan.npz")
    np.savez(tmp_path / "empty.npz", points=np.zeros((0, 3)))
    with pytest.raises(ValidationError, match="empty"):
        load_point_cloud(tmp_path / "empty.npz")
    (tmp_path / "c.xyz").write_text("1 2 3")
    with pytest.raises(ValidationError, match="unsupported"):
        load_point_cloud(tmp_path / "c.xyz")
    (tmp_path / "junk.npz").write_bytes(b"garbage")
    with pytest.raises(ValidationError, match="cannot read"):
        load_point_cloud(tmp_path / "junk.npz")


def test_crop_box():
    P = np.array([[0, 0, 0], [1, 1, 1], [0.5, 0.2, 0.9]], dtype=float)
    assert list(crop_box(P, [0, 0, 0], [0.6, 0.6, 0.95])) == [0, 2]
    with pytest.raises(ValidationError):
        crop_box(P, [1, 1, 1], [0, 0, 0])


def test_ransac_removes_the_table():
    table, ball = scene()
    P = np.concatenate([table, ball])
    plane, inl = fit_plane_ransac(P, threshold=0.005, rng=0)
    assert abs(abs(plane[2]) - 1) < 1e-3 and abs(plane[3]) < 2e-3
    keep = remove_plane(P, threshold=0.005, rng=0)
    assert np.all(keep >= len(table) - 5)  # (almost) only ball points remain
    assert len(keep) > 0.95 * len(ball)


def test_voxel_downsample_centroids():
    P = np.array([[0.01, 0.01, 0.01], [0.03, 0.03, 0.03], [1.01, 0.0, 0.0]])
    Q, _ = voxel_downsample(P, 0.5)
    assert Q.shape == (2, 3)
    assert any(np.allclose(q, [0.02, 0.02, 0.02]) for q in Q)
    with pytest.raises(ValidationError):
        voxel_downsample(P, 0.0)


def test_statistical_outliers_removed():
    g = np.random.default_rng(2)
    P = np.concatenate([g.normal(0, 0.01, (500, 3)), [[1.0, 1.0, 1.0], [-1.0, 0.5, 2.0]]])
    keep = remove_statistical_outliers(P, k=10, std_ratio=2.0)
    assert 500 not in keep and 501 not in keep and len(keep) > 450


def test_preprocess_chain():
    table, ball = scene(3)
    P = np.concatenate([table, ball, [[5.0, 5.0, 5.0]]])
    Q = preprocess_cloud(P, box=([-1, -1, -0.1], [1, 1, 1]), remove_table=True, voxel=0.005)
    assert np.all(Q[:, 2] > 0.03) and len(Q) > 500  # the ball, down-sampled
    with pytest.raises(ValidationError, match="crop box"):
        preprocess_cloud(P, box=([10, 10, 10], [11, 11, 11]))


@pytest.mark.parametrize("fault", ["missing", "nokey", "junk", "nan"])
def test_every_cloud_reader_raises_the_same_error_for_the_same_fault(tmp_path, fault):
    from mantra.geometry.features import object_model_from_file
    from mantra.grasp.contact_model import as_object_model

    path = tmp_path / f"{fault}.npz"
    if fault == "nokey":
        np.savez(path, xyz=np.zeros((3, 3)))
    elif fault == "junk":
        path.write_bytes(b"garbage")
    elif fault == "nan":
        np.savez(path, points=np.array([[0.0, np.nan, 0.0]]))
    seen = set()
    for read in (load_point_cloud, object_model_from_file, as_object_model):
        with pytest.raises(ValidationError) as info:
            read(path)
        seen.add((type(info.value), str(info.value)))
    assert len(seen) == 1, seen
    if fault != "nan":
        from mantra.errors import CloudFileError, ModelFileError

        (cls, _), = seen
        assert issubclass(cls, CloudFileError) and issubclass(cls, ModelFileError)
