"""File-kind detection of ``mantra view``, the grasps loader and the CLI's bad inputs."""

import json
import socket
import sqlite3

import numpy as np
import pytest

from helpers import run_cli
from mantra.errors import ValidationError
from mantra.grasp import Grasp, bundled_demo, load_grasps, save_grasps
from mantra.grasp.demonstration import DEMO_DIR
from mantra.viz.files import detect_kind, hand_for

CLOUD = DEMO_DIR / "wsg50_box_cloud.npz"


def _grasp(hand="wsg50", value=1.5):
    return Grasp(np.array([0, 0, 0.2, 1.0, 0, 0, 0]), np.array([0.02, 0.02]), value,
                 {"contact_query": 1.0, "collision": -np.inf},
                 np.array([[0, 0, 0.3, 1.0, 0, 0, 0], [0, 0, 0.2, 1.0, 0, 0, 0],
                           [0, 0, 0.3, 1.0, 0, 0, 0]]), np.array([0.0, 0.0]), hand)


def test_load_grasps_reads_what_save_grasps_writes(tmp_path):
    p = save_grasps(tmp_path / "g.json", [_grasp(), _grasp(value=-np.inf)],
                    {"cloud": "c.npz", "seed": 3})
    grasps, meta = load_grasps(p)
    assert meta["seed"] == 3 and meta["cloud"] == "c.npz" and meta["schema_version"] == 1
    assert len(grasps) == 2 and grasps[1].log_value == -np.inf
    assert grasps[0].expert_log_values["collision"] == -np.inf
    np.testing.assert_array_equal(grasps[0].trajectory, _grasp().trajectory)
    (tmp_path / "bad.json").write_text('{"grasps": [{"hand": "wsg50"}]}')
    with pytest.raises(ValidationError, match="not a grasps file"):
        load_grasps(tmp_path / "bad.json")


def test_detects_every_kind(tmp_path, wsg_model_file):
    assert detect_kind(CLOUD) == "cloud"
    assert detect_kind(wsg_model_file) == "grasp_model"
    assert detect_kind(save_grasps(tmp_path / "g.json", [_grasp()])) == "grasps"
    assert detect_kind(bundled_demo("wsg50_box")) == "demonstration"
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert detect_kind(tmp_path / "m.obj") == "mesh"
    db = sqlite3.connect(tmp_path / "s.sqlite")
    db.execute("CREATE TABLE trials (key TEXT)")
    db.commit()
    db.close()
    assert detect_kind(tmp_path / "s.sqlite") == "store"


@pytest.mark.parametrize("name, content, match", [
    ("notes.txt", b"hello", "unknown extension '.txt'"),
    ("empty.npz", None, "without 'points'"),
    ("other.json", b'{"a": 1}', "neither grasps nor a demonstration"),
    ("broken.json", b"{", "unparsable"),
    ("other.sqlite", None, "without a 'trials' table"),
    ("garbage.npz", b"not a zip", "not a readable .npz"),
])
def test_unknown_kinds_are_clear_errors(tmp_path, name, content, match):
    p = tmp_path / name
    if name == "empty.npz":
        np.savez(p, other=np.zeros(3))
    elif name == "other.sqlite":
        db = sqlite3.connect(p)
        db.execute("CREATE TABLE x (a)")
        db.commit()
        db.close()
    else:
        p.write_bytes(content)
    with pytest.raises(ValidationError, match=match) as e:
        detect_kind(p)
    assert "the viewer shows" in str(e.value)  # and says what it can show


def test_missing_hand_is_named():
    with pytest.raises(ValidationError, match="hand 'nohand', which is not installed.*wsg50"):
        hand_for("nohand", "grasps file g.json")


@pytest.fixture(scope="module")
def wsg_model_file(tmp_path_factory):
    from mantra.grasp import learn

    return learn(bundled_demo("wsg50_box")).save(tmp_path_factory.mktemp("m") / "model.npz")


def test_cli_view_exports_a_page_and_rejects_bad_input(tmp_path, wsg_model_file):
    g = save_grasps(tmp_path / "g.json", [_grasp(), _grasp(value=0.5)], {"cloud": str(CLOUD)})
    page = tmp_path / "scene.html"
    r = run_cli("view", str(g), str(wsg_model_file), "--export", str(page), "--collision")
    assert r.returncode == 0, r.stderr
    assert "g.json: grasps" in r.stdout and "grasp_model" in r.stdout
    assert page.is_file() and page.stat().st_size < 10e6
    # bad inputs: one line, exit 2, no traceback
    (tmp_path / "x.txt").write_text("x")
    doc = json.loads(g.read_text())
    for gr in doc["grasps"]:
        gr["hand"] = "nohand"
    (tmp_path / "nohand.json").write_text(json.dumps(doc))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        cases = [(["view", str(tmp_path / "x.txt")], "unknown extension"),
                 (["view", str(tmp_path / "nohand.json")], "not installed"),
                 (["view", str(g), "--port", str(port)], "already in use"),
                 (["view", str(g), "--trial", "a/b/c/0"], "campaign store")]
        for args, msg in cases:
            r = run_cli(*args)
            assert r.returncode == 2, (args, r.stdout, r.stderr)
            assert msg in r.stderr and "Traceback" not in r.stderr, r.stderr
            assert len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_cli_view_serves_until_interrupted(tmp_path):
    import os
    import re
    import signal
    import subprocess
    import sys
    import time
    import urllib.request

    # Ctrl-C as in a terminal: a test run started in the background by a non-interactive
    # shell (or under nohup) has SIGINT ignored, and children inherit that; on a hang,
    # SIGUSR1 makes the child print every thread's stack (faulthandler)
    code = ("import faulthandler, signal, sys; "
            "signal.signal(signal.SIGINT, signal.default_int_handler); "
            "faulthandler.register(signal.SIGUSR1, all_threads=True); "
            "from mantra.cli.main import main; sys.argv[0]='mantra'; main()")
    p = subprocess.Popen([sys.executable, "-c", code, "view", str(CLOUD), "--port", "0"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env={**os.environ, "PYTHONUNBUFFERED": "1"})
    try:
        url = None
        for _ in range(20):
            line = p.stdout.readline()
            m = re.search(r"viewer: (http://\S+)", line)
            if m:
                url = m.group(1)
                break
        assert url, p.stderr.read() if p.poll() is not None else "no URL printed"
        page = urllib.request.urlopen(url, timeout=20).read().decode()
        assert "<div id=\"root\">" in page  # viser's client
    finally:
        p.send_signal(signal.SIGINT)
        # communicate, not wait: it drains both pipes, so a child with a lot to say on
        # stderr cannot block on a full pipe
        try:
            _, err = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            with open(f"/proc/{p.pid}/status") as fh:
                status = fh.read()
            sig = [ln for ln in status.splitlines() if ln.startswith(("SigBlk", "SigIgn",
                                                                       "SigCgt", "Threads"))]
            p.send_signal(signal.SIGUSR1)
            time.sleep(2)
            p.kill()
            out, err = p.communicate()
            raise AssertionError(f"mantra view did not stop within 60 s of SIGINT; {sig}; "
                                 f"stdout: {out!r}; stderr: {err[-6000:]!r}") from None
    assert p.returncode == 0, err


def test_files_of_one_kind_side_by_side(tmp_path, wsg_model_file):
    from mantra.viz import Scene
    from mantra.viz.files import show_file

    g = save_grasps(tmp_path / "g.json", [_grasp()], {"cloud": str(CLOUD)})
    scene = Scene(port=0)
    try:
        for f in (g, g, CLOUD, wsg_model_file, wsg_model_file):
            show_file(scene, f)
        assert {"object", "object_2", "grasps", "grasps_2", "contact_likelihood",
                "m2_contact_likelihood", "demonstration", "m2_demonstration"} \
            <= set(scene.layers)
    finally:
        scene.close()
