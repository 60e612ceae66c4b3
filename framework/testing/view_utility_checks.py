"""Conformance checks for ``view_utility`` components (registered for kind ``view_utility``).

Each check builds a small synthetic scene (:func:`synthetic_scene`): a 6 cm box on a
table seen by two depth-camera views of its front half, integrated into an occupancy map at
5 mm, the 34-view set around it, and a context with a region, planned contacts and a
swept trajectory, so every utility finds what it requires.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from mantra.errors import ValidationError
from mantra.interfaces.view_utility import (
    CameraIntrinsics,
    GraspContacts,
    ViewContext,
)
from mantra.testing.checks import assert_raises, register_check


def box_scan(pose: np.ndarray, intrinsics: CameraIntrinsics, half: float = 0.03,
             center: Any = (0.0, 0.0, 0.03), stride: int = 4, table: bool = True
             ) -> np.ndarray:
    """End points ``(n, 3)`` of the rays of a camera at ``pose`` hitting an axis-aligned
    box (half side ``half``) and the table plane ``z = 0`` (slab-method ray casting)."""
    from scipy.spatial.transform import Rotation

    d = intrinsics.ray_directions(stride) @ Rotation.from_quat(pose[3:]).as_matrix().T
    o = pose[:3]
    c = np.asarray(center, dtype=float)
    lo, hi = c - half, c + half
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - o) / d, (hi - o) / d
    tn = np.nanmax(np.minimum(t1, t2), axis=1)
    tf = np.nanmin(np.maximum(t1, t2), axis=1)
    t_box = np.where((tn <= tf) & (tf > 0), np.maximum(tn, 0), np.inf)
    with np.errstate(divide="ignore"):
        t_tab = np.where(d[:, 2] < 0, -o[2] / d[:, 2], np.inf) if table else np.inf
    t = np.minimum(t_box, t_tab)
    t = np.where(t <= intrinsics.far, t, np.nan)
    P = o + d * t[:, None]
    return P[np.isfinite(P).all(axis=1)]


@lru_cache(maxsize=4)
def _scene(voxel_size: float) -> tuple[Any, ...]:
    from mantra.vision.camera import look_at
    from mantra.vision.occupancy import OccupancyMap
    from mantra.vision.views import ViewSet

    intr = CameraIntrinsics(width=160, height=120, fx=400.0, fy=400.0, cx=79.5, cy=59.5,
                            near=0.05, far=1.5)
    center = np.array([0.0, 0.0, 0.03])
    front = look_at([0.45, 0.0, 0.25], center)
    m = OccupancyMap(voxel_size)
    scans = []
    for az in (-0.4, 0.4):  # two views of the front half, 23 degrees either side
        pose = look_at([0.45 * np.cos(az), 0.45 * np.sin(az), 0.25], center)
        scans.append(box_scan(pose, intr, stride=1))
        m.insert_cloud(scans[-1], pose[:3], max_range=1.5)
    scan = np.concatenate(scans)
    views = ViewSet.thesis(center, intrinsics=intr)
    obj = scan[scan[:, 2] > 0.002]  # Lambda_object: the bounding box of the object cloud
    region = np.stack([obj.min(axis=0), obj.max(axis=0)])
    grasp = GraspContacts(points=np.array([[0.03, 0.0, 0.03], [-0.03, 0.0, 0.03]]),
                          normals=np.array([[1.0, 0, 0], [-1.0, 0, 0]]),
                          weights=np.array([0.5, 0.5]),
                          link_normals=np.array([[-1.0, 0, 0], [1.0, 0, 0]]))
    traj = np.linspace([0.025, 0.0, 0.2], [0.025, 0.0, 0.01], 40)
    return m, views, region, grasp, traj, front


def synthetic_scene(voxel_size: float = 0.005) -> tuple[ViewContext, np.ndarray]:
    """``(context, views (34, 7))`` of the synthetic half-observed box scene; its region is the
    bounding box of the object points, as in section 6.1.3."""
    m, views, region, grasp, traj, front = _scene(voxel_size)
    ctx = ViewContext(occupancy=m, intrinsics=views.intrinsics, region=region, grasp=grasp,
                      trajectory=traj, views_taken=front[None])
    return ctx, views.poses




@register_check("view_utility")
def check_score_shape_and_finite(cls: Any) -> None:
    """``score(views (V, 7), context)`` returns finite ``(V,)``; one pose gives ``(1,)``."""
    ctx, views = synthetic_scene()
    s = cls().score(views, ctx)
    assert isinstance(s, np.ndarray) and s.shape == (len(views),), getattr(s, "shape", s)
    assert np.isfinite(s).all(), s
    one = cls().score(views[0], ctx)
    assert one.shape == (1,), one.shape


@register_check("view_utility")
def check_score_deterministic(cls: Any) -> None:
    """Two fresh components with the same parameters give the same scores."""
    ctx, views = synthetic_scene()
    a, b = cls().score(views, ctx), cls().score(views, ctx)
    np.testing.assert_array_equal(a, b)


@register_check("view_utility")
def check_score_is_per_view(cls: Any) -> None:
    """Scoring a subset of views gives those views' scores (no cross-talk in the batch),
    unless the utility is random (the subset draws fresh numbers)."""
    if cls.name == "random":
        return
    ctx, views = synthetic_scene()
    full = cls().score(views, ctx)
    idx = np.array([5, 0, 20])
    np.testing.assert_allclose(cls().score(views[idx], ctx), full[idx], rtol=1e-9, atol=1e-12)


@register_check("view_utility")
def check_rejects_bad_views(cls: Any) -> None:
    """Wrong shapes and NaN poses raise ValidationError."""
    ctx, views = synthetic_scene()
    obj = cls()
    assert_raises(ValidationError, lambda: obj.score(views[:, :6], ctx), "views of shape (V, 6)")
    bad = views.copy()
    bad[1, 2] = np.nan
    assert_raises(ValidationError, lambda: obj.score(bad, ctx), "a NaN view")
    assert_raises(ValidationError, lambda: obj.score(views, {"map": None}), "a dict as context")


@register_check("view_utility")
def check_rejects_missing_requirements(cls: Any) -> None:
    """A context without what the utility requires raises ValidationError naming it."""
    from dataclasses import replace

    from mantra.vision.occupancy import OccupancyMap

    ctx, views = synthetic_scene()
    for need in cls.requires:
        bad = replace(ctx, **{need: None})
        try:
            cls().score(views, bad)
        except ValidationError as exc:
            assert need in str(exc), str(exc)
        else:
            raise AssertionError(f"a context without {need} was accepted")
    if "occupancy" in cls.requires:
        assert_raises(ValidationError, lambda: cls().score(views, replace(ctx, occupancy=OccupancyMap())),
                "an empty occupancy map")
