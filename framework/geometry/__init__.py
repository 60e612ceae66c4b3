"""Geometry: batched SE(3) maths and point-cloud features."""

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
