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


def _sig(x):
    return 1 - 1 / (1 + math.exp(x))


def _likelihoods(m):
    # P(hit | occupied) = a, P(hit | free) = b with ln(a/b) = l_hit, ln((1-a)/(1-b)) = l_miss
    eh, em = math.exp(m.l_hit), math.exp(m.l_miss)
    b = (1 - em) / (eh - em)
    return b * eh, b


def _I(L, m):
    a, b = _likelihoods(m)
    p_hit = _sig(L) * a + (1 - _sig(L)) * b
    lo = min(max(L + m.l_hit, m.l_min), m.l_max)
    lf = min(max(L + m.l_miss, m.l_min), m.l_max)
    return _H(_sig(L)) - (p_hit * _H(_sig(lo)) + (1 - p_hit) * _H(_sig(lf)))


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


def test_imagined_measurement_is_predicted_by_the_maps_own_sensor_model():
    from mantra.vision import _occupancy_kernels as k

    m = OccupancyMap(0.01)
    a, b = _likelihoods(m)
    assert (a, b) == pytest.approx((7 / 15, 0.2), abs=1e-6)  # OctoMap's 0.7 / 0.4
    for L in (-1.5, -0.4, 0.0, 0.4, 0.85, 1.7, 3.0):
        # unclamped, the expected posterior probability equals the prior (Bayes) ...
        p_hit = _sig(L) * a + (1 - _sig(L)) * b
        post = p_hit * _sig(L + m.l_hit) + (1 - p_hit) * _sig(L + m.l_miss)
        assert post == pytest.approx(_sig(L), abs=1e-6)
        assert k.information_gain_of(L, m.l_hit, m.l_miss, m.l_min, m.l_max) == pytest.approx(
            _I(L, m), rel=1e-9)
    gain = lambda L: k.information_gain_of(L, m.l_hit, m.l_miss, m.l_min, m.l_max)  # noqa: E731
    # ... so an unknown voxel is worth more than one seen once, free or occupied (with the
    # uniform p(o') = 1/2 of eq. 6.11 the occupied one scored 0.062 > 0.051)
    assert gain(0.0) > gain(m.l_miss) > gain(m.l_hit) > gain(2 * m.l_hit) > 0
    assert gain(m.l_min) < 0 and gain(m.l_max) < 0  # clamped: nothing left to learn


@pytest.mark.parametrize("voxel", [0.005, 0.0025])
def test_after_one_view_the_unseen_side_beats_a_re_observation(voxel):
    from mantra.interfaces.view_utility import CameraIntrinsics
    from mantra.testing.view_utility_checks import box_scan
    from mantra.vision.views import ViewSet

    intr = CameraIntrinsics(width=160, height=120, fx=400.0, fy=400.0, cx=79.5, cy=59.5,
                            near=0.05, far=1.5)
    center = np.array([0.0, 0.0, 0.03])
    first = look_at([0.45, 0.0, 0.25], center)
    m = OccupancyMap(voxel)
    scan = box_scan(first, intr, stride=1)
    m.insert_cloud(scan, first[:3], max_range=1.5)  # one view of the box's front
    obj = scan[scan[:, 2] > 0.002]
    ctx = ViewContext(m, intr, region=np.stack([obj.min(axis=0), obj.max(axis=0)]),
                      views_taken=first[None])
    views = ViewSet.thesis(center, intrinsics=intr).poses
    s = InformationGain(stride=2).score(views, ctx)
    d = views[:, :2] / np.linalg.norm(views[:, :2], axis=1, keepdims=True)
    facing = d @ (first[:2] / np.linalg.norm(first[:2]))
    assert facing[np.argmax(s)] < -0.5, (facing, s)  # the best view looks at the back
    assert s[facing < -0.5].min() > s[facing > 0.8].max()  # every back view beats the front
