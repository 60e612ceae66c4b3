"""Primitive surface samples: points on the surface, outward unit normals, standing on z = 0."""

import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.geometry.primitives import (
    box_cloud,
    box_surface,
    cylinder_cloud,
    cylinder_surface,
    sphere_cloud,
)


def test_box_surface_and_cloud():
    P, N = box_surface((0.02, 0.04, 0.06), 2000, rng=0)
    assert np.allclose(np.linalg.norm(N, axis=1), 1.0)
    # each point lies on the face its normal names
    assert np.allclose(np.abs(np.sum(P * N, axis=1)), np.abs(N) @ [0.01, 0.02, 0.03])
    Pc, Nc = box_cloud((0.02, 0.04, 0.06), n=2000, rng=0)
    assert np.array_equal(Nc, N) and np.allclose(Pc - [0, 0, 0.03], P)
    assert Pc[:, 2].min() == pytest.approx(0.0)
    _, open_n = box_cloud((0.02, 0.04, 0.06), n=500, rng=1, bottom=False)
    assert not np.any(open_n[:, 2] < -0.5)
    with pytest.raises(ValidationError, match="3 positive extents"):
        box_cloud((0.1, -0.1, 0.1))


@pytest.mark.parametrize("capsule", [False, True])
def test_cylinder_surface(capsule):
    r, L = 0.02, 0.08
    P, N = cylinder_surface(r, L, 3000, rng=2, capsule=capsule)
    assert np.allclose(np.linalg.norm(N, axis=1), 1.0)
    side = np.abs(N[:, 2]) < 1e-12
    assert np.allclose(np.linalg.norm(P[side, :2], axis=1), r)
    ends = ~side
    if capsule:  # hemispheres centred at z = +-L/2
        c = np.where(P[ends, 2:3] > 0, [0, 0, L / 2], [0, 0, -L / 2])
        assert np.allclose(P[ends] - c, r * N[ends])
    else:
        assert np.allclose(np.abs(P[ends, 2]), L / 2)
    Pc, _ = cylinder_cloud(r, L, n=3000, rng=2)
    assert Pc[:, 2].min() >= -1e-12 and Pc[:, 2].max() <= L + 1e-12


def test_sphere_cloud_rests_on_the_table():
    P, N = sphere_cloud(0.03, n=1000, rng=3)
    assert np.allclose(P - [0, 0, 0.03], 0.03 * N)
