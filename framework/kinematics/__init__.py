"""Kinematics kernel (thesis chapter 4): URDF parsing, batched FK/Jacobians, IK, arms.

Numpy only at import time; pybullet/pybullet_data/trimesh are imported lazily where needed.
"""

from mantra.kinematics.tree import KinematicTree, matrices_to_poses, matrix_to_quaternion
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
    "Geometry", "Joint", "KinematicTree", "Link", "URDFModel", "matrices_to_poses",
    "matrix_to_quaternion", "parse_urdf", "parse_urdf_string", "resolve_package_uri",
    "write_urdf",
]
