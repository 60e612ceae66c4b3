"""The ROS 2 grasp node: PointCloud2 in, ranked grasps out (``mantra ros grasp-server``).

The node subscribes to a ``sensor_msgs/PointCloud2`` topic and keeps the latest cloud;
the trigger service ``~/synthesize`` (``std_srvs/Trigger``) synthesises grasps on it with
a learnt model file (Alg. 6-7, the same :class:`~mantra.grasp.pipeline.GraspRunner` as
``mantra grasp synthesize``) and publishes the ranking, best first, all with the cloud's
``header.stamp`` and one frame (the cloud's ``header.frame_id``, or ``world_frame`` when
``camera_pose`` is given):

========================  ============================  =================================
topic                     type                          content
========================  ============================  =================================
``~/grasps``              ``geometry_msgs/PoseArray``   wrist pose of each grasp (h^f)
``~/pregrasp_poses``      ``geometry_msgs/PoseArray``   wrist pose at the pre-grasp (h^t)
``~/grasp_joints``        ``sensor_msgs/JointState``    every grasp's hand configuration
``~/pregrasp_joints``     ``sensor_msgs/JointState``    every pre-grasp hand configuration
``~/scores``              ``std_msgs/Float64MultiArray``  log L(h) of eq. 5.21 per grasp
========================  ============================  =================================

One ``JointState`` holds the whole ranking, so that a ranking arrives in one message:
``name`` is ``grasp_<rank>/<joint>`` for every grasp and every joint of the hand (the
hand's joint order, :attr:`joint_names`), ``position`` the matching values (rad or m), so
``position[r * n : (r + 1) * n]`` is grasp ``r``'s configuration for a hand of ``n``
joints. The publishers are reliable and transient-local with depth 1: a subscriber that
joins later still gets the latest ranking. Parameters are read once, at start
(``docs/ros2.md`` lists them).

This module imports rclpy at the top: the CLI imports it only in ``mantra ros
grasp-server`` (``pip install 'mantra[ros]'``).
"""

from __future__ import annotations

import dataclasses
import math
import signal
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import Pose, PoseArray
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.context import Context
from rclpy.exceptions import InvalidParameterTypeException, ParameterUninitializedException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState, PointCloud2
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
from std_srvs.srv import Trigger

from mantra.errors import MantraError, ValidationError
from mantra.geometry.pointcloud import camera_cloud
from mantra.grasp import GraspModel
from mantra.grasp.pipeline import GraspRunner
from mantra.ros.pointcloud2 import pointcloud2_xyz

#: the ROS 2 parameters: name -> (type or default, description); each mirrors a CLI option
PARAMETERS: dict[str, tuple[Any, str]] = {
    "model_files": (Parameter.Type.STRING_ARRAY,
                    "learnt model files (.npz, 'mantra grasp learn'), as -m"),
    "config": ("", "grasp pipeline YAML (synthesis settings, experts), as --config; "
                   "empty: the models' hand and eq. 5.19's experts"),
    "seed": (Parameter.Type.INTEGER, "random seed, as --seed (unset: the config's, 0)"),
    "table_height": (Parameter.Type.DOUBLE,
                     "height (m) of the table plane in the output frame, as --table-height "
                     "(unset: no table plane)"),
    "camera_pose": (Parameter.Type.DOUBLE_ARRAY,
                    "[tx, ty, tz, qx, qy, qz, qw]: pose of the cloud's frame in world_frame, "
                    "as --camera-pose (unset: grasps in the cloud's frame)"),
    "crop_box": (Parameter.Type.DOUBLE_ARRAY,
                 "[xmin, ymin, zmin, xmax, ymax, zmax] (m, in the output frame): keep the "
                 "points in this box, the object, as --crop-box (unset: the whole cloud)"),
    "world_frame": ("world", "frame_id of the published grasps when camera_pose is set"),
    "cloud_topic": ("/camera/depth/points", "the sensor_msgs/PointCloud2 topic, as --topic"),
    "synthesize_on_cloud": (False, "also synthesise on every cloud received (when the "
                                   "previous synthesis is done), not only on ~/synthesize"),
}

#: the latest ranking is latched for late subscribers
RESULT_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.TRANSIENT_LOCAL,
                        history=HistoryPolicy.KEEP_LAST)
#: clouds: the latest one; best effort takes reliable and best-effort publishers alike
CLOUD_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                       durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)


def _pose_msg(p: np.ndarray) -> Pose:
    m = Pose()
    m.position.x, m.position.y, m.position.z = (float(v) for v in p[:3])
    m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w = (
        float(v) for v in p[3:7])
    return m


class GraspServer(Node):
    """The grasp node (see the module's docstring for its topics and message layout).

    Parameters
    ----------
    context : rclpy Context, optional
    parameter_overrides : dict, optional
        Values of :data:`PARAMETERS` (over ``--ros-args -p`` ones).
    node_name, namespace : str
    """

    def __init__(self, *, context: Context | None = None,
                 parameter_overrides: dict[str, Any] | None = None,
                 node_name: str = "mantra_grasp_server", namespace: str | None = None) -> None:
        overrides = [Parameter(k, value=v) for k, v in (parameter_overrides or {}).items()]
        unknown = sorted(set(parameter_overrides or {}) - set(PARAMETERS))
        if unknown:
            raise ValidationError(f"unknown grasp-server parameters {unknown}; the node has "
                                  f"{', '.join(PARAMETERS)}")
        super().__init__(node_name, context=context, namespace=namespace,
                         parameter_overrides=overrides)
        try:
            self._setup()
        except BaseException:
            self.destroy_node()  # no half-built node left on the graph
            raise

    def _setup(self) -> None:
        for name, (default, text) in PARAMETERS.items():
            try:
                self.declare_parameter(name, default, ParameterDescriptor(
                    description=text, read_only=True))
            except InvalidParameterTypeException as exc:
                want = default.name.lower() if isinstance(default, Parameter.Type) else (
                    type(default).__name__)
                raise ValidationError(
                    f"parameter {name!r} must be of type {want} ({text}); {exc} (give doubles "
                    "with a decimal point: table_height:=0.0, not 0)") from None
        get = {n: self._value(n) for n in PARAMETERS}
        models = list(get["model_files"] or [])
        if not models:
            raise ValidationError("the grasp server has no model file: give -m FILE (or the "
                                  "parameter model_files), learnt by 'mantra grasp learn'")
        for m in models:
            if not Path(m).is_file():
                raise ValidationError(f"model file {m!r} does not exist; learn one with "
                                      "'mantra grasp learn' and give its path")
        self.models = [GraspModel.load(m) for m in models]
        cfg = None
        if get["config"]:
            from mantra.config import load_pipeline

            cfg = load_pipeline(Path(get["config"]))
            if cfg.pipeline != "grasp":
                raise ValidationError(f"{get['config']} is a {cfg.pipeline!r} pipeline; the "
                                      "grasp server needs 'pipeline: grasp'")
        self.seed = int(get["seed"]) if get["seed"] is not None else (
            cfg.settings.seed if cfg else 0)
        if not 0 <= self.seed < 2**32:
            raise ValidationError(f"seed must be an integer from 0 to {2**32 - 1}; got "
                                  f"{self.seed}")
        table = get["table_height"]
        if table is not None and not math.isfinite(table):
            raise ValidationError(f"table_height must be finite; got {table}")
        self.camera_pose: list[float] | None = None
        if get["camera_pose"] is not None:
            pose = [float(x) for x in get["camera_pose"]]
            if len(pose) != 7 or not all(math.isfinite(x) for x in pose) or math.hypot(
                    *pose[3:]) < 1e-9:
                raise ValidationError(f"camera_pose must be 7 finite numbers [tx, ty, tz, qx, "
                                      f"qy, qz, qw] with a non-zero quaternion; got {pose}")
            self.camera_pose = pose
        self.crop_box: list[float] | None = None
        if get["crop_box"] is not None:
            box = [float(x) for x in get["crop_box"]]
            if len(box) != 6 or not all(math.isfinite(x) for x in box) or any(
                    box[k] > box[k + 3] for k in range(3)):
                raise ValidationError(f"crop_box must be 6 finite numbers [xmin, ymin, zmin, "
                                      f"xmax, ymax, zmax], each min <= max; got {box}")
            self.crop_box = box
        self.world_frame = str(get["world_frame"])
        if self.camera_pose is not None and not self.world_frame:
            raise ValidationError("world_frame is empty; name the frame camera_pose is in")
        runner = GraspRunner.for_synthesis(cfg, table)
        if runner.hand is None:  # the models' own hand, which the plans are made for
            from mantra.registry import registry

            runner = dataclasses.replace(
                runner, hand=registry.create("hand", self.models[0].hand, {}))
        self.runner = runner
        self.hand = runner.hand
        self.joint_names: list[str] = list(self.hand.joint_names)
        self.synthesize_on_cloud = bool(get["synthesize_on_cloud"])
        self.latest: PointCloud2 | None = None
        self._busy = False

        self.create_subscription(PointCloud2, str(get["cloud_topic"]), self._on_cloud,
                                 CLOUD_QOS)
        self.pub_grasps = self.create_publisher(PoseArray, "~/grasps", RESULT_QOS)
        self.pub_pregrasps = self.create_publisher(PoseArray, "~/pregrasp_poses", RESULT_QOS)
        self.pub_joints = self.create_publisher(JointState, "~/grasp_joints", RESULT_QOS)
        self.pub_prejoints = self.create_publisher(JointState, "~/pregrasp_joints", RESULT_QOS)
        self.pub_scores = self.create_publisher(Float64MultiArray, "~/scores", RESULT_QOS)
        self.create_service(Trigger, "~/synthesize", self._on_trigger)
        self.get_logger().info(
            f"ready: hand {self.hand.name}, {len(self.models)} model(s), clouds from "
            f"{self.resolve_topic_name(str(get['cloud_topic']))}, call "
            f"{self.resolve_service_name('~/synthesize')} to synthesise")

    def _value(self, name: str) -> Any:
        """A parameter's value; None for a typed one that was not set."""
        try:
            return self.get_parameter(name).value
        except ParameterUninitializedException:
            return None

    # -- callbacks ---------------------------------------------------------------------
    def _on_cloud(self, msg: PointCloud2) -> None:
        self.latest = msg
        if self.synthesize_on_cloud and not self._busy:
            ok, text = self.synthesize_latest()
            if ok:
                self.get_logger().info(text)
            else:  # a camera that sees nothing would say so at its frame rate
                self.get_logger().warning(text, throttle_duration_sec=10.0)

    def _on_trigger(self, request: Trigger.Request, response: Trigger.Response
                    ) -> Trigger.Response:
        response.success, response.message = self.synthesize_latest()
        return response

    # -- the work ------------------------------------------------------------------------
    def synthesize_latest(self) -> tuple[bool, str]:
        """Synthesise on the latest cloud and publish the ranking; ``(ok, what happened)``
        (a bad cloud or a failed synthesis is reported, never raised: the node keeps
        serving)."""
        msg = self.latest
        if msg is None:
            return False, "no cloud received yet on " + self._cloud_topic()
        self._busy = True
        try:
            frame = self.world_frame if self.camera_pose is not None else msg.header.frame_id
            P = pointcloud2_xyz(msg, what=f"the cloud on {self._cloud_topic()}")
            # the one path of a camera's cloud, as mantra grasp synthesize's
            P, _ = camera_cloud(P, pose=self.camera_pose, box=self.crop_box)
            grasps = self.runner.synthesize(self.models, self.runner.object_model(P),
                                            self.seed)
        except MantraError as exc:
            return False, f"cannot synthesise on the latest cloud: {exc}"
        finally:
            self._busy = False
        self.publish(grasps, frame, msg.header.stamp)
        best = f", best log L = {grasps[0].log_value:.2f}" if grasps else ""
        return True, (f"{len(grasps)} grasps on {len(P)} points in frame {frame!r}{best}; "
                      f"published on {self.resolve_topic_name('~/grasps')}")

    def publish(self, grasps: Sequence[Any], frame: str, stamp: Any) -> None:
        """Publish a ranking (best first) in ``frame`` with ``stamp``: what execution sends
        to a robot for each grasp (:meth:`GraspRunner.executed`: the pre-grasp and grasp
        wrist poses and hand configurations, within the hand's coupling)."""
        plans = [self.runner.executed(g) for g in grasps]
        for pub, key in ((self.pub_grasps, "wrist_pose"), (self.pub_pregrasps, "pregrasp_pose")):
            arr = PoseArray()
            arr.header.frame_id, arr.header.stamp = frame, stamp
            arr.poses = [_pose_msg(np.asarray(p[key])) for p in plans]
            pub.publish(arr)
        for pub, key in ((self.pub_joints, "grasp_joints"),
                         (self.pub_prejoints, "pregrasp_joints")):
            js = JointState()
            js.header.frame_id, js.header.stamp = frame, stamp
            js.name = [f"grasp_{r}/{j}" for r in range(len(plans)) for j in self.joint_names]
            js.position = [float(x) for p in plans for x in p[key]]
            pub.publish(js)
        scores = Float64MultiArray()
        scores.layout.dim = [MultiArrayDimension(label="grasp", size=len(grasps), stride=1)]
        scores.data = [float(g.log_value) for g in grasps]
        self.pub_scores.publish(scores)

    def _cloud_topic(self) -> str:
        return self.resolve_topic_name(str(self.get_parameter("cloud_topic").value))


#: longest wait (s) of one executor turn: how late the node may notice a signal
SPIN_TURN_S = 0.25


def serve(parameters: dict[str, Any], ros_args: Sequence[str] = ()) -> None:
    """Run the grasp node until Ctrl-C or SIGTERM (or a shutdown of its context).

    Parameters
    ----------
    parameters : dict
        Values of :data:`PARAMETERS` (the CLI's options), over ``ros_args``' ``-p`` ones.
    ros_args : sequence of str
        ROS arguments (``--ros-args -r ... -p ...``): remappings, parameter files.
    """
    # rclpy's handlers shut the context down on SIGINT and SIGTERM (which ends the spin),
    # then call the handlers found before them: the default ones would kill the process
    # (SIGTERM) or raise KeyboardInterrupt anywhere (SIGINT) before the node is destroyed.
    # Ours only note the signal: the executor spins in short turns and stops on it too,
    # since rclpy's wake-up of a waiting executor can be lost (a SIGTERM left the node
    # waiting for a minute in one CI run of tests/ros/test_grasp_server.py)
    signalled = False

    def note(signum: int, frame: Any) -> None:
        nonlocal signalled
        signalled = True

    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s, h in previous.items():
        if h is not signal.SIG_IGN:
            signal.signal(s, note)
    context = Context()
    rclpy.init(args=["mantra", *ros_args], context=context,
               signal_handler_options=SignalHandlerOptions.ALL)
    node = None
    executor = SingleThreadedExecutor(context=context)
    try:
        node = GraspServer(context=context, parameter_overrides=parameters)
        executor.add_node(node)
        while context.ok() and not signalled:
            executor.spin_once(timeout_sec=SPIN_TURN_S)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        if node is not None:
            node.destroy_node()
        if context.ok():
            rclpy.shutdown(context=context)
        for s, h in previous.items():
            if h is not None:  # None: a handler not set from Python, left as it is
                signal.signal(s, h)
