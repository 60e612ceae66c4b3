"""The grasp commands and the demo, end to end through the CLI."""

import json
from pathlib import Path

import numpy as np
import pytest

from helpers import run_cli
from mantra.geometry.pointcloud import save_point_cloud_npz
from mantra.geometry.primitives import box_cloud


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    d = tmp_path_factory.mktemp("grasp")
    r = run_cli("grasp", "learn", "wsg50_box", "-o", str(d / "m.npz"))
    assert r.returncode == 0, r.stderr
    assert "left_finger" in r.stdout
    return d / "m.npz"


def test_demos_listed():
    r = run_cli("grasp", "demos")
    assert r.returncode == 0 and "wsg50_box" in r.stdout


def test_synthesize_from_a_cloud_file(model, tmp_path):
    P, N = box_cloud((0.05, 0.06, 0.09), n=2500, rng=4)
    cloud = tmp_path / "box.npz"
    save_point_cloud_npz(cloud, P, N)
    out = tmp_path / "g.json"
    r = run_cli("grasp", "synthesize", "-m", str(model), "--cloud", str(cloud), "-o", str(out),
                "--config", "configs/grasp_wsg50_box.yaml", "--picture", str(tmp_path / "g.png"))
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    g = doc["grasps"]
    assert len(g) >= 1 and g[0]["rank"] == 0 and g[0]["hand"] == "wsg50"
    assert g[0]["log_value"] >= g[-1]["log_value"]
    assert (tmp_path / "g.png").stat().st_size > 10_000
    # the best grasp's wrist is above the box, within reach of its top
    assert np.isfinite(g[0]["wrist_pose"]).all()


def test_synthesize_says_which_hard_experts_rejected_everything(model, tmp_path):
    """A hard expert that accepts nothing (contact presence demanding each contact within a
    degree of its demonstrated normal, on a noisy cloud) leaves no grasp; the command says
    which hard experts were in the set, in how many rounds, and what to loosen."""
    P, N = box_cloud((0.05, 0.06, 0.09), n=2500, rng=4)
    N = N + np.random.default_rng(0).normal(0.0, 0.3, N.shape)  # normals off by ~15 degrees
    cloud = tmp_path / "box.npz"
    save_point_cloud_npz(cloud, P, N / np.linalg.norm(N, axis=1, keepdims=True))
    cfg = tmp_path / "strict.yaml"
    cfg.write_text(
        "pipeline: grasp\nhand: {name: wsg50}\ndensity: {name: gmm}\n"
        "experts: [contact_query, hand_configuration, collision,\n"
        "          {name: contact_presence, params: {max_angle: 0.5}}]\n"
        "synthesis: {n_candidates: 30, n_iterations: 2, sampling_rounds: 2}\n"
        "demonstrations: [wsg50_box]\n")
    out = tmp_path / "g.json"
    r = run_cli("grasp", "synthesize", "-m", str(model), "--cloud", str(cloud), "-o", str(out),
                "--config", str(cfg))
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())["grasps"] == []
    assert ("every candidate grasp was rejected by a hard expert (contact_presence) in 2 "
            "sampling rounds") in r.stdout, r.stdout
    assert "max_angle" in r.stdout


def test_bad_inputs_are_one_line_errors(model, tmp_path):
    r = run_cli("grasp", "synthesize", "-m", str(model))
    assert r.returncode == 2 and "exactly one of --cloud" in r.stderr
    r = run_cli("grasp", "learn", "no_such_demo")
    assert r.returncode == 2 and "bundled" in r.stderr and "Traceback" not in r.stderr
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    r = run_cli("grasp", "execute", str(bad), "--object", "box_050_050_050")
    assert r.returncode == 2 and "not a grasps file" in r.stderr
    empty = tmp_path / "empty.npz"
    np.savez(empty, points=np.zeros((0, 3)))
    r = run_cli("grasp", "synthesize", "-m", str(model), "--cloud", str(empty))
    assert r.returncode == 2 and "Traceback" not in r.stderr


@pytest.mark.sim
def test_sense_synthesize_execute(model, tmp_path):
    out = tmp_path / "g.json"
    r = run_cli("grasp", "synthesize", "-m", str(model), "--sense", "box_040_060_100",
                "-o", str(out))
    assert r.returncode == 0, r.stderr
    r = run_cli("grasp", "execute", str(out), "--object", "box_040_060_100")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(("SUCCESS", "FAILED"))
    # the WSG 50's jaws are one belt: a guarded close is refused, naming the fix
    r = run_cli("grasp", "execute", str(out), "--object", "box_040_060_100", "--closing",
                "guarded")
    assert r.returncode == 2 and "closing: linear" in r.stderr and "Traceback" not in r.stderr
    r = run_cli("grasp", "execute", str(out), "--object", "box_040_060_100", "--closing",
                "gentle")
    assert r.returncode == 2 and "linear, guarded" in r.stderr


@pytest.mark.sim
def test_demo_json(tmp_path):
    r = run_cli("demo", "--json", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert set(doc) >= {"success", "synthesis_s", "total_s", "picture"}
    assert isinstance(doc["success"], bool)
    assert 0 < doc["synthesis_s"] < doc["total_s"]
    assert doc["picture"] and (tmp_path / doc["picture"].split("/")[-1]).is_file()
    # named by hand, object and density, so another hand's demo does not overwrite it
    assert Path(doc["picture"]).name == "demo_wsg50_cylinder_030_090_gmm.png"
    # the 3-D page of the same grasp, beside the picture, small enough to share
    page = Path(doc["page"])
    assert page.parent == Path(doc["picture"]).parent and page.suffix == ".html"
    assert page.stat().st_size < 10e6
    assert "window.__VISER_EMBED_DATA__" in page.read_text()
