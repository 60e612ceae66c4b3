import importlib
import importlib.metadata as md
import importlib.util
from pathlib import Path

import mantra


def test_no_top_level_framework_or_plugins_package_installed():
    import site

    for sp in site.getsitepackages():
        for name in ("framework", "plugins"):
            assert not (Path(sp) / name).exists(), f"top-level {name!r} in {sp}"
        for di in Path(sp).glob("mantra-*.dist-info"):
            record = (di / "RECORD").read_text() if (di / "RECORD").exists() else ""
            tops = {line.split("/")[0].split(",")[0] for line in record.splitlines()}
            assert "framework" not in tops and "plugins" not in tops, tops
    # the import names map onto the source folders
    assert Path(mantra.__file__).parent.name == "framework"
    plugins_pkg = importlib.import_module("mantra.plugins")
    assert Path(plugins_pkg.__file__).parent.name == "plugins"
    for name in ("framework", "plugins"):
        spec = importlib.util.find_spec(name)
        assert spec is None or "site-packages" not in str(spec.origin or "")


def test_every_entry_point_module_exists():
    for ep in md.entry_points(group="mantra.plugins"):
        if ep.dist and ep.dist.metadata["Name"] == "mantra":
            assert importlib.util.find_spec(ep.value) is not None, ep


def test_kernel_imports_without_heavy_dependencies():
    from helpers import run_python

    code = (
        "import sys, mantra, mantra.config, mantra.geometry, mantra.testing, mantra.cli.main\n"
        "heavy = [m for m in ('torch', 'pybullet', 'sapien', 'open3d') if m in sys.modules]\n"
        "print(heavy)"
    )
    r = run_python(code)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "[]"
