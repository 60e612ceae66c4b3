"""Point clouds of primitive shapes (box, cylinder, sphere) sampled on their surface.

Used to build the bundled demonstrations, the tests and the benchmark: uniform samples
by area with exact outward normals. Objects stand on the plane ``z = 0`` (a table) with
their axis along ``z``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.errors import ValidationError


def _rng(rng: Any) -> np.random.Generator:
    return rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)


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
    g = _rng(rng)
    faces = [(a, sgn) for a in range(3) for sgn in (-1.0, 1.0)
             if bottom or not (a == 2 and sgn < 0)]
    areas = np.array([np.prod(np.delete(s, a)) for a, _ in faces])
    counts = g.multinomial(n, areas / areas.sum())
    pts, nrm = [], []
    for (a, sgn), c in zip(faces, counts, strict=True):
        p = (g.random((c, 3)) - 0.5) * s
        p[:, a] = sgn * s[a] / 2
        d = np.zeros((c, 3))
        d[:, a] = sgn
        pts.append(p)
        nrm.append(d)
    P = np.concatenate(pts)
    P[:, 2] += s[2] / 2
    return P, np.concatenate(nrm)


def cylinder_cloud(radius: float = 0.03, height: float = 0.12, n: int = 3000,
                   rng: Any = 0) -> tuple[np.ndarray, np.ndarray]:
    """Closed cylinder of ``radius`` and ``height`` along z, standing on ``z = 0``."""
    if radius <= 0 or height <= 0:
        raise ValidationError(f"cylinder radius and height must be > 0; got {radius}, {height}")
    g = _rng(rng)
    side, cap = 2 * np.pi * radius * height, np.pi * radius**2
    c_side, c_top, c_bot = g.multinomial(n, np.array([side, cap, cap]) / (side + 2 * cap))
    th = g.uniform(0, 2 * np.pi, c_side)
    side_p = np.stack([radius * np.cos(th), radius * np.sin(th), g.uniform(0, height, c_side)], 1)
    side_n = np.stack([np.cos(th), np.sin(th), np.zeros(c_side)], 1)
    caps_p, caps_n = [], []
    for c, z, nz in ((c_top, height, 1.0), (c_bot, 0.0, -1.0)):
        r = radius * np.sqrt(g.random(c))
        t = g.uniform(0, 2 * np.pi, c)
        caps_p.append(np.stack([r * np.cos(t), r * np.sin(t), np.full(c, z)], 1))
        caps_n.append(np.tile([0.0, 0.0, nz], (c, 1)))
    return np.concatenate([side_p] + caps_p), np.concatenate([side_n] + caps_n)


def sphere_cloud(radius: float = 0.04, n: int = 3000, rng: Any = 0
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Sphere of ``radius`` resting on ``z = 0`` (centre at ``z = radius``)."""
    if radius <= 0:
        raise ValidationError(f"sphere radius must be > 0; got {radius}")
    g = _rng(rng)
    d = g.standard_normal((n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return d * radius + np.array([0.0, 0.0, radius]), d
