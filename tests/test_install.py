"""What an install gives a user (issue 20): every extra complete, missing packages named."""

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from mantra import Component, Params, registry
from mantra.component import install_hint, missing_requirements
from mantra.errors import BackendError, PluginError

ROOT = Path(__file__).resolve().parent.parent


class _NeedsNothingThere(Component):
    kind = "forward_model"
    name = "needs_nothing_there"
    requires_packages = ("numpy", "no_such_package_xyz")

    class Params(Params):
        pass


def test_a_component_whose_package_is_missing_is_marked_and_refuses_to_build():
    assert missing_requirements(_NeedsNothingThere) == ["no_such_package_xyz"]
    with pytest.raises(PluginError, match="no_such_package_xyz.*pip install"):
        _NeedsNothingThere()


def test_the_hint_names_the_extra_of_mantra_that_installs_a_package():
    gp = registry.get("forward_model", "gp")
    assert set(gp.requires_packages) >= {"torch", "gpytorch"}
    assert install_hint(gp, ["gpytorch"]) == "pip install -c requirements.lock 'mantra[learn]'"
    assert install_hint(registry.get("backend", "sapien"), ["sapien"]).endswith("'mantra[sim]'")
    assert install_hint(registry.get("sensor", "depth_camera"), ["open3d"]).endswith(
        "'mantra[vision]'")


def test_plugins_json_reports_each_components_status():
    from helpers import run_cli

    r = run_cli("plugins", "--json")
    assert r.returncode == 0, r.stderr
    rows = {(c["kind"], c["name"]): c for c in json.loads(r.stdout)["components"]}
    assert rows[("forward_model", "gp")]["status"] == "ok"
    assert rows[("forward_model", "gp")]["missing"] == []


def _wsg50_model(tmp_path: Path) -> Path:
    from mantra.grasp import learn
    from mantra.grasp.demonstration import demonstration_path as demo_path

    return learn(demo_path("wsg50_box")).save(tmp_path / "model.npz")


def _fake_open3d(tmp_path: Path, error: str) -> Path:
    pkg = tmp_path / "fake" / "open3d"
    pkg.mkdir(parents=True)
    (pkg / "__init__.py").write_text(f"raise {error}\n")
    return tmp_path / "fake"


@pytest.mark.parametrize("error", [
    'ImportError("libusb-1.0.so.0: cannot open shared object file: No such file or directory")',
    'OSError("libGL.so.1: cannot open shared object file: No such file or directory")',
])
def test_open3d_that_cannot_load_its_libraries_is_one_line(tmp_path, error):
    """A fresh machine without libusb: the command says which Debian packages to install."""
    from helpers import run_cli

    pcd = tmp_path / "cloud.pcd"
    pcd.write_text("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                   "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\n"
                   "DATA ascii\n0 0 0\n")
    env = {"PYTHONPATH": str(_fake_open3d(tmp_path, error))}
    model = _wsg50_model(tmp_path)
    r = run_cli("grasp", "synthesize", "-m", str(model), "--cloud", str(pcd),
                "-o", str(tmp_path / "g.json"), env=env)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "apt-get install libusb-1.0-0 libgl1 libgomp1 libegl1" in lines[0]
    assert not (tmp_path / "g.json").exists()


def test_open3d_loader_names_the_missing_library(monkeypatch):
    from mantra.geometry import open3d_lib

    monkeypatch.setitem(sys.modules, "open3d", None)  # import open3d -> ModuleNotFoundError
    with pytest.raises(BackendError, match=r"mantra\[vision\]"):
        open3d_lib.open3d("reading .pcd files")


@pytest.mark.slow
def test_learn_extra_alone_gives_every_forward_model(tmp_path):
    """pip install -c requirements.lock 'mantra[learn]' in a new venv: gp, emdn, mdn and
    physics fit and predict; the simulation backends are marked with their extra."""
    src = tmp_path / "src"
    src.mkdir()
    for name in ("framework", "plugins"):
        shutil.copytree(ROOT / name, src / name,
                        ignore=shutil.ignore_patterns("__pycache__", "*.so"))
    for name in ("pyproject.toml", "setup.py", "README.md", "requirements.lock"):
        shutil.copy(ROOT / name, src / name)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = str(venv / "bin" / "python")
    lock = str(src / "requirements.lock")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    for args in (["pip", "setuptools", "wheel"],
                 ["--no-build-isolation", f"{src}[learn]"]):
        r = subprocess.run([py, "-m", "pip", "install", "-q", "-c", lock, *args],
                           capture_output=True, text=True, env=env, cwd=tmp_path)
        assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    code = textwrap.dedent("""
        import json, numpy as np
        from mantra import registry
        from mantra.component import missing_requirements
        from mantra.interfaces.forward_model import TransitionDataset
        rng = np.random.default_rng(0)
        X = rng.uniform(-0.2, 0.2, (60, 3)); U = rng.uniform(-1, 1, (60, 3))
        Xn = X + 0.01 * U
        ds = TransitionDataset(X, U, Xn)
        quick = {"gp": {"optimizer": "adam", "max_iter": 5},
                 "emdn": {"epochs": 2}, "mdn": {"epochs": 2}, "physics": {}}
        out = {}
        for name, p in quick.items():
            m = registry.create("forward_model", name, p).fit(ds)
            mu, var = m.predict(X[:4], U[:4])
            out[name] = bool(np.isfinite(mu).all() and (var > 0).all())
        out["missing"] = {n: missing_requirements(c) for k, n, c, s in registry.items()
                          if k == "backend"}
        out["failures"] = [str(f) for f in registry.failures]
        print(json.dumps(out))
    """)
    r = subprocess.run([py, "-c", code], capture_output=True, text=True, env=env,
                       cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert got["gp"] and got["emdn"] and got["mdn"] and got["physics"], got
    # the simulation backends import their engines at module level: their plugins fail to
    # load, and the failure names the extra
    for name in ("pybullet", "sapien", "mujoco"):
        assert name not in got["missing"]
        assert any(f"plugin {name!r}" in f and "pip install -c requirements.lock "
                   "'mantra[sim]'" in f for f in got["failures"]), got["failures"]
