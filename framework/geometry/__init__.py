"""Geometry, the bottom layer: imports nothing of mantra but itself, errors and component.

Modules: :mod:`~mantra.geometry.so3` (quaternion kernels: products, matrices, tangent
charts), :mod:`~mantra.geometry.se3` (batched poses; re-exported here),
:mod:`~mantra.geometry.pointcloud` (the one cloud validator and loader, preprocessing),
:mod:`~mantra.geometry.features` (the object model O(v, r)),
:mod:`~mantra.geometry.primitives` (surface samples of boxes, spheres, cylinders),
:mod:`~mantra.geometry.hand_surface` (hand link surfaces and primitives in the world),
:mod:`~mantra.geometry.object_sdf` (depth inside an object cloud).
"""

from mantra.geometry.se3 import (
    compose,
    exp_map,
    from_matrix,
    identity,
    inverse,
    log_map,
    quat_angle,
    random_poses,
    relative,
    to_matrix,
    transform_points,
    validate_poses,
)

__all__ = [
    "compose",
    "exp_map",
    "from_matrix",
    "identity",
    "inverse",
    "log_map",
    "quat_angle",
    "random_poses",
    "relative",
    "to_matrix",
    "transform_points",
    "validate_poses",
]
