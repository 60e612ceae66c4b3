"""mantra.object_import: a folder of meshes becomes an object set (issue 24)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("trimesh")
import trimesh  # noqa: E402
from mesh_folders import (  # noqa: E402
    BOX_CM,
    CYLINDER_MM,
    OFFSET_BOX,
    SCAN,
    cup,
    ell,
    make_box_folder,
    make_cup_folder,
    make_mesh_folder,
)

from mantra.errors import ValidationError  # noqa: E402
from mantra.object_import import geometry as geo  # noqa: E402
from mantra.object_import.folder import licence_from_text, object_id, scan_folder  # noqa: E402

# -- units -----------------------------------------------------------------------------------


@pytest.mark.parametrize("longest, unit", [
    (0.08, "m"), (0.35, "m"), (0.9, "m"),     # up to 1 unit: metres
    (3.0, "cm"), (8.0, "cm"),                 # only cm gives 1-40 cm
    (15.0, "cm"), (38.0, "mm"),               # both do: the one nearer 6.3 cm (log scale)
    (55.0, "mm"), (120.0, "mm"), (400.0, "mm"),  # only mm gives 1-40 cm
    (5000.0, "mm"),                           # 5 m in mm: no unit is graspable, mm is nearest
])
def test_detect_units(longest, unit):
    u = geo.detect_units(longest)
    assert u.unit == unit and u.how == "auto", u
    assert u.scale == geo.UNITS[unit]


def test_detection_says_when_another_unit_would_do():
    assert "mm (1.5 cm) would also be graspable" in geo.detect_units(15.0).reason
    assert "no unit makes it 1-40 cm" in geo.detect_units(5000.0).reason
    assert "outside 1-40 cm" in geo.detect_units(0.6).reason
    with pytest.raises(ValidationError):
        geo.detect_units(0.0)


# -- geometry --------------------------------------------------------------------------------


def test_concavity_tells_a_convex_mesh_from_an_l():
    box = trimesh.creation.box(extents=[0.08, 0.03, 0.03])
    assert geo.concavity(box) < 1e-6
    cyl = trimesh.creation.cylinder(radius=0.02, height=0.1, sections=48)
    assert geo.concavity(cyl) < 1e-3
    # the hull fills the L's notch: 2.5 cm from the middle of its slanted face to the L
    assert 0.02 < geo.concavity(ell(0.08, 0.03)) < 0.03
    # a thin L (3 mm thick) is just as non-convex
    assert 0.02 < geo.concavity(ell(0.08, 0.003)) < 0.04


def test_union_volume_counts_an_overlap_once():
    a = trimesh.creation.box(extents=[0.08, 0.03, 0.03])
    b = a.copy()
    b.apply_translation([0.04, 0, 0])  # overlaps a by half
    v, c = geo.union_volume([a, b])
    assert v == pytest.approx(1.5 * a.volume, rel=0.01)
    np.testing.assert_allclose(c, [0.02, 0, 0], atol=1e-3)
    v1, _ = geo.union_volume([a])
    assert v1 == pytest.approx(a.volume, rel=1e-9)


def test_surface_gap_measures_an_offset_collision_mesh():
    vis = trimesh.creation.box(extents=[0.04, 0.06, 0.10])
    col = vis.copy()
    col.apply_translation([0, 0, 0.002])
    p95, top = geo.surface_gap(vis, [col])
    assert top == pytest.approx(0.002, abs=1e-6)
    assert geo.surface_gap(vis, [vis])[1] < 1e-9


def test_filled_fraction_finds_a_cup_filled_to_its_rim():
    c = cup()
    solid = trimesh.creation.box(extents=[0.06, 0.06, 0.08])
    solid.apply_translation([0, 0, 0.04])
    # the inside walls and bottom: 4 x 5 x 7.5 + 5 x 5 of 5 x 6 x 8 + 36 + 36 - 25 + ... cm^2
    assert 0.35 < geo.filled_fraction(c, [solid], 0.003) < 0.5
    assert geo.filled_fraction(c, [solid], 0.03) == 0.0  # no point is 3 cm inside
    walls = [trimesh.creation.box(extents=e) for e in
             ([0.06, 0.06, 0.005], [0.005, 0.06, 0.08], [0.06, 0.005, 0.08])]
    walls[0].apply_translation([0, 0, 0.0025])
    walls[1].apply_translation([0.0275, 0, 0.04])
    walls[2].apply_translation([0, 0.0275, 0.04])
    other = [w.copy() for w in walls[1:]]
    other[0].apply_translation([-0.055, 0, 0])
    other[1].apply_translation([0, -0.055, 0])
    assert geo.filled_fraction(c, walls + other, 0.003) == 0.0  # the cup's own slabs


def test_decompositions_split_an_l_into_convex_parts():
    L = ell(0.08, 0.03)
    for method in ("coacd", "vhacd"):
        pytest.importorskip(method if method == "coacd" else "vhacdx")
        parts = geo.decompose(L, method, 0.05, 8)
        assert 2 <= len(parts) <= 8, method
        assert all(p.is_convex for p in parts)
        v, _ = geo.union_volume(parts)
        assert v == pytest.approx(L.volume, rel=0.05), method


def test_unreadable_meshes_are_named(tmp_path):
    bad = tmp_path / "broken.obj"
    bad.write_text("this is not an obj\nv 1 2\nf 1 2 3\n")
    cloud = tmp_path / "cloud.ply"
    trimesh.PointCloud(np.random.default_rng(0).random((50, 3))).export(cloud)
    for p in (bad, cloud):
        with pytest.raises(ValidationError, match=p.name) as err:
            geo.load_mesh(p)
        assert "remove it from the folder" in str(err.value)


# -- the folder ------------------------------------------------------------------------------


def test_scan_groups_the_files_of_each_object(tmp_path):
    d = make_mesh_folder(tmp_path / "meshes")
    srcs, notes = scan_folder(d)
    by = {s.id: s for s in srcs}
    assert sorted(by) == ["box_cm", "can", "cylinder_mm", "ell", "ell_mm", "offset_box",
                          "scan_open", "tee"]
    assert [p.name for p in by["offset_box"].collision] == ["offset_box_collision.obj"]
    assert by["tee"].description.name == "tee.urdf" and by["tee"].visual.name == "tee.obj"
    assert by["tee"].sidecar == {"licence": "CC-BY-4.0", "author": "a test", "mass": 0.2}
    # the MJCF's visual mesh belongs to it, not to an object of its own
    assert by["can"].description_kind == "mjcf" and by["can"].visual is None
    assert all(s.licence == "MIT" for s in srcs) and notes == []


def test_scan_names_objects_after_their_folder_and_skips_hidden_files(tmp_path):
    for name in ("002_master_chef_can", "003_cracker_box"):
        sub = tmp_path / name / "google_16k"
        sub.mkdir(parents=True)
        trimesh.creation.box(extents=[0.05, 0.05, 0.1]).export(sub / "textured.obj")
    (tmp_path / ".cache").mkdir()
    trimesh.creation.box(extents=[0.05, 0.05, 0.1]).export(tmp_path / ".cache" / "x.obj")
    srcs, _ = scan_folder(tmp_path)
    assert [s.id for s in srcs] == ["002_master_chef_can", "003_cracker_box"]
    # two objects of the same stem in one first-level folder: their folders tell them apart
    for name in ("a", "b"):
        (tmp_path / "more" / name).mkdir(parents=True)
        trimesh.creation.box(extents=[0.05, 0.05, 0.1]).export(tmp_path / "more" / name / "m.obj")
    assert [s.id for s in scan_folder(tmp_path)[0]] == ["002_master_chef_can",
                                                          "003_cracker_box", "a", "b"]


def test_scan_errors(tmp_path):
    with pytest.raises(ValidationError, match="does not exist"):
        scan_folder(tmp_path / "nope")
    (tmp_path / "a.txt").write_text("x")
    with pytest.raises(ValidationError, match="is a file, not a folder"):
        scan_folder(tmp_path / "a.txt")
    with pytest.raises(ValidationError, match="holds no mesh"):
        scan_folder(tmp_path)
    (tmp_path / "b.stl").write_bytes(b"")
    (tmp_path / "b.yaml").write_text("mass: -1\n")
    with pytest.raises(ValidationError, match="'mass' must be > 0"):
        scan_folder(tmp_path)


def test_ids_and_licences():
    assert object_id("My Mug (v2).OBJ") == "my_mug_v2_obj"
    assert licence_from_text("Creative Commons Attribution 4.0 International") == "CC-BY-4.0"
    assert licence_from_text("Permission is hereby granted, free of charge, to any") == "MIT"
    assert licence_from_text("zlib License\n\nThis software is provided as-is") == "Zlib"
    assert licence_from_text("\n  Our own terms, see below\n") == "Our own terms, see below"


def test_mjcf_geoms(tmp_path):
    from mantra.object_import.descriptions import read_mjcf

    p = tmp_path / "o.xml"
    p.write_text('<mujoco><compiler angle="radian"/><worldbody><body pos="0 0 0.1">'
                 '<geom type="box" size="0.01 0.02 0.03" euler="0 0 1.5707963"/>'
                 '<geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01"/>'
                 '<geom type="sphere" size="0.02" contype="0" conaffinity="0"/>'
                 "</body></worldbody></mujoco>")
    vis, col = read_mjcf(p)
    assert len(vis) == 1 and len(col) == 2
    np.testing.assert_allclose(col[0].extents, [0.04, 0.02, 0.06], atol=1e-6)  # turned 90 deg
    np.testing.assert_allclose(col[1].bounds, [[-0.01, -0.01, 0.09], [0.11, 0.01, 0.11]],
                               atol=1e-3)
    p.write_text("<mujoco><worldbody><body><body/></body></worldbody></mujoco>")
    with pytest.raises(ValidationError, match="several bodies"):
        read_mjcf(p)


# -- a whole folder, settled in PyBullet -----------------------------------------------------


@pytest.fixture(scope="module")
def imported(tmp_path_factory):
    pytest.importorskip("pybullet")
    from mantra.object_import import import_folder

    d = make_mesh_folder(tmp_path_factory.mktemp("meshes"))
    out = tmp_path_factory.mktemp("set") / "set.yaml"
    events = []
    res = import_folder(d, out, on_event=lambda k, i, n, p: events.append((k, i, n)))
    return res, {o.id: o for o in res.objects}, events, d


@pytest.mark.sim
def test_every_object_is_imported_with_progress(imported):
    res, objs, events, _ = imported
    assert res.skipped == [] and len(objs) == 8
    kinds = [k for k, _, _ in events]
    assert [k for k in kinds if k != "note"] == ["start", "done"] * 8
    assert kinds.count("note") == 1  # the L's decomposition, announced as it starts
    doc = yaml.safe_load(res.manifest.read_text())
    assert doc["version"] == 1 and len(doc["objects"]) == 8
    assert (res.objects_folder / ".mantra-object-set").is_file()
    # no staging folder is left behind
    assert sorted(p.name for p in res.manifest.parent.iterdir()) == ["set.yaml", "set_objects"]


@pytest.mark.sim
def test_scale_detection(imported):
    _, objs, _, _ = imported
    assert objs["box_cm"].units.unit == "cm" and objs["box_cm"].units.how == "auto"
    assert objs["cylinder_mm"].units.unit == "mm"
    assert objs["ell"].units.unit == "m" and objs["ell_mm"].units.unit == "mm"
    assert sorted(objs["box_cm"].entry["extents"]) == pytest.approx(
        sorted(x / 100 for x in BOX_CM), abs=1e-4)
    r, h = CYLINDER_MM
    assert sorted(objs["cylinder_mm"].entry["extents"]) == pytest.approx(
        [2 * r / 1000, 2 * r / 1000, h / 1000], abs=2e-4)
    assert "auto: longest side 120 units > 1: mm" in \
        objs["cylinder_mm"].entry["provenance"]["units_from"]


@pytest.mark.sim
def test_the_object_frame_is_its_most_frequent_rest_pose(imported):
    """Like the built-in primitives: upright, origin at the centre of the bounding box as it
    lies, so ``pose`` is a height and ``extents`` its size on the table (x the long side)."""
    from mantra.geometry.se3 import transform_points
    from mantra.kinematics.urdf_geometry import link_meshes, read_urdf_geometry
    from mantra.objects import load_manifest

    res, objs, _, folder = imported
    for s in load_manifest(res.manifest):
        np.testing.assert_allclose(s.pose[:2] + s.pose[3:6], 0, atol=1e-6)
        g = read_urdf_geometry(s.path)
        V = link_meshes(g, collision=True)[g.root][0]
        W = transform_points(np.asarray(s.pose), V)
        np.testing.assert_allclose(W.max(0) - W.min(0), s.extents, atol=2e-4)
        assert -1e-4 < W[:, 2].min() < 0.002  # on the table (PyBullet's margin: ~1 mm)
        assert s.extents[0] >= s.extents[1] - 1e-6
    # provenance.frame maps the object frame back onto the source mesh (in metres)
    box = objs["box_cm"].entry
    spec = {s.id: s for s in load_manifest(res.manifest)}["box_cm"]
    g = read_urdf_geometry(spec.path)
    V = link_meshes(g)[g.root][0]
    src = trimesh.load(folder / "box_cm.stl")
    back = transform_points(np.asarray(box["provenance"]["frame"]), V)
    np.testing.assert_allclose(np.sort(back, axis=0)[[0, -1]],
                               np.sort(0.01 * src.vertices, axis=0)[[0, -1]], atol=1e-5)


@pytest.mark.sim
def test_mass_from_volume_and_density(imported):
    _, objs, _, _ = imported
    box = objs["box_cm"]
    assert box.volume_from == "watertight mesh"
    assert box.mass == pytest.approx(500 * math.prod(BOX_CM) * 1e-6, rel=1e-6)
    r, h = CYLINDER_MM
    assert objs["cylinder_mm"].mass == pytest.approx(500 * math.pi * r**2 * h * 1e-9, rel=0.01)
    assert objs["tee"].mass == 0.2  # the sidecar's
    assert objs["tee"].entry["licence"] == "CC-BY-4.0" and objs["box_cm"].entry["licence"] == "MIT"


@pytest.mark.sim
def test_box_has_three_rest_heights(imported):
    _, objs, _, _ = imported
    box = objs["box_cm"]
    heights = sorted(r.com_height for r in box.rest.rest_poses)
    # half of each side (PyBullet rests meshes ~1 mm high: its collision margin)
    assert heights == pytest.approx([x / 200 for x in sorted(BOX_CM)], abs=0.0015)
    freq = [rp["frequency"] for rp in box.entry["rest_poses"]]
    assert sum(freq) == pytest.approx(1.0, abs=1e-3) and freq == sorted(freq, reverse=True)
    # the most likely pose is flat on the largest face
    assert box.entry["pose"] == box.entry["rest_poses"][0]["pose"]
    assert box.entry["pose"][2] == pytest.approx(0.015, abs=0.0015)


@pytest.mark.sim
def test_long_cylinder_rests_on_its_side_and_stands(imported):
    _, objs, _, _ = imported
    r, h = (x / 1000 for x in CYLINDER_MM)
    rests = objs["cylinder_mm"].rest.rest_poses
    assert len(rests) == 2
    side, up = rests
    assert side.com_height == pytest.approx(r, abs=0.0015) and side.frequency > 0.7
    assert up.com_height == pytest.approx(h / 2, abs=0.0015)


@pytest.mark.sim
def test_open_scan_takes_its_volume_from_the_hull_with_a_warning(imported):
    _, objs, _, _ = imported
    scan = objs["scan_open"]
    assert scan.entry["provenance"]["watertight"] is False
    assert scan.collision == "hull" and scan.n_parts == 1
    assert scan.volume_from.startswith("collision parts")
    r, h = SCAN
    assert scan.volume == pytest.approx(math.pi * r**2 * h, rel=0.02)
    assert any("open mesh (not watertight)" in w for w in scan.warnings)


@pytest.mark.sim
def test_nonconvex_mesh_is_decomposed(imported):
    _, objs, _, _ = imported
    L = objs["ell"]
    assert L.collision in ("coacd", "vhacd") and L.n_parts >= 2
    assert L.entry["shape"] == "nonconvex"
    assert L.gap_mm[1] < 3.0  # the parts follow the L, they do not bridge its corner
    assert L.volume == pytest.approx(ell(0.08, 0.03).volume, rel=1e-6)


@pytest.mark.sim
def test_given_collision_meshes_are_used(imported):
    _, objs, _, _ = imported
    off = objs["offset_box"]
    assert off.collision == "provided" and off.n_parts == 1
    assert off.gap_mm[1] == pytest.approx(2.0, abs=0.01)
    assert not off.warnings  # a few mm apart is what collision meshes are for
    # it rests on the collision box, 2 mm above the visual one: standing upright the
    # object frame is 2 mm lower than the visual box would put it
    up = [r for r in off.rest.rest_poses if abs(r.com_height - OFFSET_BOX[2] / 2) < 0.004]
    assert {round(r.com_height - OFFSET_BOX[2] / 2, 3) for r in up} <= {-0.002, -0.001,
                                                                         0.002, 0.003}
    two = objs["ell_mm"]
    assert two.collision == "provided" and two.n_parts == 2  # one per o group
    tee = objs["tee"]
    assert tee.collision == "urdf" and tee.n_parts == 2
    can = objs["can"]
    assert can.collision == "mjcf" and can.n_parts == 1 and can.units.unit == "m"


@pytest.mark.sim
def test_a_collision_mesh_that_fills_a_cup_is_reported_and_can_be_replaced(tmp_path):
    pytest.importorskip("pybullet")
    pytest.importorskip("coacd")
    from mantra.object_import import ImportOptions, import_folder
    from mantra.object_import.descriptions import read_urdf
    from mantra.objects import load_manifest

    d = make_cup_folder(tmp_path / "in")
    res = import_folder(d, tmp_path / "given.yaml", ImportOptions(max_drops=4))
    given = res.objects[0]
    assert given.collision == "provided" and given.n_parts == 1
    (w,) = [w for w in given.warnings if "inside the given collision geometry" in w]
    assert "--replace-collision" in w and "cavity" in w
    res = import_folder(d, tmp_path / "made.yaml",
                        ImportOptions(max_drops=4, replace_collision=True))
    made = res.objects[0]
    assert made.collision == "coacd" and made.n_parts >= 5
    assert not [w for w in made.warnings if "inside the given collision" in w]
    assert any("replaced by one made from the visual mesh" in n for n in made.notes)
    spec = load_manifest(tmp_path / "made.yaml")[0]
    vis, col = read_urdf(Path(spec.path))
    assert geo.filled_fraction(geo.merge(vis), col, 0.003) < 0.05  # the cup stays open


@pytest.mark.sim
@pytest.mark.parametrize("backend", ["pybullet", "sapien", "mujoco"])
def test_imported_compounds_load_and_stay_in_their_rest_poses(imported, backend):
    pytest.importorskip(backend)
    import mantra
    from mantra.objects import load_manifest

    res = imported[0]
    specs = {s.id: s for s in load_manifest(res.manifest)}
    b = mantra.registry.get("backend", backend)()
    try:
        for oid in ("box_cm", "ell", "ell_mm", "tee", "offset_box"):
            s = specs[oid]
            assert len(s.rest_poses) >= 2
            for rp in s.rest_poses[:3]:
                b.reset()
                body = b.load_object(s.model_copy(update={"pose": rp.pose}))
                b.step(int(round(1.0 / b.timestep)))
                p = b.get_object_pose(body)
                # SAPIEN has no collision margin: it settles ~1 mm lower than PyBullet
                assert np.linalg.norm(p[:3] - np.asarray(rp.pose[:3])) < 0.003, (oid, rp)
        if backend == "pybullet":
            import pybullet as pb

            b.reset()
            body = b.load_object(specs["ell"])
            shapes = pb.getCollisionShapeData(body, -1, physicsClientId=b.client)
            assert len(shapes) == imported[1]["ell"].n_parts  # a compound of convex parts
    finally:
        b.close()


@pytest.mark.sim
def test_provenance_names_the_source_files(imported):
    import hashlib

    _, objs, _, folder = imported
    prov = objs["offset_box"].entry["provenance"]
    assert prov["file"] == "offset_box.obj"
    assert prov["sha256"] == hashlib.sha256((folder / "offset_box.obj").read_bytes()).hexdigest()
    assert list(prov["other_files"]) == ["offset_box_collision.obj"]
    assert prov["licence_from"] == "LICENSE"
    assert objs["tee"].entry["provenance"]["author"] == "a test"


@pytest.mark.sim
def test_the_input_folder_is_only_read(tmp_path):
    pytest.importorskip("pybullet")
    from mantra.object_import import ImportOptions, import_folder

    d = make_mesh_folder(tmp_path / "in")
    before = {p: p.stat().st_mtime_ns for p in d.rglob("*")}
    import_folder(d, tmp_path / "out" / "s.yaml", ImportOptions(max_drops=4))
    assert {p: p.stat().st_mtime_ns for p in d.rglob("*")} == before


@pytest.mark.sim
def test_an_object_that_keeps_rolling_is_left_out_and_reported(tmp_path, monkeypatch):
    pytest.importorskip("pybullet")
    from mantra.object_import import ImportOptions, import_folder, importer

    real = importer.find_rest_poses

    def ball_never_settles(urdf, *a, **kw):  # every drop of the ball still moving
        return real(urdf, *a, **{**kw, "drift_tol": -1.0} if "ball" in urdf else kw)

    monkeypatch.setattr(importer, "find_rest_poses", ball_never_settles)
    d = make_box_folder(tmp_path / "in")
    trimesh.creation.icosphere(radius=0.03).export(d / "ball.obj")
    events = []
    res = import_folder(d, tmp_path / "s.yaml", ImportOptions(max_drops=4),
                        on_event=lambda k, i, n, p: events.append((k, p)))
    assert [o.id for o in res.objects] == ["box"]
    ((oid, why),) = res.skipped
    assert oid == "ball" and "keeps rolling" in why
    assert ("skipped", events[1][1]) == events[1] and events[1][1][1] == why
    assert not (res.objects_folder / "ball").exists()
    with pytest.raises(ValidationError, match="no object of .* could be imported"):
        (d / "box.stl").unlink()
        import_folder(d, tmp_path / "t.yaml", ImportOptions(max_drops=4))
    assert not (tmp_path / "t.yaml").exists() and not (tmp_path / "t_objects").exists()


@pytest.mark.sim
def test_when_the_most_frequent_pose_moves_the_next_one_gives_the_frame(tmp_path, monkeypatch):
    pytest.importorskip("pybullet")
    from mantra.object_import import ImportOptions, import_folder, importer

    real, calls = importer.stays, []

    def first_moves_once(urdf, mass, friction, poses, **kw):
        ok = real(urdf, mass, friction, poses, **kw)
        calls.append(len(poses))
        return [False, *ok[1:]] if len(calls) == 1 else ok

    monkeypatch.setattr(importer, "stays", first_moves_once)
    res = import_folder(make_box_folder(tmp_path / "in"), tmp_path / "s.yaml",
                        ImportOptions(max_drops=6))
    (box,) = res.objects
    assert calls == [2, 1]  # lying and standing; then standing alone, in its own frame
    assert len(box.entry["rest_poses"]) == 1 and box.rest.rest_poses[0].com_height > 0.035
    assert box.entry["pose"][3:] == [0.0, 0.0, 0.0, 1.0]
    assert box.entry["extents"][2] == pytest.approx(0.08, abs=1e-4)  # standing up
    assert any("moved when checked" in n for n in box.notes)
    assert box.rest.rolling == pytest.approx(1 - box.entry["rest_poses"][0]["frequency"],
                                             abs=1e-3)
