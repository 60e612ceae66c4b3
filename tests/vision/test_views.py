"""The view set Xi (section 6.2.1): 34 views on two hemispheres looking at the centre,
views added at run time, views inside the scene rejected."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mantra.errors import ValidationError
from mantra.interfaces.view_utility import CameraIntrinsics
from mantra.vision.views import ViewSet, hemisphere_positions

C = np.array([0.02, -0.01, 0.03])


def _optical_axes(poses):
    return Rotation.from_quat(poses[:, 3:]).apply([0.0, 0.0, 1.0])


def test_thirty_four_views_on_two_hemispheres_looking_at_the_centre():
    vs = ViewSet.thesis(C)
    assert len(vs) == 34
    r = np.linalg.norm(vs.positions - C, axis=1)
    assert sorted(set(np.round(r, 9))) == [0.45, 0.6]
    assert (np.isclose(r, 0.45).sum(), np.isclose(r, 0.6).sum()) == (17, 17)
    to_c = (C - vs.positions) / r[:, None]
    np.testing.assert_allclose(np.einsum("ij,ij->i", _optical_axes(vs.poses), to_c), 1.0,
                               atol=1e-9)
    assert np.all(vs.positions[:, 2] > C[2])  # upper hemispheres
    # roughly even: no two views on a shell closer than 0.4 of the mean spacing
    for rad in (0.45, 0.6):
        P = vs.positions[np.isclose(r, rad)]
        D = np.linalg.norm(P[:, None] - P[None], axis=-1) + np.eye(len(P)) * 9
        nn = D.min(axis=1)
        assert nn.min() > 0.6 * nn.mean()


def test_views_cover_all_azimuths():
    vs = ViewSet.thesis(C)
    az = np.degrees(np.arctan2(*(vs.positions - C)[:, [1, 0]].T)) % 360
    assert np.histogram(az, bins=4, range=(0, 360))[0].min() >= 6


def test_add_views_at_run_time_and_remaining():
    vs = ViewSet.thesis(C)
    i = vs.add([0.3, 0.3, 0.4])
    assert i == 34 and len(vs) == 35
    ax = _optical_axes(vs.poses[i:i + 1])[0]
    np.testing.assert_allclose(ax, (C - [0.3, 0.3, 0.4]) / np.linalg.norm(C - [0.3, 0.3, 0.4]))
    assert vs.remaining([0, 5, 34]).tolist() == [k for k in range(35) if k not in (0, 5, 34)]
    with pytest.raises(ValidationError, match="shape"):
        vs.add([1.0, 2.0])


def test_views_inside_geometry_are_rejected():
    pytest.importorskip("open3d")
    import trimesh

    box = trimesh.creation.box(extents=[0.2, 0.2, 0.2])
    meshes = [(np.asarray(box.vertices) + [0.4, 0.0, 0.1], np.asarray(box.faces))]
    vs = ViewSet.thesis([0, 0, 0])
    with pytest.raises(ValidationError, match="inside a mesh"):
        vs.add([0.4, 0.0, 0.1], meshes=meshes)
    kept, rejected = vs.filter_free(meshes=meshes)
    inside = np.all(np.abs(vs.positions - [0.4, 0.0, 0.1]) < 0.1, axis=1)
    assert [i for i, _ in rejected] == np.nonzero(inside)[0].tolist()
    assert len(kept) == len(vs) - inside.sum()


def test_views_in_occupied_voxels_are_rejected():
    pytest.importorskip("numba")
    from mantra.vision.occupancy import OccupancyMap

    m = OccupancyMap(0.01).insert_cloud([[0.3, 0.0, 0.3]], [0.0, 0.0, 0.3])
    vs = ViewSet.thesis([0, 0, 0])
    with pytest.raises(ValidationError, match="occupied voxel"):
        vs.add(np.r_[[0.305, 0.005, 0.305], [0, 0, 0, 1.0]], occupancy=m)
    vs.add([0.1, 0.0, 0.3], occupancy=m)  # free voxel: fine


def test_bad_view_sets():
    with pytest.raises(ValidationError):
        ViewSet.thesis(C, radii=(0.45, 0.6), n_views=1)
    with pytest.raises(ValidationError):
        hemisphere_positions(5, -1.0)
    with pytest.raises(ValidationError):
        CameraIntrinsics(width=0)
    assert ViewSet.thesis(C, intrinsics=CameraIntrinsics(fx=600.0)).intrinsics.fx == 600.0
