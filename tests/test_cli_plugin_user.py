"""The smaller items of issue 11: learn from the config, objects list, plugins width, the
table plane of 'grasp synthesize'."""

import pytest

from helpers import make_fake_distribution, run_cli
from mantra.grasp.pipeline import expert_specs


def test_learn_reads_the_configs_demonstrations(tmp_path):
    out = tmp_path / "m.npz"
    r = run_cli("grasp", "learn", "--config", "configs/grasp_wsg50_box.yaml", "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert out.is_file() and "left_finger" in r.stdout
    r = run_cli("grasp", "learn")
    assert r.returncode == 2 and "no demonstration" in r.stderr and "Traceback" not in r.stderr


def test_learn_several_demonstrations_writes_one_model_each(tmp_path):
    cfg = tmp_path / "two.yaml"
    cfg.write_text("pipeline: grasp\nhand: {name: wsg50}\n"
                   "demonstrations: [wsg50_box, wsg50_box_wide]\n")
    r = run_cli("grasp", "learn", "--config", str(cfg), "-o", str(tmp_path / "m.npz"))
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "m_wsg50_box.npz").is_file() and (tmp_path / "m_wsg50_box_wide.npz").is_file()


def test_objects_list():
    r = run_cli("objects", "list")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert any(ln.startswith("box_050_050_050 ") and "50 x 50 x 50" in ln for ln in lines)
    n = int(lines[-1].split()[0])
    assert n == len(lines) - 2 and n >= 60
    r = run_cli("objects", "list", "--shape", "sphere")
    assert r.returncode == 0 and all("sphere" in ln for ln in r.stdout.splitlines()[1:-1])


LONG = "an_expert_with_a_name_much_longer_than_an_eighty_column_table_allows_for"
PLUGIN = f'''
from typing import ClassVar
import numpy as np
from mantra import hookimpl
from mantra.interfaces.expert import BaseExpert


class Long(BaseExpert):
    """An expert with a long name."""

    name: ClassVar[str] = "{LONG}"

    def log_value(self, grasps, context):
        return np.zeros(len(grasps.wrist_poses))


@hookimpl
def mantra_register(registry):
    registry.add("expert", Long)
'''


def test_plugins_table_does_not_cut_names(tmp_path):
    make_fake_distribution(tmp_path, "a-distribution-with-a-long-name-too", "1.2.3",
                           {"long_plugin_module_name": "long_plugin_module_name"},
                           {"long_plugin_module_name": PLUGIN})
    r = run_cli("plugins", extra_path=[str(tmp_path)], env={"COLUMNS": "80"})
    assert r.returncode == 0, r.stderr
    assert LONG in r.stdout and "a-distribution-with-a-long-name-too" in r.stdout
    assert "…" not in r.stdout


@pytest.mark.parametrize("experts, table, override, expected", [
    ([], 0.0, False, 0.0),                                           # defaults of eq. 5.19
    ([{"name": "collision", "params": {"table_height": 0.1}}], 0.0, False, 0.1),  # config wins
    ([{"name": "collision", "params": {"table_height": 0.1}}], 0.02, True, 0.02),  # flag wins
    ([], None, False, None),                                         # a bare cloud: none
])
def test_table_plane_in_the_collision_expert(experts, table, override, expected):
    specs = expert_specs(experts, table, override=override)
    (col,) = [s for s in specs if s["name"] == "collision"]
    assert col["params"].get("table_height") == expected
    if not experts:
        assert [s["name"] for s in specs] == ["contact_query", "hand_configuration", "collision",
                                              "support_plane"]
        (sp,) = [s for s in specs if s["name"] == "support_plane"]
        assert sp["params"].get("table_height") == expected


def test_record_from_a_cloud_file(tmp_path):
    import numpy as np

    from mantra.geometry.pointcloud import save_point_cloud_npz
    from mantra.geometry.primitives import box_cloud
    from mantra.grasp.demonstration import load_demonstration

    P, N = box_cloud((0.05, 0.07, 0.12), n=3000, rng=0)
    cloud = tmp_path / "box.npz"
    save_point_cloud_npz(cloud, P, N)
    out = tmp_path / "d" / "wsg.yaml"
    r = run_cli("grasp", "record", "--hand", "wsg50", "--cloud", str(cloud), "-o", str(out),
                "--depth", "0.03")
    assert r.returncode == 0, r.stderr
    demo = load_demonstration(out)
    # fingertips (z = 0.1535 m from the wrist, URDF) 3 cm below the top of the 12 cm box
    assert np.isclose(demo.wrist_poses[-1][2], 0.12 + 0.1535 - 0.03, atol=2e-3)
    # closed on the 5 cm side: each pad moved from 55 mm to ~25 mm from the centre
    gap = 0.104 - 2 * demo.joints[-1][0]
    assert abs(gap - 0.05) < 0.003
    r = run_cli("grasp", "record", "--hand", "wsg50", "-o", str(out))
    assert r.returncode == 2 and "exactly one of --object" in r.stderr


def test_plugin_demonstration_pointing_at_a_missing_file(tmp_path):
    make_fake_distribution(tmp_path, "demo-pack", "0.1", {"demo_pack": "demo_pack"}, {
        "demo_pack": "from pathlib import Path\nfrom mantra import hookimpl\n"
                     "MISSING = Path(__file__).parent / 'gone.yaml'\n"
                     "@hookimpl\ndef mantra_register(registry):\n"
                     "    registry.add_demonstration('ghost_demo', MISSING)\n"})
    r = run_cli("grasp", "demos", extra_path=[str(tmp_path)])
    assert r.returncode == 0, r.stderr
    (line,) = [ln for ln in r.stdout.splitlines() if ln.startswith("ghost_demo")]
    assert "BROKEN" in line and "package data" in line
    assert any(ln.startswith("wsg50_box ") for ln in r.stdout.splitlines())


def test_the_table_plane_goes_to_any_expert_that_takes_one():
    from mantra import registry
    from mantra.plugins.experts.collision import CollisionExpert

    class Floor(CollisionExpert):  # an out-of-tree expert with a table_height parameter
        name = "my_floor"

    registry.add("expert", Floor)
    try:
        specs = expert_specs([{"name": "my_floor"}, {"name": "hand_configuration"}], 0.05)
        # and a known table is a hard constraint: the default support plane joins
        assert specs == [{"name": "my_floor", "params": {"table_height": 0.05}},
                         {"name": "hand_configuration", "params": {}},
                         {"name": "support_plane", "params": {"table_height": 0.05}}]
    finally:
        registry.remove("expert", "my_floor")
