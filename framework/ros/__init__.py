"""ROS: PointCloud2 clouds from bags (no ROS needed) and the ROS 2 grasp node.

Nothing in the kernel imports this package; the CLI imports its modules inside the
commands that need them (``mantra grasp synthesize --bag``, ``mantra ros grasp-server``):

- :mod:`mantra.ros.pointcloud2`: ``sensor_msgs/PointCloud2`` -> ``(n, 3)`` points (numpy
  only; takes the messages of rosbags and of rclpy alike);
- :mod:`mantra.ros.bag`: one PointCloud2 from a ROS 1 or ROS 2 bag through the pure-Python
  ``rosbags`` (``pip install 'mantra[rosbag]'``);
- :mod:`mantra.ros.grasp_server`: the rclpy node (``pip install 'mantra[ros]'``,
  ``docs/ros2.md``).
"""
