"""The test-object set: manifest validity, loading, stable rest poses."""

from collections import Counter

import numpy as np
import pytest
import yaml

from mantra.errors import ConfigError, ValidationError
from mantra.objects import MANIFEST_VERSION, get_object, load_manifest, objects_dir


def test_manifest_is_versioned_and_has_60_varied_objects():
    raw = yaml.safe_load((objects_dir() / "manifest.yaml").read_text())
    assert raw["version"] == MANIFEST_VERSION == 1
    specs = load_manifest()
    assert len(specs) >= 60
    assert len({s.id for s in specs}) == len(specs)
    shapes = Counter(s.shape for s in specs)
    for shape in ("box", "cylinder", "sphere", "nonconvex"):
        assert shapes[shape] >= 3, shapes
    sources = Counter(s.source for s in specs)
    assert sources["primitive"] >= 10 and sources["pybullet_data"] >= 10


def test_objects_fit_a_parallel_gripper():
    for s in load_manifest():
        e = np.asarray(s.extents)
        assert 0.019 <= min(e[0], e[1]) <= 0.081, (s.id, e)  # 2-8 cm across, some way
        assert e.max() <= 0.141, (s.id, e)
        assert 0.0 < s.mass <= 0.5 and s.friction > 0
        # resting on the table (top z = 0), not floating or sunk
        assert 0.0 < s.pose[2] < 0.1, (s.id, s.pose)


def test_get_object():
    s = get_object("mug")
    assert s.kind == "urdf" and s.path.endswith("mug.urdf")
    with pytest.raises(ValidationError, match="unknown object"):
        get_object("no_such_object")


def test_bad_manifests(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_text("version: 2\nobjects: []\n")
    with pytest.raises(ConfigError, match="version"):
        load_manifest(p)
    p.write_text("version: 1\nobjects:\n- {id: a, path: x.urdf, mass: -1}\n- {id: a, path: y.urdf}\n")
    with pytest.raises(ConfigError) as err:
        load_manifest(p)
    assert "duplicate id 'a'" in str(err.value) and "mass" in str(err.value)


@pytest.mark.sim
def test_all_objects_load_in_pybullet():
    pytest.importorskip("pybullet")
    from mantra.plugins.backends.pybullet_backend import PybulletBackend

    b = PybulletBackend()
    for s in load_manifest():
        b.reset()
        oid = b.load_object(s)
        np.testing.assert_allclose(b.get_object_pose(oid), s.pose, atol=1e-6)
        assert len(b.scene_meshes()) == 2
    b.close()


@pytest.mark.sim
@pytest.mark.parametrize("backend", ["pybullet", "sapien", "mujoco"])
@pytest.mark.parametrize("object_id", ["box_070_040_030", "cylinder_020_120", "sphere_025",
                                       "mug", "duck", "random_007"])
def test_rest_poses_are_stable(backend, object_id):
    import mantra

    pytest.importorskip(backend)
    b = mantra.registry.get("backend", backend)()
    b.reset()
    s = get_object(object_id)
    oid = b.load_object(s)
    b.step(int(round(1.0 / b.timestep)))  # 1 s
    p = b.get_object_pose(oid)
    assert np.linalg.norm(p[:3] - np.asarray(s.pose[:3])) < 0.003, (object_id, p, s.pose)
    b.close()


@pytest.mark.sim
def test_the_mug_is_as_open_in_the_physics_as_the_cameras_see_it():
    """The built-in mug's collision geometry is a decomposition of its visual mesh:
    pybullet_data's own mug_col.obj fills the cup, so the cameras (which render the visual
    mesh) saw an open cup the physics had closed (scripts/generate_object_manifest.py)."""
    pb = pytest.importorskip("pybullet")
    from pathlib import Path

    from mantra.object_import import geometry as geo
    from mantra.object_import.descriptions import read_urdf
    from mantra.objects import resolve_path
    from mantra.plugins.backends.pybullet_backend import PybulletBackend

    s = get_object("mug")
    vis, col = read_urdf(Path(s.path))
    _, solid = read_urdf(resolve_path("pybullet_data:objects/mug.urdf"))
    visual = geo.merge(vis)
    assert geo.filled_fraction(visual, solid, 0.003) > 0.3  # the inside of the cup
    assert geo.filled_fraction(visual, col, 0.003) < 0.1
    assert geo.surface_gap(visual, col)[1] < 0.005
    b = PybulletBackend()
    try:
        for spec, bottom in ((s, True), (s.model_copy(update={
                "path": str(resolve_path("pybullet_data:objects/mug.urdf"))}), False)):
            b.reset()
            b.load_object(spec)
            x, y = spec.pose[0], spec.pose[1]  # the cup's axis (the mesh's z axis)
            hit = pb.rayTest([x, y, 0.3], [x, y, -0.01], physicsClientId=b.client)[0]
            inside = 0.0086 * spec.scale + spec.pose[2]  # the visual mesh's inside bottom
            if bottom:
                assert hit[3][2] == pytest.approx(inside, abs=0.003)
            else:  # pybullet_data's: a lid at the rim
                assert hit[3][2] > 0.09
    finally:
        b.close()


@pytest.mark.sim
@pytest.mark.slow
def test_generated_manifest_reproduces_the_shipped_one(tmp_path):
    pytest.importorskip("pybullet")
    from helpers import load_script

    generate_manifest = load_script("generate_object_manifest").generate_manifest
    out = generate_manifest(tmp_path / "manifest.yaml")
    fresh = yaml.safe_load(out.read_text())
    shipped = yaml.safe_load((objects_dir() / "manifest.yaml").read_text())
    assert fresh == shipped
