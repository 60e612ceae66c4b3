"""Kinematics kernel (thesis chapter 4): URDF parsing, batched FK/Jacobians, IK, arms.

Imports only kinematics, geometry (its SO(3)/SE(3) maths), errors and component. Besides
the tree, IK and arms: :mod:`~mantra.kinematics.urdf_geometry` (link meshes for engines and
cameras) and :mod:`~mantra.kinematics.link_surface` (surface samples of collision elements).

Numpy only at import time; pybullet/pybullet_data/trimesh are imported lazily where needed.

Example::

    from mantra.kinematics import Arm, KinematicTree, parse_urdf

    tree = KinematicTree(parse_urdf("hand.urdf"))      # KinematicsError on a bad file
    poses = tree.forward_kinematics(q)                 # (B, n_joints) -> (B, n_links, 7)
    J = tree.jacobian(q, "index_distal")               # (B, 6, n_joints)

    arm = Arm.from_pybullet_data("kuka_iiwa", mount=flange_to_wrist)
    res = arm.inverse_kinematics(wrist_poses)          # batched Alg. 4: res.q, res.success
    ok = arm.trajectories_reachable(trajectories)      # (B, n_waypoints, 7) -> (B,) bool
"""

from mantra.kinematics.arm import Arm, TrajectoryReachability
from mantra.kinematics.ik import IKResult, solve_ik
from mantra.kinematics.tree import KinematicTree
from mantra.kinematics.urdf import (
    Geometry,
    Joint,
    Link,
    URDFModel,
    parse_urdf,
    parse_urdf_string,
    resolve_package_uri,
    write_urdf,
)

__all__ = [
    "Arm", "Geometry", "IKResult", "Joint", "KinematicTree", "Link", "TrajectoryReachability",
    "URDFModel", "parse_urdf", "parse_urdf_string",
    "resolve_package_uri", "solve_ik", "write_urdf",
]
