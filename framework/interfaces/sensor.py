"""Sensors: produce observations (depth camera with noise model eq. 5.26, data glove)."""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from mantra.component import Component


class BaseSensor(Component):
    """Base of ``sensor`` components."""

    kind: ClassVar[str] = "sensor"

    @abstractmethod
    def observe(self, source: Any, rng: Any = None) -> Any:
        """Take one observation of ``source`` (a scene, a glove stream...)."""


@dataclass
class DepthImage:
    """One depth image.

    Attributes
    ----------
    depth : array of shape (height, width)
        Depth ``z`` along the optical axis (m); NaN where nothing was seen.
    K : array of shape (3, 3)
        Pinhole intrinsics ``[[fx, 0, cx], [0, fy, cy], [0, 0, 1]]``.
    pose : array of shape (7,)
        Camera-to-world pose; the camera frame is OpenCV's (x right, y down, z forward).
    """

    depth: np.ndarray
    K: np.ndarray
    pose: np.ndarray


@dataclass
class PointCloud:
    """Points in the world frame, possibly stitched from several views.

    Attributes
    ----------
    points : array of shape (n, 3)
    view_index : array of shape (n,)
        Which view (row of ``camera_positions``) saw each point.
    camera_positions : array of shape (n_views, 3)
        Optical centres, e.g. to orient normals towards the sensor.
    """

    points: np.ndarray
    view_index: np.ndarray
    camera_positions: np.ndarray

    def __len__(self) -> int:
        return len(self.points)
