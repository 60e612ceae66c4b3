import json
import shutil

import numpy as np
import pytest
import yaml

import mantra
from mantra.errors import ModelFileError, ValidationError
from mantra.grasp import bundled_demo, bundled_demos, load_demonstration


def _copy_demo(tmp_path, name="wsg50_box"):
    src = bundled_demo(name)
    shutil.copy(src, tmp_path / src.name)
    cloud = yaml.safe_load(src.read_text())["object_cloud"]
    shutil.copy(src.parent / cloud, tmp_path / cloud)
    return tmp_path / src.name


def _edit(path, fn):
    doc = yaml.safe_load(path.read_text())
    fn(doc)
    path.write_text(yaml.safe_dump(doc))
    return path


def test_bundled_demos_cover_the_hands_and_validate():
    names = bundled_demos()
    assert {"wsg50_box", "kg3_cylinder", "dlr_hit2_cylinder", "softhand_cylinder"} <= set(names)
    hands = {load_demonstration(bundled_demo(n)).hand for n in names}
    assert {"wsg50", "kg3", "dlr_hit2", "softhand"} <= hands  # every built-in hand (issue 5)
    for n in names:
        d = load_demonstration(bundled_demo(n))
        hand = mantra.registry.create("hand", d.hand, {})
        assert len(d.wrist_poses) >= 3
        assert d.joints.shape == (len(d.wrist_poses), len(hand.joint_names))


def test_fewer_than_three_waypoints(tmp_path):
    p = _edit(_copy_demo(tmp_path), lambda d: d.update(waypoints=d["waypoints"][-2:]))
    with pytest.raises(ValidationError, match="2 waypoints.*at least 3"):
        load_demonstration(p)


def test_joint_outside_limits_names_the_joint(tmp_path):
    def bad(d):
        d["waypoints"][-1]["joints"]["left_finger_joint"] = 0.2

    with pytest.raises(ValidationError, match="left_finger_joint.*outside its limits"):
        load_demonstration(_edit(_copy_demo(tmp_path), bad))


def test_cloud_far_from_the_hand(tmp_path):
    p = _copy_demo(tmp_path)
    cloud = tmp_path / yaml.safe_load(p.read_text())["object_cloud"]
    with np.load(cloud) as z:
        pts, nrm = z["points"] + [0.5, 0, 0], z["normals"]
    np.savez(cloud, points=pts, normals=nrm)
    with pytest.raises(ValidationError, match="mm from the object cloud"):
        load_demonstration(p)


def test_missing_cloud_file(tmp_path):
    p = _copy_demo(tmp_path)
    (tmp_path / yaml.safe_load(p.read_text())["object_cloud"]).unlink()
    with pytest.raises(ModelFileError, match="does not exist.*relative to the demonstration"):
        load_demonstration(p)


def test_wrong_joint_names_and_counts(tmp_path):
    def rename(d):
        d["waypoints"][0]["joints"] = {"thumb": 0.0}

    with pytest.raises(ValidationError, match="missing"):
        load_demonstration(_edit(_copy_demo(tmp_path), rename))

    def as_list(d):
        d["waypoints"][0]["joints"] = [0.0, 0.0, 0.0]

    with pytest.raises(ValidationError, match="3 joint values.*2 joints"):
        load_demonstration(_edit(_copy_demo(tmp_path), as_list))


def test_missing_keys_and_bad_pose(tmp_path):
    p = _edit(_copy_demo(tmp_path), lambda d: d.pop("hand"))
    with pytest.raises(ValidationError, match="hand"):
        load_demonstration(p, validate=False)

    def short_pose(d):
        d["waypoints"][1]["wrist_pose"] = [0, 0, 0]

    with pytest.raises(ValidationError, match="wrist_pose must have 7 numbers"):
        load_demonstration(_edit(_copy_demo(tmp_path), short_pose))


def test_json_round_trip(tmp_path):
    d = load_demonstration(bundled_demo("kg3_cylinder"))
    p = d.save(tmp_path / "demo.json")
    assert json.loads(p.read_text())["hand"] == "kg3"
    again = load_demonstration(p)
    np.testing.assert_allclose(again.joints, d.joints, atol=1e-9)
    np.testing.assert_allclose(again.points, d.points)
