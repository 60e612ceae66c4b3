"""``mantra ros grasp-server``: the ROS 2 grasp node (``docs/ros2.md``).

rclpy and the message packages come with the optional extra ``mantra[ros]``; they are
imported inside the command, so ``mantra --help`` and every other command work without
them, and a missing or unloadable ROS install is one error naming the extra.
"""

from __future__ import annotations

from typing import Any

import typer

from mantra.cli import params as opt
from mantra.errors import MantraError, ValidationError

#: what pip installs the node with
EXTRA = "pip install -c requirements.lock 'mantra[ros]'"


def load_grasp_server() -> Any:
    """The module :mod:`mantra.ros.grasp_server`, or one error saying what is missing."""
    try:
        from mantra.ros import grasp_server
    except ImportError as exc:
        detail = " ".join(str(exc).split())
        raise MantraError(
            f"the ROS 2 grasp node needs rclpy and the ROS 2 message packages, which did not "
            f"load ({detail}); install them with {EXTRA} (the ROS 2 kilted wheels; their "
            "ros-wheels-bootstrapper sets LD_LIBRARY_PATH when the interpreter starts, so "
            "run mantra from that environment, not with python -S)") from None
    return grasp_server


def register(app: typer.Typer) -> None:
    ros = typer.Typer(rich_markup_mode=None, no_args_is_help=True,
                      help="ROS 2: the grasp node (needs mantra[ros]; docs/ros2.md).")
    app.add_typer(ros, name="ros")

    @ros.command("grasp-server")
    def grasp_server(
        ros_args: list[str] | None = typer.Argument(
            None, help="after --: ROS arguments, e.g. -- --ros-args -r "
                       "/camera/depth/points:=/my/points -p seed:=3 --params-file p.yaml"),
        models: list[str] | None = typer.Option(
            None, "--model", "-m", parser=opt.in_file("model file", ".npz"),
            help="model file (repeat for several demonstrations; or the parameter "
                 "model_files)"),
        config: str | None = typer.Option(None, parser=opt.in_file("pipeline YAML", ".yaml",
                                                                   ".yml"),
                                          help="grasp pipeline YAML"),
        topic: str | None = typer.Option(
            None, help="the sensor_msgs/PointCloud2 topic (default: /camera/depth/points)"),
        camera_pose: str | None = typer.Option(
            None, "--camera-pose", parser=opt.pose(),
            help="tx,ty,tz,qx,qy,qz,qw: pose of the cloud's frame in --world-frame; the "
                 "grasps are then published in --world-frame (default: the cloud's frame)"),
        crop: str | None = typer.Option(
            None, "--crop-box", parser=opt.box(),
            help="xmin,ymin,zmin,xmax,ymax,zmax (m, in the grasps' frame): synthesise on the "
                 "points in this box, the object (default: the whole cloud)"),
        world_frame: str | None = typer.Option(
            None, "--world-frame", help="frame_id of the grasps with --camera-pose "
                                        "(default: world)"),
        table_height: float | None = typer.Option(
            None, "--table-height", parser=opt.real(-10.0, 10.0, unit="m"),
            help="height (m) of the table plane in the grasps' frame (default: none)"),
        seed: int | None = typer.Option(None, parser=opt.seed(),
                                        help="random seed (default: config, 0)"),
        on_cloud: bool = typer.Option(
            False, "--on-cloud", help="also synthesise on every cloud received, not only "
                                      "when ~/synthesize is called"),
    ) -> None:
        """Serve grasps to a robot: subscribe to a PointCloud2 topic, synthesise ranked
        grasps on the latest cloud when the trigger service ~/synthesize is called, and
        publish them (wrist poses as geometry_msgs/PoseArray, hand configurations as
        sensor_msgs/JointState). Runs until Ctrl-C."""
        extra = list(ros_args or [])
        if extra and extra[0] != "--ros-args":
            raise ValidationError(f"unexpected argument {extra[0]!r}: ROS arguments follow "
                                  "'-- --ros-args' (e.g. -- --ros-args -p seed:=3)")
        given = {
            "model_files": list(models) if models else None, "config": config,
            "cloud_topic": topic, "world_frame": world_frame, "table_height": table_height,
            "seed": seed, "synthesize_on_cloud": on_cloud or None,
            "camera_pose": opt.pose_values(camera_pose) if camera_pose else None,
            "crop_box": opt.box_values(crop) if crop else None,
        }
        parameters = {k: v for k, v in given.items() if v is not None}
        load_grasp_server().serve(parameters, extra)
