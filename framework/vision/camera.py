"""Camera placement: where a camera is and what it looks at.

``look_at`` builds a camera-to-world pose in OpenCV's camera frame; ``thesis_views`` is the
fixed 4-view sensing setup of the grasping protocol (thesis section 5.6.1). The view set
of active vision (section 6.2.1) builds on these.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from mantra.errors import ValidationError


def look_at(eye: Any, target: Any, up: Any = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Camera-to-world pose (7,) of a camera at ``eye`` looking at ``target``.

    The camera frame is OpenCV's: z along the line of sight, x to the right, y down.
    """
    e, t, u = (np.asarray(v, dtype=float).reshape(3) for v in (eye, target, up))
    f = t - e
    if np.linalg.norm(f) < 1e-9:
        raise ValidationError("look_at: eye and target coincide")
    f /= np.linalg.norm(f)
    r = np.cross(f, u)
    if np.linalg.norm(r) < 1e-6:  # looking along 'up': pick another up
        r = np.cross(f, [1.0, 0.0, 0.0] if abs(f[0]) < 0.9 else [0.0, 1.0, 0.0])
    r /= np.linalg.norm(r)
    d = np.cross(f, r)
    R = np.stack([r, d, f], axis=1)
    return np.concatenate([e, Rotation.from_matrix(R).as_quat()])


def thesis_views(center: Any = (0.0, 0.0, 0.0), distance: float = 0.5,
                 height: float = 0.35, n_views: int = 4) -> np.ndarray:
    """Poses ``(n_views, 7)`` of cameras evenly spaced around ``center`` (thesis 5.6.1:
    4 fixed views), ``distance`` m away horizontally and ``height`` m above it, looking
    at it."""
    c = np.asarray(center, dtype=float).reshape(3)
    if not (distance > 0 and n_views >= 1):
        raise ValidationError(f"distance must be > 0 and n_views >= 1; got {distance}, {n_views}")
    ang = 2 * np.pi * np.arange(n_views) / n_views
    eyes = c + np.stack([distance * np.cos(ang), distance * np.sin(ang),
                         np.full(n_views, height)], axis=1)
    return np.stack([look_at(e, c) for e in eyes])
