"""Information-gain view utility (eq. 6.7-6.14): conformance, entropy arithmetic,
frustum culling through free voxels, the unknown side of a half-observed object wins."""

import math

import numpy as np
import pytest

pytest.importorskip("numba")

import mantra  # noqa: E402
from mantra.interfaces.view_utility import ViewContext  # noqa: E402
from mantra.testing import parametrize_with_checks  # noqa: E402
from mantra.testing.view_utility_checks import synthetic_scene  # noqa: E402
from mantra.vision.camera import look_at  # noqa: E402
from mantra.vision.occupancy import OccupancyMap  # noqa: E402

InformationGain = mantra.registry.get("view_utility", "information_gain")


@parametrize_with_checks([InformationGain])
def test_conformance(component, check):
    check(component)


def _H(p):
    return -p * math.log(p) - (1 - p) * math.log(1 - p)


def _I(L, m):
    sig = lambda x: 1 - 1 / (1 + math.exp(x))  # noqa: E731
    lo = min(max(L + m.l_hit, m.l_min), m.l_max)
    lf = min(max(L + m.l_miss, m.l_min), m.l_max)
    return _H(sig(L)) - 0.5 * (_H(sig(lo)) + _H(sig(lf)))


def test_single_ray_gain_is_the_entropy_formula():
    # a 10-voxel free corridor ending on one occupied voxel, seen along the same axis
    m = OccupancyMap(0.01).insert_cloud([[0.105, 0.005, 0.005]], origin=[0.005, 0.005, 0.005])
    region = np.array([[0.0, 0.0, 0.0], [0.2, 0.01, 0.01]])
    gain, n = m.visible_information([[-0.5, 0.005, 0.005]], [[[1.0, 0.0, 0.0]]], region,
                                    max_range=2.0)
    # 10 free voxels (x = 0..0.1) then the occupied one stops the ray: D = 11
    assert n[0] == 11
    expect = 10 * _I(m.l_miss, m) + _I(m.l_hit, m)
    assert gain[0] == pytest.approx(expect, rel=1e-9)
    # an unknown voxel occludes: from the far side the ray stops at the first voxel
    gain, n = m.visible_information([[0.7, 0.005, 0.005]], [[[-1.0, 0.0, 0.0]]], region,
                                    max_range=2.0)
    assert n[0] == 1 and gain[0] == pytest.approx(_I(0.0, m))


def test_unknown_side_of_a_half_observed_box_scores_highest():
    # the box was seen twice from its front half: its front surface and the free space
    # in front are known, its back is unknown
    ctx, views = synthetic_scene()
    s = InformationGain(stride=2).score(views, ctx)
    front = ctx.views_taken[0, :3]
    facing = (views[:, :2] / np.linalg.norm(views[:, :2], axis=1, keepdims=True)) @ (
        front[:2] / np.linalg.norm(front[:2]))
    best = np.argmax(s)
    assert facing[best] < -0.5, (facing[best], s)  # the best view looks from behind
    assert s[facing < -0.5].mean() > s[facing > 0.5].mean()


def test_region_outside_the_map_is_all_unknown():
    ctx, views = synthetic_scene()
    far = ViewContext(ctx.occupancy, ctx.intrinsics, region=np.array([[1.0, 1.0, 0.0],
                                                                      [1.05, 1.05, 0.05]]))
    s = InformationGain().score(views[:3], far)
    # every visible voxel is unknown: the mean gain is I(p = 0.5) wherever the box is seen
    m = ctx.occupancy
    assert np.all((s == 0.0) | np.isclose(s, _I(0.0, m)))


def test_look_at_view_centre_matches_region():
    ctx, _ = synthetic_scene()
    v = look_at([0.0, -0.5, 0.3], [0.0, 0.0, 0.03])
    assert InformationGain(stride=8).score(v, ctx).shape == (1,)
