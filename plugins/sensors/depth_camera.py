"""Simulated pinhole depth camera with the noise model of eq. 5.26 (thesis section 5.6).

Depth is rendered by ray casting the scene's triangle meshes with
``open3d.t.geometry.RaycastingScene``: any backend works through its ``scene_meshes()``
(or a plain list of ``(vertices, triangles)``). PyBullet's TINY renderer is an option
for the ``pybullet`` backend, through the backend's public ``render_depth`` hook. Noise (Johns et al. 2016, eq. 5.26)::

    z~(u, v) = z(u + N(0, sigma_p^2), v + N(0, sigma_p^2)) + N(0, sigma_d^2)

with sigma_p = 1 px and sigma_d = 1 mm. The shifted depth is read bilinearly where the
four neighbouring pixels are valid and within ``depth_discontinuity`` of each other,
and from the nearest pixel otherwise, so a shift never invents "flying pixels" half way
between an object and the background (eq. 5.26 does not say how fractional shifts are
read; bilinear keeps the lateral noise exactly sigma_p on smooth surfaces).

The thesis protocol (5.6.1) stitches 4 fixed views around the object
(:func:`mantra.vision.camera.thesis_views`) and removes the table before computing features.
"""

from __future__ import annotations

from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import Field, field_validator
from scipy.spatial.transform import Rotation

from mantra import Params, hookimpl
from mantra.errors import ValidationError
from mantra.geometry.open3d_lib import open3d
from mantra.geometry.se3 import transform_points
from mantra.interfaces.backend import finite_pose
from mantra.interfaces.sensor import BaseSensor, DepthImage, PointCloud
from mantra.vision.camera import look_at

Mesh = tuple[np.ndarray, np.ndarray]


def _meshes_of(source: Any) -> list[Mesh]:
    if hasattr(source, "scene_meshes"):
        return list(source.scene_meshes())
    if isinstance(source, (list, tuple)):
        return list(source)
    raise ValidationError(
        f"the depth camera observes a backend (with scene_meshes()) or a list of "
        f"(vertices, triangles) meshes; got {type(source).__name__}"
    )


class DepthCamera(BaseSensor):
    """Pinhole depth camera: render, add eq. 5.26 noise, back-project, stitch views.

    Parameters
    ----------
    width, height : int, default 640, 480
    fx, fy : float, default 525.0
        Focal lengths (px) (a Kinect-like sensor).
    cx, cy : float, optional
        Principal point (px); default the image centre ``((w - 1) / 2, (h - 1) / 2)``.
    pose : list of 7 floats
        Default camera-to-world pose (OpenCV camera frame), used when none is given.
    near, far : float, default 0.05, 3.0
        Depth range (m); returns outside are invalid (NaN).
    noise : bool, default True
        Apply eq. 5.26.
    sigma_p : float, default 1.0
        Lateral shift standard deviation (px).
    sigma_d : float, default 0.001
        Depth standard deviation (m).
    depth_discontinuity : float, default 0.01
        Neighbours further apart than this (m) are not interpolated across.
    remove_table : bool, default True
        Drop points with ``z < table_height + table_margin`` from point clouds.
    table_height, table_margin : float, default 0.0, 0.005
        The margin is 5 sigma_d, so noisy table points are removed too.
    renderer : {"raycast", "pybullet"}, default "raycast"
        ``pybullet`` uses ``getCameraImage`` with the TINY renderer (pybullet backend only).
    workspace_center, workspace_radius : [x, y] and float, default [0, 0] and 0.25
        Point clouds keep points within this horizontal distance (m) of the centre
        (``None``: no crop). Far table points seen at grazing angles move up by the
        depth gradient times the lateral shift, so table removal alone leaves them.
    """

    requires_packages: ClassVar[tuple[str, ...]] = ("open3d",)  # the default raycast renderer

    name: ClassVar[str] = "depth_camera"

    class Params(Params):
        width: int = Field(640, ge=1, le=8192)
        height: int = Field(480, ge=1, le=8192)
        fx: float = Field(525.0, gt=0)
        fy: float = Field(525.0, gt=0)
        cx: float | None = None
        cy: float | None = None
        pose: list[float] = Field(
            default_factory=lambda: [float(x) for x in look_at([0.5, 0, 0.35], [0, 0, 0])]
        )
        near: float = Field(0.05, gt=0)
        far: float = Field(3.0, gt=0)
        noise: bool = True
        sigma_p: float = Field(1.0, ge=0)
        sigma_d: float = Field(0.001, ge=0)
        depth_discontinuity: float = Field(0.01, gt=0)
        remove_table: bool = True
        table_height: float = 0.0
        table_margin: float = Field(0.005, ge=0)
        renderer: Literal["raycast", "pybullet"] = "raycast"
        workspace_center: list[float] = Field(default_factory=lambda: [0.0, 0.0])
        workspace_radius: float | None = Field(0.25, gt=0)

        @field_validator("pose")
        @classmethod
        def _pose(cls, v: list[float]) -> list[float]:
            a = np.asarray(v, dtype=float)
            if a.shape != (7,) or not np.all(np.isfinite(a)) or np.linalg.norm(a[3:]) < 1e-9:
                raise ValueError("pose must be 7 finite numbers [tx, ty, tz, qx, qy, qz, qw]")
            return [float(x) for x in v]

    # -- intrinsics -----------------------------------------------------------------

    @property
    def K(self) -> np.ndarray:
        """Intrinsic matrix (3, 3)."""
        p = self.params
        cx = (p.width - 1) / 2.0 if p.cx is None else p.cx
        cy = (p.height - 1) / 2.0 if p.cy is None else p.cy
        return np.array([[p.fx, 0.0, cx], [0.0, p.fy, cy], [0.0, 0.0, 1.0]])

    def _pose(self, pose: Any) -> np.ndarray:
        return finite_pose(self.params.pose if pose is None else pose, "camera pose")

    def _rays_cam(self) -> np.ndarray:
        """Ray directions ``(h, w, 3)`` in the camera frame with unit z (so the ray
        parameter t is the depth z); computed once (params are frozen)."""
        rays = getattr(self, "_rays_cache", None)
        if rays is None:
            p, K = self.params, self.K
            u, v = np.meshgrid(np.arange(p.width), np.arange(p.height))
            rays = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1],
                             np.ones_like(u, dtype=float)], axis=-1)
            rays.setflags(write=False)
            self._rays_cache = rays
        return rays

    # -- rendering ------------------------------------------------------------------

    def render_depth(self, source: Any, pose: Any = None) -> np.ndarray:
        """Noise-free depth image ``(height, width)`` (m, NaN = no return).

        Raises
        ------
        ValidationError
            If the camera is inside an object of the scene.
        """
        T = self._pose(pose)
        if self.params.renderer == "pybullet":
            return self._render_pybullet(source, T)
        o3d = open3d("depth rendering (renderer='raycast'; renderer='pybullet' needs no open3d)")
        meshes = _meshes_of(source)
        scene = o3d.t.geometry.RaycastingScene()
        for V, F in meshes:
            scene.add_triangles(o3d.core.Tensor(np.asarray(V, dtype=np.float32)),
                                o3d.core.Tensor(np.asarray(F, dtype=np.uint32)))
        occ = scene.compute_occupancy(
            o3d.core.Tensor(T[None, :3].astype(np.float32)), nsamples=5
        ).numpy()
        if meshes and occ[0] > 0.5:
            raise ValidationError(
                f"the camera at {np.round(T[:3], 4).tolist()} is inside an object of the "
                "scene; move it outside (e.g. further from the object)"
            )
        R = Rotation.from_quat(T[3:]).as_matrix().astype(np.float32)
        d = self._rays_cam().astype(np.float32) @ R.T
        rays = np.empty(d.shape[:2] + (6,), dtype=np.float32)
        rays[..., :3] = T[:3]
        rays[..., 3:] = d
        hit = scene.cast_rays(o3d.core.Tensor(rays))
        z = hit["t_hit"].numpy().astype(float)
        return self._clip(z)

    def _clip(self, z: np.ndarray) -> np.ndarray:
        z = np.where(np.isfinite(z) & (z >= self.params.near) & (z <= self.params.far), z, np.nan)
        return z

    def _render_pybullet(self, source: Any, T: np.ndarray) -> np.ndarray:
        """Depth from the engine's own renderer (the backend's public ``render_depth``
        hook; PyBullet's TINY renderer)."""
        if getattr(source, "name", "") != "pybullet" or not hasattr(source, "render_depth"):
            raise ValidationError("renderer 'pybullet' needs the pybullet backend as source")
        p = self.params
        z = source.render_depth(self.K, p.width, p.height, T, p.near, p.far)
        return self._clip(np.asarray(z, dtype=float))

    # -- noise (eq. 5.26) -----------------------------------------------------------

    def add_noise(self, depth: np.ndarray, rng: Any = None) -> np.ndarray:
        """Apply eq. 5.26 to a depth image ``(h, w)``; ``rng`` seeds the generator."""
        g = np.random.default_rng(rng)
        z = np.asarray(depth, dtype=float)
        if z.ndim != 2:
            raise ValidationError(f"depth must be an image of shape (h, w); got {z.shape}")
        h, w = z.shape
        sp, sd = self.params.sigma_p, self.params.sigma_d
        v, u = np.meshgrid(np.arange(h, dtype=float), np.arange(w, dtype=float), indexing="ij")
        us = np.clip(u + g.normal(0.0, sp, z.shape), 0, w - 1) if sp > 0 else u
        vs = np.clip(v + g.normal(0.0, sp, z.shape), 0, h - 1) if sp > 0 else v
        u0 = np.minimum(np.floor(us).astype(int), w - 2) if w > 1 else np.zeros_like(us, int)
        v0 = np.minimum(np.floor(vs).astype(int), h - 2) if h > 1 else np.zeros_like(vs, int)
        u1, v1 = np.minimum(u0 + 1, w - 1), np.minimum(v0 + 1, h - 1)
        a, b = us - u0, vs - v0
        z00, z01, z10, z11 = z[v0, u0], z[v0, u1], z[v1, u0], z[v1, u1]
        quad = np.stack([z00, z01, z10, z11])
        with np.errstate(invalid="ignore"):
            smooth = np.all(np.isfinite(quad), axis=0) & (
                np.max(quad, axis=0) - np.min(quad, axis=0) <= self.params.depth_discontinuity
            )
        bil = (1 - b) * ((1 - a) * z00 + a * z01) + b * ((1 - a) * z10 + a * z11)
        nearest = z[np.clip(np.rint(vs).astype(int), 0, h - 1), np.clip(np.rint(us).astype(int), 0, w - 1)]
        out = np.where(smooth, bil, nearest)
        if sd > 0:
            out = out + g.normal(0.0, sd, z.shape)
        return out

    # -- point clouds ---------------------------------------------------------------

    def back_project(self, depth: np.ndarray, pose: Any = None) -> np.ndarray:
        """World points ``(n, 3)`` of the valid pixels of ``depth`` ``(h, w)``."""
        z = np.asarray(depth, dtype=float)
        if z.shape != (self.params.height, self.params.width):
            raise ValidationError(
                f"depth must have shape ({self.params.height}, {self.params.width}); got {z.shape}"
            )
        ok = np.isfinite(z)
        pts = self._rays_cam()[ok] * z[ok][:, None]
        return transform_points(self._pose(pose), pts)

    def _filter(self, pts: np.ndarray) -> np.ndarray:
        p = self.params
        if p.remove_table and len(pts):
            pts = pts[pts[:, 2] >= p.table_height + p.table_margin]
        if p.workspace_radius is not None and len(pts):
            c = np.asarray(p.workspace_center, dtype=float)[:2]
            pts = pts[np.linalg.norm(pts[:, :2] - c, axis=1) <= p.workspace_radius]
        return pts

    def capture_depth(self, source: Any, pose: Any = None, rng: Any = None) -> DepthImage:
        """Render one (noisy, if ``noise``) depth image."""
        T = self._pose(pose)
        z = self.render_depth(source, T)
        if self.params.noise:
            z = self.add_noise(z, rng)
        return DepthImage(z, self.K, T)

    def observe(self, source: Any, rng: Any = None, poses: Any = None) -> PointCloud:
        """Point cloud of ``source`` seen from ``poses`` ``(n_views, 7)`` (default: the
        camera's own pose), stitched in the world frame, table removed.

        ``rng`` (seed or Generator) drives the noise; each view draws from it in turn.
        """
        g = np.random.default_rng(rng)
        P = np.asarray(self.params.pose if poses is None else poses, dtype=float)
        P = P.reshape(-1, 7)
        meshes = _meshes_of(source) if self.params.renderer == "raycast" else source
        clouds, idx = [], []
        for i, T in enumerate(P):
            img = self.capture_depth(meshes, T, g)
            pts = self._filter(self.back_project(img.depth, T))
            clouds.append(pts)
            idx.append(np.full(len(pts), i))
        return PointCloud(np.concatenate(clouds) if clouds else np.zeros((0, 3)),
                          np.concatenate(idx) if idx else np.zeros(0, int), P[:, :3].copy())


@hookimpl
def mantra_register(registry):
    registry.add("sensor", DepthCamera)
