"""Surface samples of collision geometry: on the surface, unit outward normals."""

import os

import numpy as np
import pytest

import mantra
from mantra.kinematics import Geometry
from mantra.kinematics.link_surface import points_inside_geometry, sample_geometry_surface
from mantra.kinematics.urdf import origin_matrix

ORIGIN = origin_matrix(np.array([0.1, -0.2, 0.3]), np.array([0.3, -0.5, 1.0]))


def _local(geom, p, d):
    R, t = geom.origin[:3, :3], geom.origin[:3, 3]
    return (p - t) @ R, d @ R


@pytest.mark.parametrize("geom", [
    Geometry("box", ORIGIN, size=(0.1, 0.2, 0.3)),
    Geometry("sphere", ORIGIN, radius=0.05),
    Geometry("cylinder", ORIGIN, radius=0.02, length=0.1),
    Geometry("capsule", ORIGIN, radius=0.02, length=0.1),
])
def test_primitive_samples_on_surface_with_outward_normals(geom):
    p, d = sample_geometry_surface(geom, 500, np.random.default_rng(0))
    assert p.shape == d.shape == (500, 3)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0)
    lp, ld = _local(geom, p, d)
    # a small step along the normal leaves the solid, a small step against it enters it
    assert not points_inside_geometry(geom, p + 1e-4 * d).any()
    assert points_inside_geometry(geom, p - 1e-4 * d).all()
    if geom.kind == "box":
        h = np.asarray(geom.size) / 2
        assert np.allclose(np.max(np.abs(lp) / h, axis=1), 1.0)
    elif geom.kind == "sphere":
        np.testing.assert_allclose(np.linalg.norm(lp, axis=1), geom.radius)


def test_mesh_samples_through_trimesh():
    import pybullet_data

    geom = Geometry("mesh", np.eye(4), filename=os.path.join(pybullet_data.getDataPath(), "cube.obj"),
                    scale=(0.5, 0.5, 0.5))
    p, d = sample_geometry_surface(geom, 200, np.random.default_rng(1))
    assert np.allclose(np.max(np.abs(p), axis=1), 0.25, atol=1e-9)  # unit cube scaled by 0.5
    assert np.all(np.sum(p * d, axis=1) > 0)  # outward


def test_link_union_has_no_buried_points():
    hand = mantra.registry.get("hand", "dlr_hit2")()
    geoms = hand.collision_geometry("index_distal")
    assert [g.kind for g in geoms] == ["cylinder", "sphere"]
    p, d = hand.sample_link_surface("index_distal", 400, 0)
    for g in geoms:
        assert not points_inside_geometry(g, p).any()
