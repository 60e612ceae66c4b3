"""Exported pages in a real browser: headless Chromium (Debian package) over DevTools.

The pages are opened from ``file://`` with networking off, so they must carry everything
they need. Screenshots go to ``test-artifacts/`` (kept by CI, ignored by git).
"""

import io
import time

import numpy as np
import pytest
from chromium import SCENE_TREE_JS, Browser, chromium_available

from helpers import ROOT

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not chromium_available(), reason="needs /usr/bin/chromium "
                       "(scripts/bootstrap.sh installs it)"),
]
ARTIFACTS = ROOT / "test-artifacts"
LOADED = "!!document.querySelector('[aria-label=\"Show scene tree\"]')"
#: JavaScript: drop viser's toasts ("software WebGL") so they do not count as content
NO_TOASTS = ("document.querySelectorAll('[class*=\"Notification\"]')"
             ".forEach((e) => e.remove()); true")


@pytest.fixture(scope="module")
def browser():
    with Browser(width=1300, height=850) as b:
        yield b


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def _canvas_content(a: np.ndarray) -> tuple[float, float]:
    """Fraction of pixels that differ from the background (the most common colour) and
    the grey-level standard deviation of a screenshot ``(h, w, 3)``."""
    flat = a.reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    bg = colours[np.argmax(counts)]
    differs = np.abs(flat - bg).sum(axis=1) > 30
    return float(differs.mean()), float(flat.mean(axis=1).std())


def _open_scene(browser, page, shot, settle=True):
    """Open an exported page, wait until its scene is drawn and settled (the client fades
    the scene in: two screenshots in a row agree), save the screenshot; returns (fraction
    of non-background pixels, grey-level std) and the scene-tree node names."""
    browser.resize(960, 640)  # SwiftShader draws (and screenshots) a small page faster
    browser.offline(True)
    browser.requests.clear()
    browser.open(page.as_uri())
    browser.wait_for(LOADED, timeout=90)
    shot.parent.mkdir(parents=True, exist_ok=True)
    prev = None
    # a loaded machine draws the fade-in slowly: two alike screenshots can still be half
    # faded, so settled also means drawn with contrast (what the tests then assert)
    for _ in range(120 if settle else 1):
        browser.evaluate(NO_TOASTS)
        browser.screenshot(shot)
        a = _pixels(shot.read_bytes())
        frac, std = _canvas_content(a)
        if prev is not None and np.abs(a - prev).mean() < 0.2 and frac > 0.01 and std > 10.0:
            break
        prev = a
        time.sleep(0.5)
    frac, std = _canvas_content(a)
    names = browser.evaluate(SCENE_TREE_JS)
    browser.screenshot(shot.with_name(shot.stem + "_scene_tree.png"))
    browser.offline(False)
    # everything came from the page itself (and the shared client next to it)
    remote = [u for u in browser.requests if not u.startswith(("file:", "data:", "blob:"))]
    assert not remote, f"the page reached for the network: {remote}"
    return frac, std, set(names)


def _demo_scene():
    """The bundled WSG 50 box demonstration: the object model of its cloud and the hand at
    the demonstrated grasp (the content of the demo's page, without physics)."""
    import mantra
    from mantra.grasp import as_object_model, bundled_demo, load_demonstration
    from mantra.viz import Scene, scenes

    hand = mantra.registry.create("hand", "wsg50", {})
    demo = load_demonstration(bundled_demo("wsg50_box"), hand=hand)
    scene = Scene(port=0, title="browser test")
    scenes.add_object(scene, as_object_model(demo.points, normals=demo.normals), "object")
    scene.layer("hand").hand("grasp", hand, demo.grasp_wrist_pose, demo.grasp_joints)
    scene.fit_camera()
    return scene, hand


@pytest.mark.slow
def test_exported_scene_renders_offline_with_hand_and_object(browser, tmp_path):
    scene, hand = _demo_scene()
    try:
        page = scene.export_html(tmp_path / "demo_scene.html")
    finally:
        scene.close()
    assert page.stat().st_size < 10e6
    frac, std, names = _open_scene(browser, page, ARTIFACTS / "viewer_demo_scene.png")
    assert frac > 0.01 and std > 10.0, f"blank canvas ({frac:.4f} non-background, std {std})"
    assert "Embedded data loaded" in " ".join(browser.console)
    # the scene the page deserialised holds the object cloud and every hand link mesh
    assert {"/object", "/object/k1/points", "/hand/grasp"} <= names, sorted(names)
    links = {n.rsplit("/", 1)[1] for n in names if n.startswith("/hand/grasp/")}
    assert {"left_finger", "right_finger"} <= links <= set(hand.link_names)


@pytest.mark.slow
def test_page_with_a_shared_client_and_a_timeline_plays(browser, tmp_path):
    from mantra.viz import Scene

    scene = Scene(port=0)
    try:
        P = np.random.default_rng(0).normal(size=(2000, 3)) * [0.03, 0.03, 0.05]
        scene.layer("object").points("cloud", P, values=P[:, 2], point_size=0.004)
        scene.layer("views").cameras("views", np.array([[0.2, 0, 0.1, 0, 0, 0, 1],
                                                        [0, 0.2, 0.1, 0, 0, 0, 1]], float))
        views = scene.layers["views"]
        scene.add_step("cloud", lambda: setattr(views, "visible", False))
        scene.add_step("views", lambda: setattr(views, "visible", True))
        scene.fit_camera()
        page = scene.export_html(tmp_path / "trial.html", tmp_path / "viser-client.js",
                                 step_s=1.0)
    finally:
        scene.close()
    # (the first test waits for the drawing; here the page loading its client is the point)
    _frac, _std, names = _open_scene(browser, page, ARTIFACTS / "viewer_shared_client.png",
                                     settle=False)
    assert "Embedded data loaded" in " ".join(browser.console)
    assert {"/object/cloud", "/views/views/view_01", "/views/views/view_02"} <= names
    # with a timeline the page plays it: the playback bar's clock runs
    clock = "document.querySelector('.mantine-NumberInput-input')?.value"
    t0 = browser.evaluate(clock)
    assert browser.wait_for(f"{clock} !== {t0!r} && {clock}", timeout=30)


def _wide_store(path):
    """A store with 2 methods x 4 conditions (an 8-column per-object table), as the
    thesis' Fig. 5.9 campaign."""
    from mantra.eval import ResultStore
    from mantra.eval.campaign import TrialKey

    rng = np.random.default_rng(0)
    with ResultStore(path) as st:
        st.set_meta("campaign", "thesis_fig5_9")
        for m in ("gmm", "kde"):
            for c in ("noise_opt", "noise_no_opt", "clean_opt", "clean_no_opt"):
                for o in ("box_020_080_060", "cylinder_030_090", "sphere_040", "duck_vhacd"):
                    for t in range(3):
                        st.add(TrialKey(m, c, o, t), t, "ok", bool(rng.random() < 0.7),
                               {"time_sensing_s": 1.5, "time_optimisation_s": 0.4})


def test_campaign_report_fits_a_laptop_screen(browser, tmp_path):
    from mantra.eval.report import build_report

    _wide_store(tmp_path / "s.sqlite")
    paths = build_report(tmp_path / "s.sqlite", tmp_path / "rep")
    browser.resize(1300, 850)
    browser.open(paths["html"].as_uri())
    browser.wait_for("document.readyState === 'complete' && "
                     "[...document.images].every((i) => i.complete && i.naturalWidth > 0)")
    m = browser.evaluate("""(() => {
        const d = document.documentElement;
        const imgs = [...document.images].map((i) => [i.getBoundingClientRect().right,
                                                     i.naturalWidth]);
        const tables = [...document.querySelectorAll('table')].map(
            (t) => t.parentElement.getBoundingClientRect().right);
        const fits = [...document.querySelectorAll('table')].map(
            (t) => t.parentElement.scrollWidth <= t.parentElement.clientWidth);
        return {scroll: d.scrollWidth, client: d.clientWidth, inner: window.innerWidth,
                imgs, tables, fits};
    })()""")
    ARTIFACTS.mkdir(exist_ok=True)
    browser.screenshot(ARTIFACTS / "report_1300px.png")
    assert m["inner"] == 1300  # (clientWidth is less by the vertical scroll bar)
    assert m["scroll"] <= m["client"], f"the page scrolls sideways: {m}"
    assert any(w > 1000 for _r, w in m["imgs"]), "the Fig. 5.9 plot should be wider than the page"
    assert all(r <= m["client"] for r, _w in m["imgs"]), f"an image is cut off: {m['imgs']}"
    assert all(r <= m["client"] for r in m["tables"]), f"a table runs off the page: {m}"
    # the 8-column per-object table fits without scrolling (headers break after '/')
    assert all(m["fits"]), f"a table needs its scroll bar at 1300 px: {m}"


def _click_checkbox(browser, label):
    return browser.evaluate(f"""(() => {{
        const box = [...document.querySelectorAll('input[type=checkbox]')].find((i) =>
            document.querySelector(`label[for="${{i.id}}"]`)?.innerText === {label!r});
        if (!box) return false;
        box.click();
        return true;
    }})()""")


def _until(predicate, timeout=20.0):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if predicate():
            return True
        time.sleep(0.1)
    return False


@pytest.mark.slow
def test_live_viewer_gui_toggles_layers_and_walks_the_ranking(browser, tmp_path):
    """``mantra.viz.show`` serves the scene; the browser's GUI drives it."""
    import mantra
    from mantra.grasp import Grasp
    from mantra.viz import show

    hand = mantra.registry.create("hand", "wsg50", {})
    W = np.array([[0, 0, 0.2, 1.0, 0, 0, 0], [0.05, 0, 0.2, 1.0, 0, 0, 0]])
    grasps = [Grasp(w, hand.grasp_configuration(), v, {"contact_query": v},
                    np.stack([w + [0, 0, 0.1, 0, 0, 0, 0], w, w + [0, 0, 0.1, 0, 0, 0, 0]]),
                    hand.pregrasp_configuration(), "wsg50") for w, v in zip(W, [3.0, 1.0], strict=True)]
    cloud = np.random.default_rng(0).normal(size=(800, 3)) * 0.02
    scene = show(grasps=grasps, cloud=cloud, port=0)
    try:
        browser.resize(1100, 700)
        browser.open(scene.url)
        browser.wait_for("!!document.body && document.body.innerText.includes('grasp #0')")
        assert _until(lambda: len(scene.server.get_clients()) == 1)
        ranks = scene.layers["grasps"].children
        assert ranks["rank_00"].visible and not ranks["rank_01"].visible
        assert _click_checkbox(browser, "show all top grasps")
        assert _until(lambda: ranks["rank_01"].visible), "the checkbox did not reach the server"
        label = next(k for k in scene._checkboxes if k == "grasps")
        assert _click_checkbox(browser, scene._checkboxes[label].label)
        assert _until(lambda: not scene.layers["grasps"].visible)
        browser.screenshot(ARTIFACTS / "viewer_live_gui.png")
    finally:
        scene.close()


@pytest.mark.sim
@pytest.mark.slow
def test_the_demo_page_shows_the_executed_grasp_on_the_sensed_object(browser, tmp_path):
    """The page ``mantra demo`` writes (same writer, fewer candidates)."""
    from mantra.eval.grasp_trial import run_grasp_trial

    res = run_grasp_trial("cylinder_030_090", seed=0, page=tmp_path / "demo.html",
                          n_candidates=50, n_iterations=10, hold_s=0.5)
    page = tmp_path / "demo.html"
    assert res.page == str(page) and page.stat().st_size < 10e6
    frac, std, names = _open_scene(browser, page, ARTIFACTS / "viewer_demo_page.png")
    assert frac > 0.01 and std > 10.0
    assert {"/object/k1/points", "/trial/grasp", "/trial/outcome", "/grasps/rank_00",
            "/contact_likelihood/left_finger/points"} <= names, sorted(names)
    assert {"/trial/grasp/left_finger", "/trial/grasp/right_finger"} <= names
