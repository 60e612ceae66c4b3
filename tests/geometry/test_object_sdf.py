import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from mantra.geometry.object_sdf import cached_depth_grid, depth_grid
from mantra.geometry.primitives import box_cloud, sphere_cloud

BOX = box_cloud((0.06, 0.08, 0.10), n=4000, rng=0)
GRID = depth_grid(*BOX)


@settings(max_examples=40, deadline=None)
@given(st.floats(-0.025, 0.025), st.floats(-0.035, 0.035), st.floats(0.005, 0.095))
def test_depth_inside_a_box_is_the_distance_to_the_nearest_face(x, y, z):
    true = min(0.03 - abs(x), 0.04 - abs(y), min(z, 0.10 - z))
    got = GRID.depth(np.array([[x, y, z]]))[0]
    assert abs(got - true) < 0.0025  # grid 3 mm, cloud spacing ~3 mm


def test_outside_is_zero_and_shapes_are_kept():
    X = np.array([[[0.2, 0, 0.05], [0.031, 0.0, 0.05]], [[0, 0, 0.105], [0, 0.0405, 0.05]]])
    d = GRID.depth(X)
    assert d.shape == (2, 2)
    assert np.all(d < 0.001)


def test_sphere_depth_and_cache():
    P, N = sphere_cloud(0.04, n=3000, rng=1)
    g = cached_depth_grid(P, N)
    assert cached_depth_grid(P, N) is g
    c = np.array([0.0, 0.0, 0.04])
    for r in (0.01, 0.02, 0.03):
        assert abs(g.depth((c + [r, 0, 0])[None])[0] - (0.04 - r)) < 0.003
