"""The view set Xi of active vision (thesis sections 6.1.1 and 6.2.1).

The thesis uses "thirty-four roughly evenly spaced locations on two concentric view
hemispheres pointing at the centre of the workspace" and does not give the radii or the
layout. We place 17 views on each hemisphere by an equal-area Fibonacci (golden-angle)
lattice over the band of elevations ``[min_elevation, max_elevation]`` (default 20-75
degrees above the table: lower views see little past the table, a view straight down
has an ill-defined image "up"), the outer shell rotated by half a golden step so the two
shells interleave. Radii default to 0.45 m and 0.60 m (a wrist camera at manipulation
distance; the PrimeSense Carmine's minimum range is about 0.35 m). Every view is a
camera-to-world pose ``(7,)`` from :func:`mantra.vision.camera.look_at` with the depth
camera's intrinsics; views may be added at run time (footnote 2 of section 6.2.1).
Views whose camera would sit inside the scene (meshes or occupied voxels) are rejected.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from mantra.errors import ValidationError
from mantra.geometry.open3d_lib import open3d
from mantra.interfaces.view_utility import CameraIntrinsics, validate_views
from mantra.vision.camera import look_at

GOLDEN_ANGLE = math.pi * (3.0 - math.sqrt(5.0))


def hemisphere_positions(n: int, radius: float, center: Any = (0.0, 0.0, 0.0),
                         min_elevation: float = 20.0, max_elevation: float = 75.0,
                         phase: float = 0.0) -> np.ndarray:
    """``n`` camera positions ``(n, 3)`` on an equal-area golden-angle lattice of the
    hemisphere band between the elevations (degrees) around ``center``."""
    if n < 1 or not radius > 0:
        raise ValidationError(f"need n >= 1 and radius > 0; got n={n}, radius={radius}")
    if not 0.0 <= min_elevation < max_elevation <= 90.0:
        raise ValidationError(f"need 0 <= min_elevation < max_elevation <= 90 degrees; got "
                              f"{min_elevation}, {max_elevation}")
    z0, z1 = math.sin(math.radians(min_elevation)), math.sin(math.radians(max_elevation))
    i = np.arange(n) + 0.5
    z = z0 + (z1 - z0) * i / n  # uniform in z = equal area on the sphere
    az = phase + GOLDEN_ANGLE * np.arange(n)
    r = np.sqrt(1.0 - z**2)
    c = np.asarray(center, dtype=float).reshape(3)
    return c + radius * np.stack([r * np.cos(az), r * np.sin(az), z], axis=1)


def _inside_meshes(points: np.ndarray, meshes: Sequence[tuple[np.ndarray, np.ndarray]]
                   ) -> np.ndarray:
    o3d = open3d("the occupancy test of views inside objects")
    tensor: Any = o3d.core.Tensor
    scene = o3d.t.geometry.RaycastingScene()
    for V, F in meshes:
        scene.add_triangles(tensor(np.asarray(V, dtype=np.float32)),
                            tensor(np.asarray(F, dtype=np.uint32)))
    occ = scene.compute_occupancy(tensor(points.astype(np.float32)), nsamples=5)
    return occ.numpy() > 0.5


def view_rays(views: Any, intrinsics: CameraIntrinsics, stride: int = 1) -> np.ndarray:
    """World-frame unit ray directions ``(V, R, 3)`` of the cameras at ``views``
    ``(V, 7)`` through every ``stride``-th pixel of ``intrinsics``."""
    from scipy.spatial.transform import Rotation

    X = validate_views(views)
    return np.einsum("vij,rj->vri", Rotation.from_quat(X[:, 3:]).as_matrix(),
                     intrinsics.ray_directions(stride))


class ViewSet:
    """The candidate camera poses Xi, pointing at a workspace centre.

    Parameters
    ----------
    poses : array-like of shape (N, 7)
        Camera-to-world poses (OpenCV camera frame).
    intrinsics : CameraIntrinsics
        The depth camera the views are taken with.
    center : array-like of shape (3,)
        The point the views look at.
    """

    def __init__(self, poses: Any, intrinsics: CameraIntrinsics | None = None,
                 center: Any = (0.0, 0.0, 0.0)) -> None:
        P = np.asarray(poses, dtype=float)
        self.poses = np.zeros((0, 7)) if P.size == 0 else validate_views(P)
        self.intrinsics = intrinsics or CameraIntrinsics()
        self.center = np.asarray(center, dtype=float).reshape(3)

    @classmethod
    def thesis(cls, center: Any = (0.0, 0.0, 0.0), radii: Sequence[float] = (0.45, 0.60),
               n_views: int = 34, intrinsics: CameraIntrinsics | None = None,
               min_elevation: float = 20.0, max_elevation: float = 75.0) -> ViewSet:
        """The 34 views of section 6.2.1: ``n_views`` split evenly over the hemispheres
        of ``radii`` around ``center`` (see the module docstring for the layout)."""
        radii = [float(r) for r in radii]
        if len(radii) < 1 or n_views < len(radii):
            raise ValidationError(f"need at least one view per radius; got n_views={n_views}, "
                                  f"radii={radii}")
        counts = [n_views // len(radii) + (1 if i < n_views % len(radii) else 0)
                  for i in range(len(radii))]
        eyes = [hemisphere_positions(m, r, center, min_elevation, max_elevation,
                                     phase=0.5 * GOLDEN_ANGLE * i)
                for i, (m, r) in enumerate(zip(counts, radii, strict=True))]
        E = np.concatenate(eyes)
        return cls(np.stack([look_at(e, center) for e in E]), intrinsics, center)

    def __len__(self) -> int:
        return len(self.poses)

    def __getitem__(self, i: Any) -> np.ndarray:
        return self.poses[i]

    @property
    def positions(self) -> np.ndarray:
        """Camera centres ``(N, 3)``."""
        return self.poses[:, :3]

    def add(self, view: Any, *, meshes: Any = None, occupancy: Any = None) -> int:
        """Add a view at run time; returns its index.

        ``view`` is a pose ``(7,)`` or a camera position ``(3,)`` (then it looks at the
        centre). With ``meshes`` (list of ``(vertices, triangles)``) or an ``occupancy``
        map, a camera inside the scene's geometry raises :class:`ValidationError`.
        """
        v = np.asarray(view, dtype=float).reshape(-1)
        if v.shape == (3,):
            if not np.isfinite(v).all():
                raise ValidationError(f"a view position must be finite; got {v.tolist()}")
            v = look_at(v, self.center)
        pose = validate_views(v)
        keep, reasons = self._free(pose, meshes, occupancy)
        if not keep[0]:
            raise ValidationError(f"view at {np.round(pose[0, :3], 4).tolist()} rejected: "
                                  f"{reasons[0]}; move the camera out of the scene")
        self.poses = np.concatenate([self.poses, pose])
        return len(self.poses) - 1

    def _free(self, poses: np.ndarray, meshes: Any, occupancy: Any
              ) -> tuple[np.ndarray, list[str]]:
        eye = poses[:, :3]
        keep = np.ones(len(poses), bool)
        reasons = [""] * len(poses)
        if meshes is not None:
            ms = list(meshes.scene_meshes()) if hasattr(meshes, "scene_meshes") else list(meshes)
            if ms:
                inside = _inside_meshes(eye, ms)
                for i in np.nonzero(inside)[0]:
                    keep[i] = False
                    reasons[i] = "the camera is inside a mesh of the scene"
        if occupancy is not None and not occupancy.is_empty():
            lab = occupancy.labels(eye)
            for i in np.nonzero(lab == 1)[0]:
                if keep[i]:
                    keep[i] = False
                    reasons[i] = "the camera is in an occupied voxel of the occupancy map"
        return keep, reasons

    def filter_free(self, *, meshes: Any = None, occupancy: Any = None
                    ) -> tuple[ViewSet, list[tuple[int, str]]]:
        """The views whose camera is outside the scene's geometry, and the rejected
        ones as ``(index, reason)``."""
        keep, reasons = self._free(self.poses, meshes, occupancy)
        rejected = [(int(i), reasons[i]) for i in np.nonzero(~keep)[0]]
        return ViewSet(self.poses[keep], self.intrinsics, self.center), rejected

    def remaining(self, taken: Sequence[int]) -> np.ndarray:
        """Indices of the views not in ``taken`` (Xi - V)."""
        mask = np.ones(len(self), bool)
        mask[list(taken)] = False
        return np.nonzero(mask)[0]
