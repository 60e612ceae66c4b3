"""``mantra grasp synthesize --bag``: a PointCloud2 recorded in a ROS 1 or ROS 2 bag (written
here by rosbags) read back through the CLI, with no ROS install; the camera's cloud goes
the way of a ``--cloud`` file with the same ``--camera-pose``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from ros_fixtures import CAMERA_POSE, CROP_BOX, FRAME, LAYOUTS, TOPIC, pack_cloud, write_bag

from mantra.cli.main import main
from mantra.geometry.pointcloud import camera_cloud

pytest.importorskip("rosbags", reason="the bag reader needs rosbags (mantra[rosbag])")

POSE = ",".join(f"{x:.17g}" for x in CAMERA_POSE)
BOX = ",".join(f"{x:g}" for x in CROP_BOX)
KINDS = {"ros1": "camera.bag", "sqlite3": "camera_ros2", "mcap": "camera_mcap",
         "mcap file": "camera_mcap/camera_mcap.mcap", "db3 file": "camera_ros2/camera_ros2.db3"}


def mantra(capsys, *argv: str) -> tuple[int, str, str]:
    try:
        main(list(argv))
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    cap = capsys.readouterr()
    return code, cap.out, cap.err


@pytest.fixture(scope="module")
def bags(tmp_path_factory, box_on_table):
    """The bags: on TOPIC the camera's scene (a RealSense-style layout, with invalid
    pixels), a cloud of invalid points only, the scene again (organised, padded rows); and
    /chatter."""
    _, camera = box_on_table
    clouds = [pack_cloud(camera, LAYOUTS[1], n_nan=400, rng=1),
              pack_cloud(np.zeros((0, 3)), LAYOUTS[0], n_nan=50),
              pack_cloud(camera, LAYOUTS[5], n_nan=100, rng=2)]
    d = tmp_path_factory.mktemp("bags")
    for kind in ("ros1", "sqlite3", "mcap"):
        write_bag(d / KINDS[kind], kind, clouds)
    return d


@pytest.fixture(scope="module")
def reference(tmp_path_factory, box_on_table, model_file, config_file):
    """The grasps of ``--cloud`` (the camera's points, as float32 carries them) with the
    same camera pose and crop box."""
    _, camera = box_on_table
    d = tmp_path_factory.mktemp("reference")
    np.savez(d / "camera.npz", points=camera)
    main_args = ["grasp", "synthesize", "-m", model_file, "--config", config_file,
                 "--cloud", str(d / "camera.npz"), "--camera-pose", POSE, "--crop-box", BOX,
                 "--table-height", "0", "-o", str(d / "g.json")]
    try:
        main(main_args)
    except SystemExit as exc:
        assert exc.code in (0, None)
    return json.loads((d / "g.json").read_text())


@pytest.mark.parametrize("kind", list(KINDS))
def test_a_bag_gives_the_grasps_of_the_same_cloud_given_as_a_file(
        kind, bags, reference, box_on_table, model_file, config_file, tmp_path, capsys):
    out = tmp_path / "g.json"
    code, stdout, err = mantra(capsys, "grasp", "synthesize", "-m", model_file, "--config",
                               config_file, "--bag", str(bags / KINDS[kind]), "--topic", TOPIC,
                               "--camera-pose", POSE, "--crop-box", BOX, "--table-height", "0",
                               "-o", str(out))
    assert code == 0, err
    assert f"message 0 of 3 on {TOPIC}" in stdout and repr(FRAME) in stdout
    world, camera = box_on_table
    n_box = int(np.sum(world[:, 2] > 0.005))
    assert f"crop box: {n_box} of {len(camera)} points kept" in stdout
    doc = json.loads(out.read_text())
    assert (doc["topic"], doc["index"], doc["frame_id"], doc["frame"]) == (TOPIC, 0, FRAME,
                                                                           "world")
    assert doc["stamp_ns"] == 100 * 10**9 and doc["camera_pose"] == pytest.approx(CAMERA_POSE)
    assert doc["crop_box"] == CROP_BOX
    # the cloud kept beside the grasps is the camera's, moved into the world frame and
    # cropped: the box without the table
    kept = np.load(tmp_path / doc["cloud_file"])["points"]
    np.testing.assert_allclose(kept, camera_cloud(camera, pose=CAMERA_POSE, box=CROP_BOX)[0],
                               atol=1e-12)
    assert len(kept) == n_box and kept[:, 2].min() > 0.005
    assert len(doc["grasps"]) == 5
    assert [g["wrist_pose"] for g in doc["grasps"]] == [
        g["wrist_pose"] for g in reference["grasps"]]
    assert [g["joints"] for g in doc["grasps"]] == [g["joints"] for g in reference["grasps"]]


def test_the_message_by_index_or_time_and_the_only_topic_by_default(
        bags, model_file, config_file, tmp_path, capsys):
    for choose in (["--bag-index", "2"], ["--bag-time", "0.9"]):
        out = tmp_path / "g.json"
        code, stdout, err = mantra(capsys, "grasp", "synthesize", "-m", model_file,
                                   "--config", config_file, "--bag", str(bags / "camera.bag"),
                                   *choose, "-o", str(out))
        assert code == 0, err
        assert "message 2 of 3" in stdout and "1.000 s into the bag" in stdout
        # no camera pose: the grasps stay in the camera's frame, and the command says so
        assert f"the grasps are in the cloud's frame {FRAME!r}" in stdout
        doc = json.loads(out.read_text())
        assert doc["frame"] == FRAME and doc["index"] == 2 and "camera_pose" not in doc


@pytest.mark.parametrize("args, expect", [
    (["--bag", "missing.bag"], "'missing.bag' does not exist"),
    (["--bag", "{bags}/camera.bag", "--topic", "/nope"],
     f"has no topic '/nope'; its PointCloud2 topics: {TOPIC}"),
    (["--bag", "{bags}/camera_ros2", "--topic", "/chatter"],
     "'/chatter' of bag '{bags}/camera_ros2' holds std_msgs/msg/String messages, not "
     f"sensor_msgs/PointCloud2; its PointCloud2 topics: {TOPIC}"),
    (["--bag", "{bags}/camera_mcap", "--bag-index", "1"],
     "message 1 of topic '/camera/depth/points' of bag '{bags}/camera_mcap' has no finite "
     "point: all 50 are NaN"),
    (["--bag", "{bags}/camera.bag", "--bag-index", "3"], "has 3 messages; the index must be "
                                                        "in 0..2, got 3"),
    (["--bag", "{bags}/camera.bag", "--bag-time", "5"], "no message at or after 5 s"),
    (["--bag", "{bags}", "--topic", TOPIC], "is a folder without metadata.yaml"),
    (["--bag", "{model}"], "has the extension '.npz', which is not a bag's"),
    (["--cloud", "{model}", "--topic", TOPIC], "--topic, --bag-index and --bag-time choose "
                                               "the message of a --bag"),
    (["--bag", "{bags}/camera.bag", "--bag-index", "0", "--bag-time", "1"],
     "--bag-index or --bag-time, not both"),
    (["--bag", "{bags}/camera.bag", "--sense", "box_050_050_050"], "exactly one of"),
    (["--bag", "{bags}/camera.bag", "--camera-pose", "0,0,1,0,0,0"], "has 6 numbers, not 7"),
    (["--bag", "{bags}/camera.bag", "--camera-pose", "0,0,1,0,0,0,0"], "zero quaternion"),
    (["--bag", "{bags}/camera.bag", "--crop-box", "0,0,0,1,1"], "has 5 numbers, not 6"),
    (["--bag", "{bags}/camera.bag", "--crop-box", "0,0,0,1,-1,1"], "minimum above its maximum"),
    (["--bag", "{bags}/camera.bag", "--camera-pose", POSE, "--crop-box", "2,2,2,3,3,3"],
     "the crop box [2.0, 2.0, 2.0, 3.0, 3.0, 3.0] holds none of the 2300 points"),
], ids=["missing bag", "unknown topic", "not PointCloud2", "no valid point", "index too big",
        "time after the end", "folder not a bag", "file not a bag", "topic without a bag",
        "index and time", "two sources", "short pose", "zero quaternion", "short box",
        "inverted box", "empty box"])
def test_bad_bag_input_is_one_clean_error(args, expect, bags, model_file, tmp_path, capsys,
                                          monkeypatch):
    monkeypatch.chdir(tmp_path)
    fill = {"bags": str(bags), "model": model_file}
    argv = [a.format(**fill) for a in args]
    code, _, err = mantra(capsys, "grasp", "synthesize", "-m", model_file, *argv, "-o",
                          "out/g.json")
    assert code == 2 and "Traceback" not in err, err
    assert expect.format(**fill) in " ".join(err.split()), err
    assert not Path("out").exists(), "a failed command left its output folder behind"
