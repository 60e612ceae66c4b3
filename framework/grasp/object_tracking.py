"""Tracking a moving object from its depth clouds alone (thesis section 5.8).

Section 5.8 grasps an object "manually relocated by a human" with an approach "not
relying on external pose estimation algorithms". To execute a grasp on an object that is
still moving, the hand must follow it; :class:`CloudTracker` estimates the object's motion
from the processed clouds of the same depth stream the synthesiser reads, and nothing
else: every frame is aligned to the *reference* cloud (the one the grasp was planned on)
by a planar ICP that matches the observed points to the reference (the first frame
started as :func:`mantra.grasp.online.estimate_planar_motion` does, from the centroids;
the others from the prediction), and the velocity
is the least-squares slope of the reference centroid's tracked positions over the last
``window`` frames. :meth:`CloudTracker.predict` extrapolates at constant velocity to any
time, e.g. the contact time of the reach (beyond the thesis, which does not say how its
robot executed on a moving object).

During the reach the hand enters the camera's view. :func:`remove_hand_points` drops the
points within ``radius`` of the hand's link surfaces at the hand's own (proprioceptive)
posture, a robot self-filter; a frame that still keeps fewer than ``min_fraction`` of the
reference's points (the hand hides the object) is not used, and the prediction runs on
from the last good frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from mantra.errors import ValidationError
from mantra.geometry import se3
from mantra.geometry.hand_surface import link_extreme_surface, world_link_poses
from mantra.grasp.online import estimate_planar_motion


def remove_hand_points(points: np.ndarray, hand: Any, wrist_pose: Any, joints: Any,
                       radius: float = 0.01, n_per_link: int = 1024) -> np.ndarray:
    """The points of ``points`` farther than ``radius`` from the hand's link surfaces.

    Parameters
    ----------
    points : array of shape (N, 3)
        World-frame cloud.
    hand : URDFHand
    wrist_pose : array of shape (7,)
    joints : array of shape (n_joints,)
    radius : float, default 0.01
        Points closer than this (m) to a surface sample of a link are the hand's.
    n_per_link : int, default 1024
        Surface samples per link (plus each link's hull vertices).

    Returns
    -------
    array of shape (M, 3), M <= N
    """
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    if not len(P):
        return P
    surf = link_extreme_surface(hand, n_per_link=n_per_link)
    poses = world_link_poses(hand, np.asarray(wrist_pose, dtype=float).reshape(1, 7),
                             np.asarray(joints, dtype=float).reshape(1, -1))
    H = surf.world_points(poses)[0]
    d, _ = cKDTree(H).query(P, distance_upper_bound=radius)
    return P[~np.isfinite(d)]


@dataclass
class TrackedFrame:
    """One frame the tracker used: time (s), motion from the reference ``(7,)``, the
    reference centroid moved by it ``(3,)`` and the number of points."""

    t: float
    motion: np.ndarray
    centroid: np.ndarray
    n_points: int


@dataclass
class CloudTracker:
    """Planar rigid motion of an object sliding on the table, from its clouds alone.

    Parameters
    ----------
    reference : array of shape (M, 3)
        The processed cloud the grasp was planned on (the synthesiser's object model).
    t_reference : float
        When it was captured (s, any clock shared with :meth:`observe`).
    window : int, default 8
        Frames in the velocity fit (8 frames: 0.27 s at 30 Hz).
    min_fraction : float, default 0.25
        A frame with fewer than this fraction of the reference's points is not used.
    gate : float, default 0.02
        Only points within this distance (m) of the reference cloud moved to the
        predicted pose are aligned (the rest: hand or clutter the self-filter missed).

    Attributes
    ----------
    frames : list of TrackedFrame
        The reference at ``t_reference`` first, then every frame used.
    n_rejected : int
        Frames not used (too few points).
    """

    reference: np.ndarray
    t_reference: float
    window: int = 8
    min_fraction: float = 0.25
    gate: float = 0.02
    frames: list[TrackedFrame] = field(default_factory=list)
    n_rejected: int = 0

    def __post_init__(self) -> None:
        R = np.asarray(self.reference, dtype=float)
        if R.ndim != 2 or R.shape[1] != 3 or len(R) < 3 or not np.all(np.isfinite(R)):
            raise ValidationError(f"the tracker's reference must be a finite (M >= 3, 3) "
                                  f"cloud; got shape {R.shape}")
        if self.window < 2:
            raise ValidationError(f"window must be >= 2 frames (a velocity needs two); "
                                  f"got {self.window}")
        self.reference = R
        self._c_ref = R.mean(axis=0)
        self._tree: cKDTree | None = None
        self.frames = [TrackedFrame(float(self.t_reference), se3.identity(),
                                    self._c_ref.copy(), len(R))]

    def observe(self, points: Any, t: float) -> bool:
        """Use the processed cloud ``(N, 3)`` captured at time ``t``; ``False`` if it was
        rejected (fewer than ``min_fraction`` of the reference's points after gating)."""
        P = np.asarray(points, dtype=float).reshape(-1, 3)
        need = self.min_fraction * len(self.reference)
        if len(P) >= need:
            # gate: keep the points near the reference where it is predicted to be
            pred = se3.transform_points(self.predict(t), self.reference)
            d, _ = cKDTree(pred).query(P, distance_upper_bound=self.gate)
            P = P[np.isfinite(d)]
        if len(P) < need:
            self.n_rejected += 1
            return False
        T = self._align(P, self.predict(t) if len(self.frames) > 1 else
                        estimate_planar_motion(self.reference, P))
        c = se3.transform_points(T, self._c_ref[None])[0]
        self.frames.append(TrackedFrame(float(t), T, c, len(P)))
        return True

    def _align(self, P: np.ndarray, guess: np.ndarray, n_iter: int = 15) -> np.ndarray:
        """Planar ICP of the observed points ``P`` ``(N, 3)`` onto the reference, from the
        motion ``guess`` ``(7,)``: each *observed* point is matched to its nearest
        reference point (an observation the hand partly hides is a subset of the object,
        so this direction is not biased by what is hidden, as reference-to-observation
        matching would be), then a yaw about z and an xy-translation by 2-D Kabsch."""
        if self._tree is None:
            self._tree = cKDTree(self.reference)
        T = np.asarray(guess, dtype=float).copy()
        for _ in range(n_iter):
            d, j = self._tree.query(se3.transform_points(se3.inverse(T), P))
            keep = d <= max(3.0 * float(np.median(d)), 1e-3)
            A, B = self.reference[j[keep], :2], P[keep, :2]
            ca, cb = A.mean(axis=0), B.mean(axis=0)
            H = (A - ca).T @ (B - cb)
            yaw = float(np.arctan2(H[0, 1] - H[1, 0], H[0, 0] + H[1, 1]))
            c, s_ = np.cos(yaw), np.sin(yaw)
            p = cb - np.array([[c, -s_], [s_, c]]) @ ca
            T = np.array([p[0], p[1], 0.0, 0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])
        return T

    @property
    def velocity(self) -> np.ndarray:
        """``(3,)`` m/s of the reference centroid: the least-squares slope over the last
        ``window`` used frames (zero with one frame); z is 0 (the object slides)."""
        F = sorted(self.frames, key=lambda f: f.t)[-self.window:]
        if len(F) < 2:
            return np.zeros(3)
        t = np.array([f.t for f in F])
        C = np.array([f.centroid for f in F])
        tc = t - t.mean()
        den = float(tc @ tc)
        if den <= 0:
            return np.zeros(3)
        v = tc @ (C - C.mean(axis=0)) / den
        v[2] = 0.0
        return v

    def predict(self, t: float) -> np.ndarray:
        """World-frame motion ``(7,)`` from the reference to time ``t``: the last used
        frame's, translated at constant :attr:`velocity`."""
        last = max(self.frames, key=lambda f: f.t)
        shift = self.velocity * (float(t) - last.t)
        return se3.compose(np.r_[shift, 0.0, 0.0, 0.0, 1.0], last.motion)

    def predicted_centroid(self, t: float) -> np.ndarray:
        """Where the reference centroid ``(3,)`` is predicted at time ``t``."""
        return se3.transform_points(self.predict(t), self._c_ref[None])[0]
