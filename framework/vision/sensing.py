"""Sensing a simulated scene: the stitched, cleaned point cloud of an object.

The grasping protocol (thesis section 5.6.1) senses a novel object with fixed depth
cameras around it (:func:`mantra.vision.camera.thesis_views`), with or without the noise
model of eq. 5.26, and removes the table before the object model is built. The camera is
a ``sensor`` component reached through the registry (``depth_camera`` by default).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra import registry
from mantra.geometry.pointcloud import remove_statistical_outliers
from mantra.interfaces.sensor import PointCloud
from mantra.vision.camera import thesis_views


def sense_object(backend: Any, object_id: int, *, noise: bool, rng: Any,
                 distance: float, height: float, n_views: int,
                 camera: str = "depth_camera") -> PointCloud:
    """Stitched point cloud of the scene from ``n_views`` cameras around the object,
    table removed (thesis 5.6.1), statistical outliers removed.

    The cloud keeps which camera saw each point (``view_index``, ``camera_positions``),
    so the object model orients every normal towards its camera
    (:func:`mantra.grasp.as_object_model`).

    Parameters
    ----------
    backend : SimulationBackend
        The scene (anything the ``depth_camera`` sensor observes).
    object_id : int
        The object the cameras look at (its pose centres the views and the crop).
    noise : bool
        Apply the lateral and depth noise of eq. 5.26.
    rng : int or numpy.random.Generator
        Drives the noise.
    distance, height : float
        Horizontal distance and height (m) of the cameras from the object.
    n_views : int
        Number of cameras, evenly spaced around the object.
    camera : str, default "depth_camera"
        The ``sensor`` plugin that captures each view (its ``observe(backend, rng, poses)``).

    Returns
    -------
    PointCloud
        ``points`` (N, 3), ``view_index`` (N,), ``camera_positions`` (n_views, 3).

    Notes
    -----
    With the lateral noise of eq. 5.26, table points seen at grazing angles are lifted
    above the table-removal margin and survive as a sparse halo around the object; the
    outlier filter (PCL's StatisticalOutlierRemoval) takes them out.
    """
    center = np.asarray(backend.get_object_pose(object_id), dtype=float)[:3]
    cam = registry.create("sensor", camera,
                          {"noise": bool(noise), "workspace_center": center.tolist()})
    views = thesis_views(center, distance=distance, height=height, n_views=n_views)
    pc = cam.observe(backend, rng, poses=views)
    P = np.asarray(pc.points, dtype=float)
    vi = np.asarray(pc.view_index)
    if len(P) > 50:
        keep = remove_statistical_outliers(P, k=20, std_ratio=2.0)
        P, vi = P[keep], vi[keep]
    return PointCloud(P, vi, np.asarray(pc.camera_positions, dtype=float))
