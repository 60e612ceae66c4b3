"""The third-party path: a separately packaged plugin is discovered and usable."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import run_cli, run_python

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "mantra-example-plugin"


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    target = tmp_path_factory.mktemp("site")
    r = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "--no-build-isolation",
         "--no-index", "-q", "--target", str(target), str(EXAMPLE)],
        capture_output=True, text=True, timeout=300,
    )
    assert r.returncode == 0, r.stderr
    return str(target)


def test_discovered_and_listed(installed):
    r = run_cli("plugins", "--json", extra_path=[installed])
    assert r.returncode == 0, r.stderr
    rows = json.loads(r.stdout)["components"]
    (row,) = [x for x in rows if x["name"] == "min_height"]
    assert row["kind"] == "expert"
    assert row["distribution"] == "mantra-example-plugin" and row["version"] == "0.2.0"
    # and it is absent without the package
    r = run_cli("plugins", "--json")
    assert "min_height" not in r.stdout


def test_usable_in_a_config_and_from_python(installed):
    code = """
import numpy as np, mantra
from mantra.interfaces.expert import GraspBatch, ExpertContext
doc = {"pipeline": "grasp", "hand": {"name": "h"},
       "experts": [{"name": "min_height", "params": {"min_z": 0.05}}]}
try:
    mantra.load_pipeline(doc)
except mantra.ConfigError as e:
    bad = [p for p in e.problems if p.startswith("experts")]
    assert not bad, bad
ex = mantra.registry.create("expert", "min_height", {"min_z": 0.05})
w = np.array([[0, 0, 0.2, 0, 0, 0, 1], [0, 0, 0.0, 0, 0, 0, 1]], float)
v = ex.log_value(GraspBatch(w, np.zeros((2, 1))), ExpertContext())
print(v.tolist())
"""
    r = run_python(code, [installed])
    assert r.returncode == 0, r.stderr
    hi, lo = json.loads(r.stdout)
    assert hi > -1e-6 and lo < -5


def test_hand_and_demonstration_listed(installed):
    r = run_cli("plugins", "--json", extra_path=[installed])
    rows = json.loads(r.stdout)["components"]
    (row,) = [x for x in rows if x["name"] == "panda_like"]
    assert row["kind"] == "hand" and row["distribution"] == "mantra-example-plugin"
    r = run_cli("grasp", "demos", extra_path=[installed])
    assert r.returncode == 0, r.stderr
    (line,) = [ln for ln in r.stdout.splitlines() if ln.startswith("panda_like_box")]
    assert "hand panda_like" in line and "plugin:" in line
    # the URDF and meshes were installed as package data, next to the module
    site = Path(installed) / "mantra_example_plugin"
    assert (site / "urdf" / "panda_like.urdf").is_file()
    assert (site / "urdf" / "meshes" / "hand.stl").is_file()
    assert (site / "demos" / "panda_like_box_cloud.npz").is_file()


@pytest.mark.sim
@pytest.mark.slow
def test_third_party_hand_records_learns_synthesises_and_lifts(installed, tmp_path):
    """The documented path (docs/writing-a-hand.md), one command per step, on a copy of the
    example package built outside the tree."""
    import shutil

    src = tmp_path / "pkg"
    shutil.copytree(EXAMPLE, src, ignore=shutil.ignore_patterns("build", "*.egg-info"))
    site = tmp_path / "site"
    r = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "--no-build-isolation",
         "--no-index", "-q", "--target", str(site), str(src)],
        capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    path = [str(site)]

    r = run_cli("hand", "check", "panda_like", extra_path=path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "ok      lifts_box (simulation)" in r.stdout

    demo = tmp_path / "demo.yaml"
    r = run_cli("grasp", "record", "--hand", "panda_like", "--object", "box_040_060_100",
                "-o", str(demo), extra_path=path)
    assert r.returncode == 0, r.stderr
    assert "simulation check: lifted" in r.stdout
    assert demo.is_file() and (tmp_path / "demo_cloud.npz").is_file()

    model = tmp_path / "m.npz"
    r = run_cli("grasp", "learn", str(demo), "-o", str(model), extra_path=path)
    assert r.returncode == 0, r.stderr

    grasps = tmp_path / "g.json"
    r = run_cli("grasp", "synthesize", "-m", str(model), "--sense", "cylinder_030_090",
                "-o", str(grasps), extra_path=path)
    assert r.returncode == 0, r.stderr
    doc = json.loads(grasps.read_text())
    assert doc["grasps"] and all(g["hand"] == "panda_like" for g in doc["grasps"])
    # the sensed scene's table is in the collision expert by default: no wrist below it
    assert all(g["wrist_pose"][2] > 0.0 for g in doc["grasps"])

    r = run_cli("grasp", "execute", str(grasps), "--object", "cylinder_030_090",
                extra_path=path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("SUCCESS"), r.stdout


@pytest.mark.sim
@pytest.mark.slow
def test_demo_runs_with_the_plugins_hand_and_demonstration(installed, tmp_path):
    r = run_cli("demo", "--hand", "panda_like", "--json", "--out", str(tmp_path),
                extra_path=[installed])
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["object"] == "cylinder_030_090" and doc["success"], doc
    r = run_cli("demo", "--hand", "panda_like", "--demo", "wsg50_box", extra_path=[installed])
    assert r.returncode == 2 and "is of hand 'wsg50'" in r.stderr


@pytest.mark.slow
def test_the_packages_own_conformance_tests_pass(installed):
    r = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:xdist", "-p", "no:cacheprovider", "-q",
         "-m", "not sim", "--rootdir", str(EXAMPLE), str(EXAMPLE / "tests")],
        capture_output=True, text=True, timeout=300,
        env={**os.environ, "PYTHONPATH": installed})
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    assert " passed" in r.stdout
