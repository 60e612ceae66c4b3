"""View utilities: score candidate camera views (thesis chapter 6, Alg. 9-13).

A ``view_utility`` component maps a batch of candidate camera poses ``(V, 7)`` and a
typed :class:`ViewContext` (the occupancy map, the grasp, the reach trajectory, the
views already taken, the camera's intrinsics) to one utility per view ``(V,)``; the
planner picks the arg-max over the views not yet taken (eq. 6.6, 6.14, 6.17).
"""

from __future__ import annotations

from abc import abstractmethod
from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from mantra.component import Component
from mantra.errors import ValidationError


@runtime_checkable
class OccupancyQueries(Protocol):
    """What a view utility reads from the occupancy map Lambda (section 6.1.1)."""

    voxel_size: float
    l_hit: float
    l_miss: float
    l_min: float
    l_max: float
    l_occ: float

    def log_odds(self, points: Any) -> np.ndarray: ...

    def is_empty(self) -> bool: ...


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of the depth camera (OpenCV convention, pixels).

    Attributes
    ----------
    width, height : int
    fx, fy, cx, cy : float
    near, far : float
        Depth range (m) the camera returns.
    """

    width: int = 640
    height: int = 480
    fx: float = 525.0
    fy: float = 525.0
    cx: float = 319.5
    cy: float = 239.5
    near: float = 0.05
    far: float = 3.0

    def __post_init__(self) -> None:
        if not (self.width >= 1 and self.height >= 1 and self.fx > 0 and self.fy > 0
                and 0 < self.near < self.far):
            raise ValidationError(
                f"camera intrinsics need width, height >= 1, fx, fy > 0 and 0 < near < far; "
                f"got {self}"
            )

    @classmethod
    def from_matrix(cls, K: Any, width: int, height: int, near: float = 0.05,
                    far: float = 3.0) -> CameraIntrinsics:
        """From a (3, 3) intrinsic matrix ``K`` (e.g. ``DepthCamera.K``)."""
        K = np.asarray(K, dtype=float)
        if K.shape != (3, 3):
            raise ValidationError(f"K must be a (3, 3) matrix; got shape {K.shape}")
        return cls(int(width), int(height), float(K[0, 0]), float(K[1, 1]), float(K[0, 2]),
                   float(K[1, 2]), float(near), float(far))

    def ray_directions(self, stride: int = 1) -> np.ndarray:
        """Unit ray directions ``(R, 3)`` in the camera frame through every ``stride``-th
        pixel centre (row-major), R = ceil(h / stride) * ceil(w / stride)."""
        if stride < 1:
            raise ValidationError(f"stride must be >= 1; got {stride}")
        u, v = np.meshgrid(np.arange(0, self.width, stride, dtype=float),
                           np.arange(0, self.height, stride, dtype=float))
        d = np.stack([(u - self.cx) / self.fx, (v - self.cy) / self.fy, np.ones_like(u)], -1)
        d = d.reshape(-1, 3)
        return d / np.linalg.norm(d, axis=1, keepdims=True)


@dataclass(frozen=True)
class GraspContacts:
    """The planned contacts Omega of the current best grasp (section 6.1.1).

    Attributes
    ----------
    points, normals : arrays of shape (M, 3)
        Contact locations p_i and outward object normals n_i.
    weights : array of shape (M,)
        Relevance w_i of each point to the grasp.
    link_normals : array of shape (R, 3)
        Normals f_r of the finger-link surfaces in contact, at the last step of the
        trajectory (eq. 6.4).
    """

    points: np.ndarray
    normals: np.ndarray
    weights: np.ndarray
    link_normals: np.ndarray


@dataclass(frozen=True)
class ViewContext:
    """Everything a view utility may use to score views.

    Attributes
    ----------
    occupancy : OccupancyQueries, optional
        The occupancy map Lambda (:class:`mantra.vision.occupancy.OccupancyMap`).
    intrinsics : CameraIntrinsics
        The depth camera whose views are scored.
    region : array of shape (2, 3), optional
        ``[min, max]`` corners of the voxels of interest (Lambda_object: the bounding
        box of the object cloud, section 6.1.3); default: the map's known extent.
    grasp : GraspContacts, optional
        Planned contacts (contact-based selection, eq. 6.2-6.6).
    trajectory : array of shape (T, 3), optional
        Points the hand sweeps along the reach trajectory (voxels Lambda_c, eq. 6.15-6.17).
    views_taken : array of shape (k, 7)
        Camera poses already visited (V).
    """

    occupancy: Any = None
    intrinsics: CameraIntrinsics = field(default_factory=CameraIntrinsics)
    region: np.ndarray | None = None
    grasp: GraspContacts | None = None
    trajectory: np.ndarray | None = None
    views_taken: np.ndarray = field(default_factory=lambda: np.zeros((0, 7)))


def validate_views(views: Any) -> np.ndarray:
    """Candidate camera poses as a finite float array ``(V, 7)`` with unit quaternions;
    one pose ``(7,)`` is promoted to ``(1, 7)``."""
    X = np.asarray(views, dtype=float)
    if X.ndim == 1 and X.shape == (7,):
        X = X[None]
    if X.ndim != 2 or X.shape[1] != 7:
        raise ValidationError(
            f"views must be camera poses of shape (V, 7) [tx, ty, tz, qx, qy, qz, qw]; got "
            f"shape {X.shape}"
        )
    if not np.isfinite(X).all():
        raise ValidationError(f"views contain NaN or inf (rows "
                              f"{np.nonzero(~np.isfinite(X).all(1))[0][:5].tolist()})")
    n = np.linalg.norm(X[:, 3:], axis=1)
    if np.any(n < 1e-9):
        raise ValidationError("a view has a zero quaternion; poses need a rotation")
    X = X.copy()
    X[:, 3:] /= n[:, None]
    return X


#: the roles a view utility can play in the active grasp loop (Alg. 9-13): ``contact``
#: picks grasp-planning views when a grasp with contacts is planned (Alg. 10, eq. 6.6),
#: ``information_gain`` when none is (Alg. 10, eq. 6.14), ``safety`` picks the views of
#: safety exploration (Alg. 12, eq. 6.17)
ROLES = ("contact", "information_gain", "safety")


class BaseViewUtility(Component):
    """Base of ``view_utility`` components.

    Subclasses implement :meth:`_score` on validated inputs; :meth:`score` validates the
    views and the context first.
    """

    kind: ClassVar[str] = "view_utility"
    #: what the utility needs in the context: any of "occupancy", "grasp", "trajectory"
    requires: ClassVar[tuple[str, ...]] = ()
    #: the phase of Alg. 9-13 the utility can fill (one of :data:`ROLES`; "" for none): an
    #: episode's ``utilities`` maps each role to a utility that declares it
    role: ClassVar[str] = ""

    def score(self, views: Any, context: ViewContext) -> np.ndarray:
        """Utility of each candidate view.

        Parameters
        ----------
        views : array-like of shape (V, 7)
            Candidate camera-to-world poses (OpenCV camera frame).
        context : ViewContext

        Returns
        -------
        array of shape (V,)
            Finite utilities; larger is better.
        """
        X = validate_views(views)
        if not isinstance(context, ViewContext):
            raise ValidationError(
                f"view utility {self.name!r} needs a ViewContext; got {type(context).__name__}"
            )
        for need in self.requires:
            if getattr(context, need) is None:
                raise ValidationError(
                    f"view utility {self.name!r} needs context.{need}; it is None"
                )
        if "occupancy" in self.requires and context.occupancy.is_empty():
            raise ValidationError(
                f"view utility {self.name!r} needs observations: the occupancy map is empty; "
                f"insert a scan first"
            )
        out = np.asarray(self._score(X, context), dtype=float)
        if out.shape != (len(X),):
            raise AssertionError(f"{type(self).__name__}._score returned shape {out.shape}, "
                                 f"expected ({len(X)},)")
        return out

    @abstractmethod
    def _score(self, views: np.ndarray, context: ViewContext) -> np.ndarray:
        """Utilities ``(V,)`` of validated views ``(V, 7)``."""
