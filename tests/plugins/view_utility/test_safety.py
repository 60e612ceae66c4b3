"""Safety view utility and collision probability (eq. 6.15-6.17)."""

import math
from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("numba")

import mantra  # noqa: E402
from mantra.errors import ValidationError  # noqa: E402
from mantra.testing import parametrize_with_checks  # noqa: E402
from mantra.testing.view_utility_checks import synthetic_scene  # noqa: E402
from mantra.vision.occupancy import OccupancyMap  # noqa: E402

Safety = mantra.registry.get("view_utility", "safety")
InformationGain = mantra.registry.get("view_utility", "information_gain")


@parametrize_with_checks([Safety])
def test_conformance(component, check):
    check(component)


def test_only_swept_voxels_count():
    ctx, views = synthetic_scene()
    m = ctx.occupancy
    s = Safety(stride=2)
    gain, n = m.visible_information(views[:, :3], np.zeros((len(views), 0, 3)), s.region(ctx))
    assert n.sum() == 0  # no rays, nothing seen
    scores = s.score(views, ctx)
    assert np.isfinite(scores).all() and scores.max() > 0
    # a trajectory far from any view's frustum scores 0 everywhere
    far = replace(ctx, trajectory=np.array([[3.0, 3.0, 0.05], [3.0, 3.0, 0.06]]), region=None)
    assert np.all(Safety().score(views, far) == 0.0)


def test_collision_probability_eq_6_15_6_16():
    m = OccupancyMap(0.01).insert_cloud([[0.205, 0.005, 0.005]], [0.005, 0.005, 0.005])
    # a path through 3 free voxels: p_s = 0.4 each
    pts = np.array([[0.055, 0.005, 0.005], [0.065, 0.005, 0.005], [0.075, 0.005, 0.005],
                    [0.0751, 0.005, 0.005]])  # the last two share a voxel
    p, kappa = m.collision_probability(pts)
    assert kappa == pytest.approx(3 * math.log(0.6), rel=1e-6)
    assert p == pytest.approx(1 - 0.6**3, rel=1e-6)
    # through the occupied end voxel (p = 0.7)
    p2, _ = m.collision_probability([[0.205, 0.005, 0.005]])
    assert p2 == pytest.approx(0.7, rel=1e-6)
    with pytest.raises(ValidationError, match="leaves the occupancy map"):
        m.collision_probability([[0.5, 0.5, 0.5]])
