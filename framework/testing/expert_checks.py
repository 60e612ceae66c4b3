"""Conformance checks for ``expert`` components (factors of eq. 5.21).

Every check scores the same fixture: the bundled WSG 50 box demonstration learnt with the
``gmm`` density, its query densities on the demonstration object, and a batch of grasps
sampled from them plus two far-away grasps (so hard experts see grasps to reject).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from mantra import registry
from mantra.errors import ValidationError
from mantra.grasp.contact_model import as_object_model, learn
from mantra.grasp.demonstration import bundled_demo, load_demonstration
from mantra.grasp.query_density import fit_query_densities
from mantra.grasp.sampling import sample_grasps
from mantra.interfaces.expert import ExpertContext, GraspBatch
from mantra.testing.checks import register_check


@lru_cache(maxsize=1)
def expert_fixture() -> tuple[Any, Any]:
    """``(GraspBatch, ExpertContext)`` shared by the expert checks (built once)."""

    path = bundled_demo("wsg50_box")
    model = learn(path, "gmm")
    hand = registry.create("hand", model.hand, {})
    demo = load_demonstration(path, hand=hand)
    om = as_object_model(demo.points, normals=demo.normals)
    query = fit_query_densities(model, om, n_samples=200, rng=0)
    g = sample_grasps(query, hand, 6, rng=1)
    far = np.array([[5.0, 5.0, 5.0, 0, 0, 0, 1], [-3.0, 2.0, -4.0, 1, 0, 0, 0]])
    W = np.concatenate([demo.wrist_poses[-1:], g.wrist_poses, far])
    Q = np.concatenate([demo.joints[-1:], g.joints, np.repeat(demo.joints[-1:], 2, axis=0)])
    return GraspBatch(W, Q), ExpertContext(hand=hand, object_model=om, query=query)


def _fresh_batch() -> Any:
    g, _ = expert_fixture()
    return GraspBatch(g.wrist_poses.copy(), g.joints.copy())


def _values(cls: type, batch: Any = None) -> np.ndarray:
    _, ctx = expert_fixture()
    return np.asarray(cls().log_value(_fresh_batch() if batch is None else batch, ctx))


@register_check("expert")
def check_expert_output_shape(cls: type) -> None:
    """``log_value`` returns a float array of shape ``(B,)``."""
    g = _fresh_batch()
    v = _values(cls, g)
    assert v.shape == (len(g),), f"{cls.__name__}.log_value returned shape {v.shape}"
    assert np.issubdtype(v.dtype, np.floating), f"log-values must be floats; got {v.dtype}"


@register_check("expert")
def check_expert_value_range(cls: type) -> None:
    """Soft experts: finite log-values; hard experts: only 0 (accept) or -inf (reject)."""
    v = _values(cls)
    assert not np.any(np.isnan(v)), f"{cls.__name__} returned NaN"
    if getattr(cls, "hard", False):
        ok = (v == 0.0) | (v == -np.inf)
        assert np.all(ok), f"hard expert {cls.__name__} returned {v[~ok]} (only 0 or -inf)"
    else:
        assert np.all(np.isfinite(v)), f"soft expert {cls.__name__} returned {v}"
        assert np.all(v <= 1e6), f"soft expert {cls.__name__} returned absurd values {v}"


@register_check("expert")
def check_expert_batch_consistency(cls: type) -> None:
    """Scoring grasps one at a time gives the values of scoring them in one batch."""

    g = _fresh_batch()
    whole = _values(cls, g)
    single = np.array([_values(cls, GraspBatch(g.wrist_poses[i:i + 1], g.joints[i:i + 1]))[0]
                       for i in range(len(g))])
    same = (whole == single) | np.isclose(whole, single, rtol=1e-7, atol=1e-7)
    assert np.all(same), f"{cls.__name__}: batch {whole} vs one-by-one {single}"


@register_check("expert")
def check_expert_deterministic(cls: type) -> None:
    """Two fresh instances score the same batch identically."""
    a, b = _values(cls), _values(cls)
    assert np.array_equal(a, b), f"{cls.__name__} is not deterministic: {a} vs {b}"


@register_check("expert")
def check_expert_rejects_nan(cls: type) -> None:
    """A NaN wrist pose or joint raises ValidationError instead of being scored."""

    _, ctx = expert_fixture()
    for which in ("wrist", "joints"):
        g = _fresh_batch()
        W, Q = g.wrist_poses.copy(), g.joints.copy()
        (W if which == "wrist" else Q)[1, 0] = np.nan
        try:
            cls().log_value(GraspBatch(W, Q), ctx)
        except ValidationError:
            continue
        raise AssertionError(f"{cls.__name__} scored a grasp with NaN {which}")
