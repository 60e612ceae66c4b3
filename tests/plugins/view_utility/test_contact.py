"""Contact-based view utility (eq. 6.2-6.6)."""

import math
from dataclasses import replace

import numpy as np
import pytest

import mantra
from mantra.interfaces.view_utility import GraspContacts, ViewContext
from mantra.testing import parametrize_with_checks
from mantra.vision.camera import look_at

pytest.importorskip("numba")

Contact = mantra.registry.get("view_utility", "contact")


@parametrize_with_checks([Contact])
def test_conformance(component, check):
    check(component)


def _grasp(link_normals=((-1.0, 0.0, 0.0),)):
    return GraspContacts(points=np.array([[0.03, 0.0, 0.0]]), normals=np.array([[1.0, 0, 0]]),
                         weights=np.array([2.0]), link_normals=np.array(link_normals))


def test_head_on_view_scores_pi_times_weight():
    views = np.stack([look_at([0.5, 0, 0], [0, 0, 0]),      # head on: theta = pi
                      look_at([0.0, 0.5, 0], [0, 0, 0]),      # grazing
                      look_at([-0.5, 0, 0], [0, 0, 0])])      # from behind: pi / 2
    s = Contact().score(views, ViewContext(grasp=_grasp()))
    assert s[0] == pytest.approx(2.0 * math.pi)
    assert s[2] == pytest.approx(2.0 * math.pi / 2)
    assert s[0] > s[1] > s[2] - 1e-9


def test_views_taken_raise_the_floor_eq_6_3():
    views = np.stack([look_at([0.5, 0, 0.3], [0, 0, 0]), look_at([-0.5, 0, 0], [0, 0, 0])])
    ctx = ViewContext(grasp=_grasp(), views_taken=look_at([0.5, 0, 0], [0, 0, 0])[None])
    # after a head-on view, max(theta, z) = pi for every view
    np.testing.assert_allclose(Contact().score(views, ctx), 2.0 * math.pi)


def test_link_switch_eq_6_4():
    v = look_at([0.5, 0, 0], [0, 0, 0])
    same_side = _grasp(link_normals=((1.0, 0.0, 0.0),))  # link faces away: switch off
    assert Contact().score(v, ViewContext(grasp=same_side))[0] == 0.0
    two = _grasp(link_normals=((-1.0, 0, 0), (-0.5, 0.5, 0)))
    assert Contact().score(v, ViewContext(grasp=two))[0] == pytest.approx(4.0 * math.pi)


def test_bad_contacts():
    from mantra.errors import ValidationError

    bad = replace(_grasp(), weights=np.array([1.0, 2.0]))
    with pytest.raises(ValidationError, match="as many points"):
        Contact().score(look_at([0.5, 0, 0], [0, 0, 0]), ViewContext(grasp=bad))
