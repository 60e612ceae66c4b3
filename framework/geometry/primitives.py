"""Surface samples of primitive shapes (box, sphere, cylinder, capsule) with outward normals.

Two uses, one implementation: the centred samplers (:func:`box_surface`,
:func:`sphere_surface`, :func:`cylinder_surface`) draw the collision elements of hand
links (:mod:`mantra.kinematics.link_surface`), and the object clouds (:func:`box_cloud`,
:func:`cylinder_cloud`, :func:`sphere_cloud`) are the same samples moved to stand on the
plane ``z = 0`` (a table) with their axis along ``z``, for the bundled demonstrations, the
tests and the benchmark. Samples are uniform by area with exact outward normals.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from mantra.errors import ValidationError


def _rng(rng: Any) -> np.random.Generator:
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


def box_surface(size: Any, n: int, rng: Any = None, bottom: bool = True,
                ) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points uniform on the surface of a box centred at the origin.

    Parameters
    ----------
    size : 3 floats
        Extents along x, y, z.
    bottom : bool
        Include the ``-z`` face (False: an open box, e.g. the face resting on a table).

    Returns
    -------
    points, normals : arrays of shape (n, 3)
    """
    s = np.asarray(size, dtype=float)
    g = _rng(rng)
    hx, hy, hz = s / 2.0
    # faces: axis = face // 2, sign + for even faces
    areas = np.array([hy * hz, hy * hz, hx * hz, hx * hz, hx * hy, hx * hy])
    faces = np.arange(6) if bottom else np.arange(5)
    face = faces[g.choice(len(faces), size=n, p=areas[faces] / areas[faces].sum())]
    u = g.uniform(-1.0, 1.0, size=(n, 3)) * s / 2.0
    axis = face // 2
    sign = np.where(face % 2 == 0, 1.0, -1.0)
    u[np.arange(n), axis] = sign * s[axis] / 2.0
    nrm = np.zeros((n, 3))
    nrm[np.arange(n), axis] = sign
    return u, nrm


def sphere_surface(radius: float, n: int, rng: Any = None) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points uniform on a sphere of ``radius`` centred at the origin, and normals."""
    g = _rng(rng)
    d = g.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return d * radius, d


def cylinder_surface(radius: float, length: float, n: int, rng: Any = None,
                     capsule: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points uniform on a closed cylinder along z centred at the origin.

    ``capsule=True``: the ends are hemispheres (centres at ``z = +-length / 2``) instead of
    flat discs.

    Returns
    -------
    points, normals : arrays of shape (n, 3)
    """
    g = _rng(rng)
    r = radius
    side = 2 * math.pi * r * length
    ends = 4 * math.pi * r * r if capsule else 2 * math.pi * r * r
    on_side = g.uniform(size=n) < side / (side + ends)
    pts, nrm = np.empty((n, 3)), np.empty((n, 3))
    k = int(on_side.sum())
    th = g.uniform(0, 2 * math.pi, size=k)
    nrm[on_side] = np.stack([np.cos(th), np.sin(th), np.zeros(k)], 1)
    pts[on_side] = nrm[on_side] * r
    pts[on_side, 2] = g.uniform(-length / 2, length / 2, size=k)
    m = n - k
    if capsule:  # two hemispheres
        p, d = sphere_surface(r, m, g)
        p[:, 2] += np.where(d[:, 2] >= 0, length / 2, -length / 2)
        pts[~on_side], nrm[~on_side] = p, d
    else:  # two flat caps, uniform on the disc
        rad = r * np.sqrt(g.uniform(size=m))
        th = g.uniform(0, 2 * math.pi, size=m)
        top = g.uniform(size=m) < 0.5
        pts[~on_side] = np.stack([rad * np.cos(th), rad * np.sin(th),
                                  np.where(top, length / 2, -length / 2)], 1)
        nrm[~on_side] = np.stack([np.zeros(m), np.zeros(m), np.where(top, 1.0, -1.0)], 1)
    return pts, nrm


# -- objects standing on the table ------------------------------------------------------


def box_cloud(size: Any = (0.05, 0.07, 0.12), n: int = 3000, rng: Any = 0,
              bottom: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Box of extents ``size`` (x, y, z), centred on the z axis, standing on ``z = 0``.

    Returns
    -------
    points, normals : arrays of shape (n, 3)
    """
    s = np.asarray(size, dtype=float)
    if s.shape != (3,) or np.any(s <= 0):
        raise ValidationError(f"box size must be 3 positive extents; got {size!r}")
    P, N = box_surface(s, n, rng, bottom=bottom)
    P[:, 2] += s[2] / 2
    return P, N


def cylinder_cloud(radius: float = 0.03, height: float = 0.12, n: int = 3000,
                   rng: Any = 0) -> tuple[np.ndarray, np.ndarray]:
    """Closed cylinder of ``radius`` and ``height`` along z, standing on ``z = 0``."""
    if radius <= 0 or height <= 0:
        raise ValidationError(f"cylinder radius and height must be > 0; got {radius}, {height}")
    P, N = cylinder_surface(radius, height, n, rng)
    P[:, 2] += height / 2
    return P, N


def sphere_cloud(radius: float = 0.04, n: int = 3000, rng: Any = 0
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Sphere of ``radius`` resting on ``z = 0`` (centre at ``z = radius``)."""
    if radius <= 0:
        raise ValidationError(f"sphere radius must be > 0; got {radius}")
    P, N = sphere_surface(radius, n, rng)
    return P + np.array([0.0, 0.0, radius]), N
