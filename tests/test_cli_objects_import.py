"""``mantra objects import``: a folder of meshes to an object set, on the command line:
bad input, progress, replacing a set, and an imported object grasped end to end."""

from __future__ import annotations

import json

import pytest
import yaml

pytest.importorskip("trimesh")
pytest.importorskip("pybullet")
import trimesh  # noqa: E402
from mesh_folders import make_box_folder  # noqa: E402

from helpers import run_cli  # noqa: E402


def _fails(r, *needles):
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr, r.stderr
    for n in needles:
        assert n in r.stderr, (n, r.stderr)


def test_bad_folders(tmp_path):
    out = tmp_path / "out" / "set.yaml"
    _fails(run_cli("objects", "import", str(tmp_path / "nope"), "-o", str(out)),
           "does not exist", "folder of meshes")
    (tmp_path / "a.stl").write_text("x")
    _fails(run_cli("objects", "import", str(tmp_path / "a.stl"), "-o", str(out)),
           "is a file, not a folder")
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "notes.txt").write_text("no meshes here")
    _fails(run_cli("objects", "import", str(empty), "-o", str(out)), "holds no mesh")
    assert not (tmp_path / "out").exists()  # the folder -o made is gone again


def test_an_unreadable_mesh_stops_the_import_and_writes_nothing(tmp_path):
    d = make_box_folder(tmp_path / "in")
    (d / "zz_broken.obj").write_text("not a mesh\nv 1 2\nf 1 2 3\n")
    out = tmp_path / "set.yaml"
    r = run_cli("objects", "import", str(d), "-o", str(out), "--drops", "4")
    _fails(r, "zz_broken", "zz_broken.obj", "cannot be read", "--skip-bad")
    assert "[1/2] box" in r.stdout  # the first object was done before the bad one
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in"]  # no staging folder left
    # --skip-bad leaves it out and says so
    r = run_cli("objects", "import", str(d), "-o", str(out), "--drops", "4", "--skip-bad")
    assert r.returncode == 0, r.stderr
    assert "SKIPPED" in r.stdout and "1 left out: zz_broken" in r.stdout
    assert [o["id"] for o in yaml.safe_load(out.read_text())["objects"]] == ["box"]


def test_an_existing_set_is_replaced_only_with_force(tmp_path):
    d = make_box_folder(tmp_path / "in")
    out = tmp_path / "sets" / "mine.yaml"
    r = run_cli("objects", "import", str(d), "-o", str(out), "--drops", "4")
    assert r.returncode == 0, r.stderr
    before = out.read_text()
    urdf = next((tmp_path / "sets" / "mine_objects").rglob("*.urdf"))
    r = run_cli("objects", "import", str(d), "-o", str(out), "--drops", "4", "--units", "mm")
    _fails(r, "already exist", "--force")
    assert out.read_text() == before and urdf.is_file()
    # a failed --force import leaves the old set as it was
    (d / "broken.obj").write_text("nope\n")
    _fails(run_cli("objects", "import", str(d), "-o", str(out), "--force", "--drops", "4"),
           "broken.obj")
    assert out.read_text() == before and urdf.is_file()
    (d / "broken.obj").unlink()
    r = run_cli("objects", "import", str(d), "-o", str(out), "--force", "--drops", "4",
                "--units", "m", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["objects"][0]["provenance"]["units"] == "m"
    assert "units m (option" in r.stderr  # progress goes to stderr with --json
    assert yaml.safe_load(out.read_text())["objects"][0]["extents"] != \
        yaml.safe_load(before)["objects"][0]["extents"]
    assert sorted(p.name for p in (tmp_path / "sets").iterdir()) == ["mine.yaml",
                                                                      "mine_objects"]


def test_outputs_that_would_touch_what_is_not_ours(tmp_path):
    d = make_box_folder(tmp_path / "in")
    _fails(run_cli("objects", "import", str(d), "-o", str(d / "set.yaml")),
           "inside the input folder")
    foreign = tmp_path / "set_objects"
    foreign.mkdir()
    (foreign / "keep.txt").write_text("mine")
    _fails(run_cli("objects", "import", str(d), "-o", str(tmp_path / "set.yaml"), "--force"),
           "was not written by 'mantra objects import'")
    assert (foreign / "keep.txt").read_text() == "mine"
    _fails(run_cli("objects", "import", str(d), "-o", str(tmp_path / "set.txt")), ".yaml")


@pytest.mark.sim
def test_units_are_detected_per_object_and_reported(tmp_path):
    d = tmp_path / "in"
    make_box_folder(d / "a", "cm")
    make_box_folder(d / "b", "mm")
    trimesh.creation.box(extents=[0.04, 0.04, 0.04]).export(d / "cube_m.obj")
    out = tmp_path / "set.yaml"
    r = run_cli("objects", "import", str(d), "-o", str(out), "--drops", "6")
    assert r.returncode == 0, r.stderr
    assert "[1/3] a (box.stl)" in r.stdout
    assert "units cm (auto: longest side 8 units > 1: cm (8.0 cm))" in r.stdout
    assert "units mm (auto: longest side 80 units > 1: mm (8.0 cm))" in r.stdout
    assert "units m (auto: longest side 0.04 units <= 1: metres (4.0 cm))" in r.stdout
    assert "rest poses: 2 (" in r.stdout  # the 5 x 5 x 8 box: lying and standing
    assert "wrote" in r.stdout and "WARNING: no licence found" in r.stdout
    r = run_cli("objects", "list", "--set", str(out))
    assert r.returncode == 0, r.stderr
    rows = {ln.split()[0]: ln for ln in r.stdout.splitlines()[1:-1]}
    assert set(rows) == {"a", "b", "cube_m"} and "80 x 50 x 50" in rows["a"]


@pytest.mark.sim
@pytest.mark.slow
def test_an_imported_object_is_recorded_synthesised_and_executed(tmp_path):
    """The commands that take an object all take --objects: record a demonstration on
    the imported box (checked by a lift in PyBullet), learn it, sense the object, synthesise
    and execute the best grasp."""
    d = make_box_folder(tmp_path / "in", "mm")
    objs = tmp_path / "set.yaml"
    r = run_cli("objects", "import", str(d), "-o", str(objs))
    assert r.returncode == 0, r.stderr
    demo = tmp_path / "demo.yaml"
    r = run_cli("grasp", "record", "--hand", "wsg50", "--object", "box", "--objects",
                str(objs), "-o", str(demo))
    assert r.returncode == 0, r.stderr
    r = run_cli("grasp", "learn", str(demo), "-o", str(tmp_path / "m.npz"))
    assert r.returncode == 0, r.stderr
    grasps = tmp_path / "g.json"
    r = run_cli("grasp", "synthesize", "-m", str(tmp_path / "m.npz"), "--sense", "box",
                "--objects", str(objs), "-o", str(grasps))
    assert r.returncode == 0, r.stderr
    assert json.loads(grasps.read_text())["objects"] == str(objs)
    r = run_cli("grasp", "execute", str(grasps), "--object", "box", "--objects", str(objs))
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("SUCCESS"), r.stdout
    # the built-in set does not have it
    r = run_cli("grasp", "execute", str(grasps), "--object", "box")
    assert r.returncode == 2 and "unknown object 'box'" in r.stderr
