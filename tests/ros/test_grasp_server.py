"""The ROS 2 grasp node: a sensed cloud published as sensor_msgs/PointCloud2, the trigger
service called, the ranked grasps received (in-process, over a real rclpy middleware);
and ``mantra ros grasp-server`` run as a command the same way. Each test has a ROS
context, domain and namespace of its own (the ``ros_context`` fixture)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from ros_fixtures import CAMERA_POSE, CROP_BOX, FRAME, LAYOUTS, pack_cloud

from mantra.geometry.pointcloud import camera_cloud

#: how long a test waits for the middleware before it fails (a hang guard, not a timing)
PATIENCE_S = 60.0


class Robot:
    """The other side of the node: publishes clouds, calls ``~/synthesize``, collects
    what the node publishes."""

    def __init__(self, ctx, ns: str, server: str = "mantra_grasp_server",
                 cloud_topic: str = "camera/depth/points"):
        from geometry_msgs.msg import PoseArray
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from sensor_msgs.msg import JointState, PointCloud2
        from std_msgs.msg import Float64MultiArray
        from std_srvs.srv import Trigger

        from mantra.ros.grasp_server import RESULT_QOS

        self.node = Node("robot", context=ctx, namespace=ns)
        self.pub = self.node.create_publisher(PointCloud2, cloud_topic, 1)
        base = f"{ns}/{server}"
        self.got: dict[str, list] = {k: [] for k in ("grasps", "pregrasp_poses", "grasp_joints",
                                                     "pregrasp_joints", "scores")}
        for name, typ in (("grasps", PoseArray), ("pregrasp_poses", PoseArray),
                          ("grasp_joints", JointState), ("pregrasp_joints", JointState),
                          ("scores", Float64MultiArray)):
            self.node.create_subscription(typ, f"{base}/{name}", self.got[name].append,
                                          RESULT_QOS)
        self.trigger = self.node.create_client(Trigger, f"{base}/synthesize")
        self.Trigger = Trigger
        self.executor = SingleThreadedExecutor(context=ctx)
        self.executor.add_node(self.node)

    def spin_until(self, done, what: str) -> None:
        deadline = time.monotonic() + PATIENCE_S
        while not done():
            if time.monotonic() > deadline:
                raise AssertionError(f"no {what} within {PATIENCE_S:.0f} s")
            self.executor.spin_once(timeout_sec=0.05)

    def cloud_msg(self, packed: dict, stamp_s: int = 42):
        from sensor_msgs.msg import PointCloud2, PointField

        m = PointCloud2()
        m.header.frame_id = FRAME
        m.header.stamp.sec = stamp_s
        m.height, m.width = packed["height"], packed["width"]
        m.fields = [PointField(name=n, offset=o, datatype=d, count=1)
                    for n, o, d in packed["fields"]]
        m.is_bigendian, m.is_dense = packed["is_bigendian"], False
        m.point_step, m.row_step = packed["point_step"], packed["row_step"]
        m.data = packed["data"]
        return m

    def call(self):
        self.spin_until(lambda: self.trigger.service_is_ready(), "~/synthesize service")
        future = self.trigger.call_async(self.Trigger.Request())
        self.spin_until(future.done, "answer of ~/synthesize")
        return future.result()

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


def test_the_node_serves_the_grasps_of_a_sensed_cloud(ros_context, model_file, config_file,
                                                       box_on_table):
    from mantra.config import load_pipeline
    from mantra.grasp import GraspModel
    from mantra.grasp.pipeline import GraspRunner
    from mantra.ros.grasp_server import GraspServer

    ctx, ns = ros_context
    server = GraspServer(context=ctx, namespace=ns, parameter_overrides={
        "model_files": [model_file], "config": config_file, "seed": 3,
        "camera_pose": [float(x) for x in CAMERA_POSE], "world_frame": "world",
        "crop_box": CROP_BOX, "table_height": 0.0, "cloud_topic": "camera/depth/points"})
    robot = Robot(ctx, ns)
    robot.executor.add_node(server)
    try:
        answer = robot.call()  # before any cloud: a clear no
        assert not answer.success and "no cloud received yet" in answer.message
        _, camera = box_on_table
        # a RealSense-style cloud of the box and the table, with invalid pixels, in the
        # camera's optical frame
        msg = robot.cloud_msg(pack_cloud(camera, LAYOUTS[1], n_nan=300))

        def received() -> bool:
            robot.pub.publish(msg)
            return server.latest is not None
        robot.spin_until(received, "cloud at the node")
        answer = robot.call()
        assert answer.success, answer.message
        n_box = int(np.sum(box_on_table[0][:, 2] > CROP_BOX[2]))  # the table is cropped away
        assert f"5 grasps on {n_box} points in frame 'world'" in answer.message
        robot.spin_until(lambda: all(robot.got.values()), "ranking on every topic")
    finally:
        robot.close()
        server.destroy_node()

    grasps, pre = robot.got["grasps"][-1], robot.got["pregrasp_poses"][-1]
    joints, prejoints = robot.got["grasp_joints"][-1], robot.got["pregrasp_joints"][-1]
    scores = list(robot.got["scores"][-1].data)
    for m in (grasps, pre, joints, prejoints):
        assert m.header.frame_id == "world" and m.header.stamp.sec == 42
    n = len(grasps.poses)
    assert n == len(pre.poses) == len(scores) == 5
    assert scores == sorted(scores, reverse=True)
    # the layout: grasp_<rank>/<joint> for every grasp, the hand's joints in its order
    names = server.hand.joint_names
    assert list(joints.name) == [f"grasp_{r}/{j}" for r in range(n) for j in names]
    assert len(joints.position) == len(prejoints.position) == n * len(names)

    # the same grasps as synthesising on that cloud, moved into the world and cropped,
    # directly
    runner = GraspRunner.for_synthesis(load_pipeline(config_file), 0.0)
    P, _ = camera_cloud(camera, pose=CAMERA_POSE, box=CROP_BOX)
    expect = runner.synthesize([GraspModel.load(model_file)], runner.object_model(P), 3)
    plans = [runner.executed(g) for g in expect]
    got_wrist = np.array([[p.position.x, p.position.y, p.position.z, p.orientation.x,
                           p.orientation.y, p.orientation.z, p.orientation.w]
                          for p in grasps.poses])
    np.testing.assert_allclose(got_wrist, [p["wrist_pose"] for p in plans], atol=1e-12)
    np.testing.assert_allclose(np.reshape(joints.position, (n, -1)),
                               [p["grasp_joints"] for p in plans], atol=1e-12)
    np.testing.assert_allclose(np.reshape(prejoints.position, (n, -1)),
                               [p["pregrasp_joints"] for p in plans], atol=1e-12)
    np.testing.assert_allclose(scores, [g.log_value for g in expect])
    # on the box: every wrist within reach of the box standing at the origin
    assert np.all(np.linalg.norm(got_wrist[:, :3] - [0, 0, 0.045], axis=1) < 0.3)


def test_a_bad_cloud_is_answered_and_the_node_keeps_serving(ros_context, model_file,
                                                             config_file, box_on_table):
    from mantra.ros.grasp_server import GraspServer

    ctx, ns = ros_context
    server = GraspServer(context=ctx, namespace=ns, parameter_overrides={
        "model_files": [model_file], "config": config_file,
        "cloud_topic": "camera/depth/points", "synthesize_on_cloud": True})
    robot = Robot(ctx, ns)
    robot.executor.add_node(server)
    try:
        empty = robot.cloud_msg(pack_cloud(np.zeros((0, 3)), LAYOUTS[0], n_nan=40), 7)

        def received() -> bool:
            robot.pub.publish(empty)
            return server.latest is not None
        robot.spin_until(received, "cloud at the node")
        answer = robot.call()
        assert not answer.success and "no finite point: all 40 are NaN" in answer.message
        assert robot.got["grasps"] == []
        # synthesize_on_cloud: a good cloud is served without a call, in its own frame
        good = robot.cloud_msg(pack_cloud(box_on_table[1], LAYOUTS[0]), 8)

        def served() -> bool:
            robot.pub.publish(good)
            return bool(robot.got["grasps"])
        robot.spin_until(served, "ranking of the good cloud")
    finally:
        robot.close()
        server.destroy_node()
    assert robot.got["grasps"][-1].header.frame_id == FRAME
    assert robot.got["grasps"][-1].header.stamp.sec == 8


@pytest.mark.parametrize("overrides, expect", [
    ({}, "has no model file"),
    ({"model_files": ["missing.npz"]}, "model file 'missing.npz' does not exist"),
    ({"camera_pose": [0.0, 0.0, 1.0]}, "camera_pose must be 7 finite numbers"),
    ({"camera_pose": [0.0] * 7}, "non-zero quaternion"),
    ({"crop_box": [0.0, 0.0, 0.0, 1.0, -1.0, 1.0]}, "each min <= max"),
    ({"no_such": 1}, "unknown grasp-server parameters ['no_such']"),
    ({"table_height": 0}, "parameter 'table_height' must be of type double"),
    ({"seed": -1}, "seed must be an integer from 0"),
])
def test_bad_parameters_are_named(ros_context, model_file, overrides, expect):
    from mantra.errors import ValidationError
    from mantra.ros.grasp_server import GraspServer

    ctx, ns = ros_context
    if set(overrides) & {"camera_pose", "crop_box", "seed"}:
        overrides = {"model_files": [model_file], **overrides}
    with pytest.raises(ValidationError, match=expect.replace("[", r"\[").replace("]", r"\]")):
        GraspServer(context=ctx, namespace=ns, parameter_overrides=overrides)


@pytest.mark.slow  # a second interpreter loading mantra and rclpy: about 10 s
def test_the_command_serves_until_stopped(ros_context, model_file, config_file,
                                              box_on_table, tmp_path):
    """``mantra ros grasp-server`` with CLI options and ROS arguments (a namespace), as a
    robot would start it; SIGTERM (what a launch system or service manager sends; Ctrl-C's
    SIGINT is ignored by processes started in the background, as the test runner may be)
    stops it cleanly, exit 0."""
    ctx, ns = ros_context
    code = "import sys; from mantra.cli.main import main; sys.argv[0]='mantra'; main()"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "ros", "grasp-server", "-m", model_file, "--config",
         config_file, "--topic", "camera/depth/points", "--seed", "1", "--",
         "--ros-args", "-r", f"__ns:={ns}"],
        env=dict(os.environ, PYTHONFAULTHANDLER="1"), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    robot = Robot(ctx, ns)
    try:
        msg = robot.cloud_msg(pack_cloud(box_on_table[1], LAYOUTS[1]), 9)
        deadline = time.monotonic() + PATIENCE_S
        while True:  # the node may not have the cloud yet when it answers the first call
            robot.pub.publish(msg)
            answer = robot.call()
            if answer.success or time.monotonic() > deadline:
                break
            assert "no cloud received yet" in answer.message, answer.message
        assert answer.success, answer.message
        robot.spin_until(lambda: bool(robot.got["grasps"]), "ranking from the command")
    finally:
        robot.close()
        proc.send_signal(signal.SIGTERM)
        try:
            out, err = proc.communicate(timeout=PATIENCE_S)
        except subprocess.TimeoutExpired:  # where it hangs (faulthandler), then gone
            proc.send_signal(signal.SIGABRT)
            out, err = proc.communicate()
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "ready: hand wsg50" in err
    assert robot.got["grasps"][-1].header.frame_id == FRAME
    assert len(robot.got["grasps"][-1].poses) == 5


def test_the_command_refuses_bad_ros_arguments(capsys):
    from mantra.cli.main import main

    with pytest.raises(SystemExit) as exc:
        main(["ros", "grasp-server", "--", "-p", "seed:=3"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "ROS arguments follow '-- --ros-args'" in err
