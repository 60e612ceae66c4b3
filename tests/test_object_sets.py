"""Object sets: registered by plugins (registry.add_object_set) or any manifest file, and
named by every command that takes an object (issue 24)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from helpers import make_fake_distribution, run_cli, run_python
from mantra.errors import ConfigError, PluginError, ValidationError
from mantra.objects import (
    builtin_manifest,
    get_object,
    load_manifest,
    object_set_path,
    object_set_ref,
)
from mantra.registry import Registry


def _manifest(path: Path, ids: list[str]) -> Path:
    """A manifest of built-in primitives under new ids (paths relative to it)."""
    prim = builtin_manifest().parent / "primitives"
    entries = [{"id": i, "path": str(prim / "box_050_050_050.urdf"), "mass": 0.05,
                "friction": 0.8, "pose": [0, 0, 0.025, 0, 0, 0, 1],
                "extents": [0.05, 0.05, 0.05], "shape": "box"} for i in ids]
    path.write_text(yaml.safe_dump({"version": 1, "objects": entries}))
    return path


def test_the_builtin_set_is_registered_by_a_plugin():
    import mantra

    sets = mantra.registry.object_sets()
    assert sets["builtin"] == builtin_manifest()
    assert mantra.registry.object_set_source("builtin").plugin == "object_sets"
    assert object_set_path("builtin") == object_set_path(None) == object_set_path("default")
    assert len(load_manifest("builtin")) == len(load_manifest()) >= 60


def test_add_object_set_checks_its_arguments(tmp_path):
    r = Registry(autoload=False)
    r.add_object_set("shelf", tmp_path / "a.yaml")
    r.add_object_set("shelf", tmp_path / "a.yaml")  # the same again is fine
    with pytest.raises(PluginError, match="already shipped"):
        r.add_object_set("shelf", tmp_path / "b.yaml")
    r.add_object_set("shelf", tmp_path / "b.yaml", override=True)
    assert r.object_sets() == {"shelf": tmp_path / "b.yaml"}
    with pytest.raises(PluginError, match="lower-case"):
        r.add_object_set("My Set", tmp_path / "a.yaml")


def test_sets_by_name_or_file(tmp_path):
    m = _manifest(tmp_path / "mine.yaml", ["cube_a", "cube_b"])
    assert [s.id for s in load_manifest(m)] == ["cube_a", "cube_b"]
    assert get_object("cube_b", str(m)).mass == 0.05
    with pytest.raises(ValidationError, match=r"unknown object 'mug'; object set .*mine.yaml"):
        get_object("mug", m)
    with pytest.raises(ConfigError, match="unknown object set 'no_such_set'; registered sets: "
                                          ".*builtin"):
        load_manifest("no_such_set")
    with pytest.raises(ConfigError, match="does not exist"):
        load_manifest(tmp_path / "missing.yaml")
    with pytest.raises(ConfigError, match="it is a folder"):
        load_manifest(str(tmp_path))
    assert object_set_ref(None) is None and object_set_ref("builtin") is None
    assert object_set_ref(str(m)) == str(m.resolve())


def test_objects_list_and_sets_on_the_command_line(tmp_path):
    m = _manifest(tmp_path / "mine.yaml", ["cube_a"])
    r = run_cli("objects", "sets")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("builtin ") and "plugin object_sets" in r.stdout
    r = run_cli("objects", "list", "--set", "builtin")
    assert r.returncode == 0 and "box_050_050_050" in r.stdout
    r = run_cli("objects", "list", "--set", str(m))
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[1].startswith("cube_a ") and r.stdout.endswith("1 objects\n")
    r = run_cli("objects", "list", "--manifest", str(m), "--json")  # the old spelling
    assert json.loads(r.stdout)[0]["id"] == "cube_a"
    r = run_cli("objects", "list", "--set", "nope")
    assert r.returncode == 2 and "unknown object set 'nope'" in r.stderr
    assert "Traceback" not in r.stderr
    (tmp_path / "g.json").write_text("{}")
    r = run_cli("grasp", "execute", str(tmp_path / "g.json"), "--object", "x",
                "--objects", str(tmp_path / "missing.yaml"))
    assert r.returncode == 2 and "--objects" in r.stderr and "missing.yaml' does not exist" \
        in r.stderr, r.stderr


PLUGIN = '''
from pathlib import Path
from mantra import hookimpl

@hookimpl
def mantra_register(registry):
    registry.add_object_set("shelf_objects", Path(__file__).with_name("shelf.yaml"))
'''


@pytest.fixture()
def third_party(tmp_path):
    """An installed-looking package that ships an object set of its own."""
    site = tmp_path / "site"
    make_fake_distribution(site, "shelf-objects", "1.2.0", {"shelf": "shelf_plugin"},
                           {"shelf_plugin": PLUGIN})
    _manifest(site / "shelf.yaml", ["shelf_box"])
    return str(site)


def test_a_plugins_set_is_listed_and_named_by_the_commands(third_party):
    r = run_cli("objects", "sets", "--json", extra_path=[third_party])
    assert r.returncode == 0, r.stderr
    rows = {x["name"]: x for x in json.loads(r.stdout)}
    assert rows["shelf_objects"]["distribution"] == "shelf-objects"
    assert rows["shelf_objects"]["objects"] == 1
    r = run_cli("objects", "list", "--set", "shelf_objects", extra_path=[third_party])
    assert r.returncode == 0 and "shelf_box" in r.stdout
    code = ("from mantra.objects import get_object; "
            "print(get_object('shelf_box', 'shelf_objects').extents)")
    r = run_python(code, [third_party])
    assert r.returncode == 0 and r.stdout.strip() == "[0.05, 0.05, 0.05]", r.stderr
    # a campaign names it like any manifest
    code = ("from mantra.eval.campaign import CampaignSpec, resolve_objects, enumerate_tasks; "
            "s = CampaignSpec.model_validate({'campaign': 'c', 'trial': 'grasp', 'objects': {'manifest': "
            "'shelf_objects'}, 'methods': [{'name': 'gmm'}], 'conditions': [{'name': 'c'}]}); "
            "print(resolve_objects(s), enumerate_tasks(s)[0].manifest)")
    r = run_python(code, [third_party])
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["['shelf_box']", "shelf_objects"]


@pytest.mark.sim
def test_a_plugins_object_is_grasped_with_no_kernel_edit(third_party, tmp_path):
    r = run_cli("grasp", "record", "--hand", "wsg50", "--object", "shelf_box", "--objects",
                "shelf_objects", "-o", str(tmp_path / "demo.yaml"), extra_path=[third_party])
    assert r.returncode == 0, r.stderr
    assert "simulation check: lifted" in r.stdout
