"""Random view utility (the baseline of section 6.2.1): conformance, seeding."""

import numpy as np
import pytest

pytest.importorskip("numba")

import mantra  # noqa: E402
from mantra.testing import parametrize_with_checks  # noqa: E402
from mantra.testing.view_utility_checks import synthetic_scene  # noqa: E402

RandomView = mantra.registry.get("view_utility", "random")


@parametrize_with_checks([RandomView])
def test_conformance(component, check):
    check(component)


def test_same_seed_same_sequence_other_seed_other_choice():
    ctx, views = synthetic_scene()
    a, b, c = RandomView(seed=3), RandomView(seed=3), RandomView(seed=4)
    sa = [a.score(views, ctx) for _ in range(3)]
    sb = [b.score(views, ctx) for _ in range(3)]
    np.testing.assert_array_equal(sa, sb)
    assert not np.array_equal(sa[0], sa[1])  # the generator advances between calls
    assert not np.array_equal(sa[0], c.score(views, ctx))


def test_choices_are_uniform_over_views():
    ctx, views = synthetic_scene()
    r = RandomView(seed=0)
    picks = np.array([np.argmax(r.score(views, ctx)) for _ in range(3400)])
    counts = np.bincount(picks, minlength=len(views))
    # 100 expected per view; a chi-square with 33 dof stays below ~63 at p = 0.001
    chi2 = ((counts - 100.0) ** 2 / 100.0).sum()
    assert chi2 < 63.9, counts
