"""Depth camera: rendering, eq. 5.26 noise statistics, stitching, errors."""

import numpy as np
import pytest

pytest.importorskip("open3d")

import mantra  # noqa: E402
from mantra.errors import ValidationError  # noqa: E402
from mantra.testing import parametrize_with_checks  # noqa: E402

DepthCamera = mantra.registry.get("sensor", "depth_camera")
from mantra.vision.camera import look_at, thesis_views  # noqa: E402


def plane(z=0.0, half=3.0):
    V = np.array([[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]])
    return (V, np.array([[0, 1, 2], [0, 2, 3]]))


def box(half=0.025, center=(0, 0, 0.025)):
    import trimesh

    m = trimesh.creation.box(extents=[2 * half] * 3)
    return (np.asarray(m.vertices) + center, np.asarray(m.faces))


@parametrize_with_checks([DepthCamera])
def test_conformance(component, check):
    check(component)


def test_depth_of_plane_at_known_distance():
    cam = DepthCamera(width=64, height=48, fx=50, fy=50, noise=False, remove_table=False)
    z = cam.render_depth([plane()], look_at([0.1, 0.2, 0.8], [0.1, 0.2, 0.0], up=[1, 0, 0]))
    assert z.shape == (48, 64)
    np.testing.assert_allclose(z, 0.8, atol=1e-5)  # depth z (not range) is constant
    pts = cam.back_project(z, look_at([0.1, 0.2, 0.8], [0.1, 0.2, 0.0], up=[1, 0, 0]))
    assert pts.shape == (48 * 64, 3)
    np.testing.assert_allclose(pts[:, 2], 0.0, atol=1e-5)


def test_tilted_view_back_projects_onto_the_plane():
    cam = DepthCamera(width=80, height=60, fx=60, fy=60, noise=False, remove_table=False)
    pose = look_at([0.5, -0.3, 0.4], [0, 0, 0])
    pts = cam.back_project(cam.render_depth([plane(0.05)], pose), pose)
    assert len(pts) > 0.5 * 80 * 60
    np.testing.assert_allclose(pts[:, 2], 0.05, atol=1e-5)


def test_depth_noise_matches_sigma_d():
    cam = DepthCamera(width=200, height=150, sigma_p=0.0, sigma_d=0.001)
    z = np.full((150, 200), 0.7)
    dz = cam.add_noise(z, rng=0) - z
    assert abs(dz.mean()) < 5e-5
    assert dz.std() == pytest.approx(0.001, rel=0.03)


def test_lateral_noise_matches_sigma_p():
    # a depth ramp of slope a per pixel turns a lateral shift of s px into a*s of depth
    cam = DepthCamera(width=200, height=150, sigma_p=1.0, sigma_d=0.0, depth_discontinuity=1.0)
    a = 1e-3
    u = np.arange(200)[None, :] * np.ones((150, 1))
    z = 0.5 + a * u
    dz = (cam.add_noise(z, rng=1) - z)[:, 5:-5] / a  # away from the clipped borders
    assert abs(dz.mean()) < 0.02
    assert dz.std() == pytest.approx(1.0, rel=0.03)
    zv = 0.5 + a * np.arange(150)[:, None] * np.ones((1, 200))  # and along v
    dv = (cam.add_noise(zv, rng=2) - zv)[5:-5, :] / a
    assert dv.std() == pytest.approx(1.0, rel=0.03)


def test_noise_is_seeded():
    cam = DepthCamera(width=32, height=24)
    z = np.full((24, 24 + 8), 0.6)
    np.testing.assert_array_equal(cam.add_noise(z, rng=3), cam.add_noise(z, rng=3))
    assert not np.array_equal(cam.add_noise(z, rng=3), cam.add_noise(z, rng=4))


def test_no_flying_pixels_at_depth_edges():
    cam = DepthCamera(width=40, height=30, sigma_d=0.0)
    z = np.full((30, 40), 1.0)
    z[:, 20:] = 0.5  # a step edge
    out = cam.add_noise(z, rng=0)
    mid = (out > 0.51) & (out < 0.99)
    assert not mid.any(), "lateral shift interpolated across a depth discontinuity"


def test_stitched_box_has_points_on_all_four_sides():
    cam = DepthCamera()  # 640 x 480, f = 525 px: the thesis protocol's camera
    scene = [plane(0.0, half=0.5), box()]
    views = thesis_views([0, 0, 0.025], distance=0.4, height=0.3)
    assert views.shape == (4, 7)
    pc = cam.observe(scene, rng=0, poses=views)
    P = pc.points
    assert P.shape[1] == 3 and len(P) == len(pc.view_index)
    assert P[:, 2].min() >= 0.005  # table removed
    # only the box is left (a few table points lifted by the lateral noise may remain)
    assert np.mean(np.all(np.abs(P[:, :2]) < 0.03, axis=1)) > 0.99
    for axis in (0, 1):
        for sign in (-1, 1):
            side = np.abs(P[:, axis] - sign * 0.025) < 0.003
            assert side.sum() > 20, f"no points on the {'+' if sign > 0 else '-'}{'xy'[axis]} side"
    assert set(np.unique(pc.view_index)) == {0, 1, 2, 3}


def test_camera_inside_an_object_is_an_error():
    cam = DepthCamera(width=16, height=12)
    with pytest.raises(ValidationError, match="inside an object"):
        cam.render_depth([plane(0.0), box()], look_at([0, 0, 0.025], [1, 0, 0.025]))


def test_bad_inputs():
    cam = DepthCamera(width=16, height=12)
    with pytest.raises(ValidationError):
        cam.render_depth("not a scene")
    with pytest.raises(ValidationError):
        cam.back_project(np.zeros((3, 3)))
    with pytest.raises(mantra.ConfigError):
        DepthCamera(sigma_d=-1)


@pytest.mark.sim
def test_backend_scene_and_pybullet_renderer_agree():
    pytest.importorskip("pybullet")
    from mantra.objects import get_object

    b = mantra.registry.get("backend", "pybullet")()
    b.reset()
    b.load_object(get_object("box_050_050_050"))
    pose = thesis_views([0, 0, 0.025])[0]
    z_ray = DepthCamera(width=160, height=120, fx=130, fy=130, noise=False).render_depth(b, pose)
    z_pb = DepthCamera(width=160, height=120, fx=130, fy=130, noise=False,
                       renderer="pybullet").render_depth(b, pose)
    both = np.isfinite(z_ray) & np.isfinite(z_pb)
    assert both.sum() > 1000
    assert (np.isfinite(z_ray) == np.isfinite(z_pb)).mean() > 0.98
    assert np.median(np.abs(z_ray - z_pb)[both]) < 0.003


@pytest.mark.sim
def test_every_backend_renders_the_same_scene():
    pytest.importorskip("pybullet")
    pytest.importorskip("sapien")
    pytest.importorskip("mujoco")
    from mantra.objects import get_object

    pose = thesis_views([0, 0, 0.04])[1]
    cam = DepthCamera(width=160, height=120, fx=130, fy=130, noise=False)
    depths = []
    for name in ("pybullet", "sapien", "mujoco"):
        b = mantra.registry.get("backend", name)()
        b.reset()
        b.load_object(get_object("mug"))
        depths.append(cam.render_depth(b, pose))
    a = depths[0]
    for c in depths[1:]:
        np.testing.assert_array_equal(np.isfinite(a), np.isfinite(c))
        np.testing.assert_allclose(a[np.isfinite(a)], c[np.isfinite(c)], atol=1e-5)
