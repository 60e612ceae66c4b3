"""The layer API of the 3-D viewer (no browser: the scene as the viser server holds it)."""

import base64
import socket

import numpy as np
import pytest

import mantra
from mantra.errors import BackendError, ValidationError
from mantra.geometry import se3

pytest.importorskip("viser")

from mantra.viz import Scene, scalar_colors  # noqa: E402
from mantra.viz.layers import decimate  # noqa: E402


@pytest.fixture
def scene():
    s = Scene(port=0)
    yield s
    s.close()


def _node(scene, name):
    return scene.server.scene._handle_from_node_name[name]


def test_layers_are_named_toggleable_groups(scene):
    lay = scene.layer("object")
    assert scene.layer("object") is lay  # one layer per name
    rng = np.random.default_rng(0)
    P = rng.normal(size=(500, 3)) * 0.02
    lay.points("cloud", P, values=P[:, 2])
    lay.normals("normals", P, np.tile([0.0, 0, 1], (500, 1)), length=0.01)
    sub = lay.group("k2", visible=False)
    sub.points("cloud", P)
    assert {"/object", "/object/cloud", "/object/normals", "/object/k2", "/object/k2/cloud"} \
        <= set(scene.server.scene._handle_from_node_name)
    assert not _node(scene, "/object/k2").visible
    # the GUI checkbox and the scene node stay in step
    scene.set_visible("object", False)
    assert not lay.visible and scene._checkboxes["object"].value is False
    seg = _node(scene, "/object/normals")
    np.testing.assert_allclose(seg.points[:, 1] - seg.points[:, 0],
                               np.tile([0, 0, 0.01], (500, 1)), atol=1e-6)
    lo, hi = scene.bounds
    assert np.all(lo <= P.min(axis=0)) and np.all(hi >= P.max(axis=0))
    with pytest.raises(ValidationError, match="names"):
        scene.layer("bad name/with slash")


def test_scalar_colours_and_display_decimation():
    c = scalar_colors([0.0, 0.5, 1.0, np.nan], lo=0.0, hi=1.0)
    assert c.dtype == np.uint8 and c.shape == (4, 3)
    np.testing.assert_array_equal(c[3], [128, 128, 128])  # non-finite: grey
    assert c[0, 2] > c[0, 1] and c[2, 0] > 200 and c[2, 2] < 80  # viridis: purple -> yellow
    idx = decimate(10_000, 100)
    assert len(idx) == 100 and idx[0] == 0 and idx[-1] == 9999
    assert len(decimate(50, 100)) == 50


def test_points_are_decimated_for_display_only(scene):
    P = np.random.default_rng(1).normal(size=(5000, 3))
    h = scene.layer("big").points("cloud", P, max_points=1000)
    assert h.points.shape == (1000, 3)
    assert P.shape == (5000, 3)


def test_hand_layer_poses_every_link_by_forward_kinematics(scene):
    hand = mantra.registry.create("hand", "wsg50", {})
    W = np.array([0.1, 0.0, 0.3, 1.0, 0.0, 0.0, 0.0])
    q = hand.grasp_configuration()
    g = scene.layer("hand").hand("grasp", hand, W, q)
    fk = hand.forward_kinematics(q[None])[0]
    names = list(hand.link_names)
    assert g.nodes, "no link meshes"
    for link, h in g.nodes.items():
        want = se3.compose(W, fk[names.index(link)])
        np.testing.assert_allclose(h.position, want[:3], atol=1e-9)
        wxyz = np.asarray(h.wxyz)
        xyzw = np.array([wxyz[1], wxyz[2], wxyz[3], wxyz[0]])
        assert se3.quat_angle(xyzw, want[3:]) < 1e-6
    # the fingers moved with the joints: closed vs open differ
    g2 = scene.layer("hand").hand("open", hand, W, hand.pregrasp_configuration())
    moved = [k for k in g.nodes if not np.allclose(g.nodes[k].position, g2.nodes[k].position)]
    assert moved


def test_voxels_cameras_polylines_tubes(scene):
    lay = scene.layer("map")
    centers = np.array([[0.0, 0, 0], [0.01, 0, 0], [0, 0.01, 0]])
    v = lay.voxels("occupied", centers, 0.01, colors=np.array([[255, 0, 0]] * 3))
    assert v.batched_positions.shape == (3, 3)
    poses = np.array([[0.5, 0, 0.3, 0, 0, 0, 1], [0, 0.5, 0.3, 0, 0, 0, 1],
                      [-0.5, 0, 0.3, 0, 0, 0, 1]], float)
    cams = lay.cameras("views", poses)
    assert [k for k in cams.nodes if k.startswith("view_") and "label" not in k] == \
        ["view_01", "view_02", "view_03"]
    assert cams.nodes["view_02_label"].text == "2"  # numbered in order
    lay.polyline("path", np.array([[0, 0, 0], [0.1, 0, 0], [0.1, 0.1, 0]]))
    assert _node(scene, "/map/path").points.shape == (2, 2, 3)
    t = lay.tube("tube", np.array([[0, 0, 0], [0.1, 0, 0], [0.2, 0.05, 0]]), [0.01, 0.02, 0.03],
                 sections=8)
    r = np.linalg.norm(t.vertices.reshape(3, 8, 3) - [[[0, 0, 0]], [[0.1, 0, 0]],
                                                       [[0.2, 0.05, 0]]], axis=2)
    np.testing.assert_allclose(r, np.repeat([[0.01], [0.02], [0.03]], 8, axis=1), rtol=1e-5)
    with pytest.raises(ValidationError):
        lay.polyline("short", np.zeros((1, 3)))
    with pytest.raises(ValidationError):
        lay.voxels("none", np.zeros((0, 3)), 0.01)


def test_export_embeds_the_scene_and_client(scene, tmp_path):
    scene.layer("object").points("cloud", np.random.default_rng(0).normal(size=(100, 3)))
    scene.fit_camera()
    page = scene.export_html(tmp_path / "scene.html")
    text = page.read_text()
    assert "window.__VISER_EMBED_DATA__=" in text and "data-p=" in text
    data = text.split('window.__VISER_EMBED_DATA__="', 1)[1].split('"', 1)[0]
    assert len(base64.b64decode(data)) > 100
    shared = scene.export_html(tmp_path / "shared.html", tmp_path / "client.js")
    st = shared.read_text()
    assert '<script src="client.js"></script>' in st and "data-p=" not in st
    js = (tmp_path / "client.js").read_text()
    assert "document.currentScript.dataset" not in js and js.startswith("(async()=>")
    assert len(st) < len(text) - 500_000  # the client is not repeated in the page
    with pytest.raises(BackendError, match="folder"):
        scene.export_html(tmp_path / "a" / "p.html", tmp_path / "client.js")


def test_a_taken_port_is_an_error_not_another_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        port = s.getsockname()[1]
        with pytest.raises(BackendError, match=f"127.0.0.1:{port}.*--port"):
            Scene(port=port)


def test_layers_of_the_next_capabilities(scene):
    from mantra.viz import scenes

    occ = scenes.add_occupancy(scene, np.zeros((4, 3)) + np.arange(4)[:, None] * 0.01,
                               np.ones((2, 3)) * 0.05, voxel_size=0.01)
    assert occ.children["occupied"].nodes["cells"].batched_positions.shape == (4, 3)
    assert occ.children["unknown"].nodes["cells"].batched_positions.shape == (2, 3)
    poses = np.array([[0.3, 0, 0.2, 0, 0, 0, 1], [0, 0.3, 0.2, 0, 0, 0, 1]], float)
    views = scenes.add_views(scene, poses, candidates=np.tile(poses, (3, 1)))
    chosen = views.children["chosen"].children["cameras"]
    assert chosen.nodes["view_01_label"].text == "1" and "view_02" in chosen.nodes
    assert not views.children["candidates"].visible
    push = scenes.add_push(scene, np.array([[0, 0], [0.05, 0.01], [0.1, 0.03]]),
                           np.array([0.001, 0.004, 0.01]), z=0.02, target=[0.12, 0.03])
    tube = push.nodes["uncertainty"]
    ring = tube.vertices.reshape(3, 12, 3)
    np.testing.assert_allclose(np.linalg.norm(ring[2] - [0.1, 0.03, 0.02], axis=1), 0.02,
                               rtol=1e-5)  # 2 sigma
    with pytest.raises(ValidationError):
        scenes.add_push(scene, np.zeros((3, 4)), np.zeros(3))


def test_show_returns_the_served_scene(tmp_path):
    import mantra.viz

    P = np.random.default_rng(0).normal(size=(2000, 3)) * 0.02
    scene = mantra.viz.show(cloud=P, port=0)
    try:
        assert scene.url.startswith("http://127.0.0.1:") and scene.server.get_port() > 0
        assert "object" in scene.layers
        page = scene.export_html(tmp_path / "p.html")
        assert page.stat().st_size > 500_000
    finally:
        scene.close()


def _recording(data: bytes) -> dict:
    """Decode viser's recording format (infra.StateSerializer.serialize)."""
    import msgspec
    import zstandard

    inner_size = int.from_bytes(data[:8], "little")
    inner = zstandard.ZstdDecompressor().decompress(data[8:], max_output_size=inner_size)
    n = int.from_bytes(inner[:8], "little")
    return msgspec.msgpack.decode(inner[8:8 + n])


def test_an_exported_ranking_plays_one_grasp_after_another(scene):
    from mantra.viz.export import serialized_scene

    lay = scene.layer("grasps")
    groups = [lay.group(f"rank_{r:02d}", visible=r == 0) for r in range(3)]
    for r, g in enumerate(groups):
        g.points("p", np.full((1, 3), float(r)))

        def only(r=r):
            for k, gg in enumerate(groups):
                gg.visible = k == r

        scene.add_step(f"#{r}", only)
    step = 1.5  # timeline units per step, written into the recording (nothing is timed)
    rec = _recording(serialized_scene(scene.server, scene.timeline, step))
    length = rec["durationSeconds"]  # the page's declared playback length
    assert length == pytest.approx(len(groups) * step)
    shown = {}
    for t, msg in rec["messages"]:
        if msg["type"] == "SetSceneNodeVisibilityMessage" and msg["visible"]:
            shown.setdefault(msg["name"], t)
    # rank 1 appears after the first step, rank 2 after the second
    assert shown["/grasps/rank_01"] == pytest.approx(1.5)
    assert shown["/grasps/rank_02"] == pytest.approx(3.0)
    assert groups[0].visible and not groups[2].visible  # the live scene is back at step 0
    static = _recording(serialized_scene(scene.server))
    static_length = static["durationSeconds"]  # a page without a timeline does not play
    assert static_length == 0.0


def test_the_outcome_label_gives_slip_for_held_objects_only():
    from mantra.viz.scenes import outcome_lines

    held = outcome_lines({"success": True, "lift_height_achieved": 0.198, "slip": 0.004,
                          "n_contacts_end": 5})
    assert held == ["SUCCESS", "lift 198.0 mm", "slip 4.0 mm in the hand",
                    "5 contacts at the end"]
    # a grasp that left the object on the table: the hand rose 200 mm away from it
    left = outcome_lines({"success": False, "reason": "never held", "lift_height_achieved": 0.0,
                          "slip": 0.2, "n_contacts_end": 0})
    assert left[0] == "FAILED: never held"
    assert "slip not measured: the object was not held" in left
    assert not any("200.0 mm" in x for x in left)
