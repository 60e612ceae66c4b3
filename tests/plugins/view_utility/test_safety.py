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
    # a path through 3 cleared (free) voxels: they count 0, not their clamped p = 0.4
    pts = np.array([[0.055, 0.005, 0.005], [0.065, 0.005, 0.005], [0.075, 0.005, 0.005],
                    [0.0751, 0.005, 0.005]])  # the last two share a voxel
    e = m.collision_estimate(pts)
    assert (e.probability, e.kappa, e.n_voxels, e.n_free) == (0.0, 0.0, 3, 3)
    # through the occupied end voxel: p = prob_hit (one hit)
    p2, kappa = m.collision_probability([[0.205, 0.005, 0.005]] + pts.tolist())
    assert p2 == pytest.approx(0.7, rel=1e-6) and kappa == pytest.approx(math.log(0.3))
    # two unknown voxels inside a given workspace: 1 - 0.5^2 (eq. 6.15 with the prior)
    ws = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])
    e = m.collision_estimate([[0.055, 0.5, 0.005], [0.055, 0.6, 0.005]], workspace=ws)
    assert e.probability == pytest.approx(0.75) and e.n_unknown == 2
    assert e.kappa == pytest.approx(2 * math.log(0.5))
    with pytest.raises(ValidationError, match="leaves the occupancy map"):
        m.collision_probability([[0.5, 0.5, 0.5]])
    with pytest.raises(ValidationError, match="leaves the occupancy map.*workspace"):
        m.collision_probability([[2.0, 0.0, 0.0]], workspace=ws)
    with pytest.raises(ValidationError, match="workspace must be"):
        m.collision_probability(pts, workspace=[[0, 0, 0], [0, 1, 1]])


def test_cleared_swept_voxels_do_not_dilute_the_safety_gain():
    """Visible swept voxels already cleared count in D but add no gain: a view that sees
    unknown swept voxels among many cleared ones still scores > 0 (it scored < 0 when the
    clamped free voxels added their negative gain, and the safety phase stopped)."""
    from mantra.vision import _occupancy_kernels as k

    m = OccupancyMap(0.01)
    for _ in range(6):  # a corridor from x = 0 observed 6 times (clamped free), no hit
        m.insert_cloud([[0.405, 0.005, 0.005]], [0.005, 0.005, 0.005], max_range=0.3)
    region = np.array([[0.0, 0.0, 0.0], [0.5, 0.01, 0.01]])
    # the swept path covers the corridor and the unknown voxels beyond it; a ray along it
    # sees through the cleared voxels and stops at the first unknown one
    path = np.c_[np.arange(0.005, 0.5, 0.01), np.full(50, 0.005), np.full(50, 0.005)]
    o, d = [[-0.2, 0.005, 0.005]], [[[1.0, 0.0, 0.0]]]
    g_all, n_all = m.visible_information(o, d, region, interest=path)
    g, n = m.visible_information(o, d, region, interest=path, free_gain=False)
    n_free = int(np.sum(m.labels(path) == 0))
    assert n[0] == n_all[0] == n_free + 1 and n_free >= 29
    unknown = k.information_gain_of(0.0, m.l_hit, m.l_miss, m.l_min, m.l_max)
    assert g[0] == pytest.approx(unknown) and g_all[0] < 0  # the old mean was negative
    # a view from the far end sees only the unknown part of the path: a higher mean
    g2, n2 = m.visible_information([[0.7, 0.005, 0.005]], [[[-1.0, 0.0, 0.0]]], region,
                                   interest=path, free_gain=False)
    assert n2[0] == 1 and g2[0] / n2[0] > g[0] / n[0]
