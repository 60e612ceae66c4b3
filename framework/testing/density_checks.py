"""Conformance checks for ``density`` components (registered for kind ``density``).

Each check builds its own small synthetic SE(3) x R^2 data set (two clusters of poses
with curvature-like features), constructs the component from its defaults (seeded via
``random_state`` when the component has one) and raises ``AssertionError`` on failure.
"""

from __future__ import annotations

import os
import tempfile
import warnings
from typing import Any

import numpy as np

from mantra.errors import ModelFileError, NotFittedError, ValidationError
from mantra.geometry.so3 import chart_exp, chart_log, mean_rotation, quat_conjugate, quat_multiply
from mantra.testing.checks import assert_raises, register_check


def synthetic_contacts(n: int = 200, seed: int = 0) -> np.ndarray:
    """``(n, 9)`` rows ``[p, q, k1, k2]``: two clusters, random quaternion signs."""
    g = np.random.default_rng(seed)
    half = n // 2
    centres_p = np.array([[0.0, 0.0, 0.0], [0.05, 0.02, 0.0]])
    centres_q = chart_exp(np.array([[0.1, 0.0, 0.2], [0.0, 0.3, -0.1]]))
    centres_r = np.array([[10.0, 2.0], [25.0, 20.0]])
    rows = []
    for c, m in enumerate((half, n - half)):
        p = centres_p[c] + 0.01 * g.standard_normal((m, 3))
        q = quat_multiply(centres_q[c][None, :], chart_exp(0.1 * g.standard_normal((m, 3))))
        r = centres_r[c] + np.array([2.0, 1.0]) * g.standard_normal((m, 2))
        rows.append(np.concatenate([p, q, r], axis=1))
    X = np.concatenate(rows)
    X[g.random(n) < 0.5, 3:7] *= -1.0  # q and -q: the same rotation
    return X


def _make(cls: Any, **extra: Any) -> Any:
    fields = getattr(cls.Params, "model_fields", {})
    kw = {"random_state": 0} if "random_state" in fields else {}
    kw.update({k: v for k, v in extra.items() if k in fields})
    return cls(**kw)


def _fitted(cls: type, X: np.ndarray | None = None, **extra: Any) -> Any:
    X = synthetic_contacts() if X is None else X
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return _make(cls, **extra).fit(X)




class _Proposal:
    """Broad reference density over (p, q, r): Gaussians in p and r and a tangent Gaussian
    in rotation around the data's mean rotation (density w.r.t. Haar via the Jacobian)."""

    def __init__(self, X: np.ndarray, pose: bool, widen: float = 1.5):
        self.pose = pose
        E = np.concatenate([X[:, :3], X[:, 7:]], axis=1) if pose else X
        self.mu, self.sd = E.mean(0), widen * E.std(0) + 1e-9
        if pose:
            self.q0 = mean_rotation(X[:, 3:7])
            w, _ = chart_log(quat_multiply(quat_conjugate(self.q0)[None], X[:, 3:7]))
            self.sw = widen * np.sqrt(np.mean(w**2)) + 1e-6

    def sample(self, n: int, g: np.random.Generator) -> np.ndarray:
        E = self.mu + self.sd * g.standard_normal((n, self.mu.size))
        if not self.pose:
            return E
        q = quat_multiply(self.q0[None], chart_exp(self.sw * g.standard_normal((n, 3))))
        return np.concatenate([E[:, :3], q, E[:, 3:]], axis=1)

    def log_pdf(self, X: np.ndarray) -> np.ndarray:
        E = np.concatenate([X[:, :3], X[:, 7:]], axis=1) if self.pose else X
        z = (E - self.mu) / self.sd
        lp = -0.5 * np.sum(z**2, 1) - np.sum(np.log(self.sd)) - 0.5 * E.shape[1] * np.log(2 * np.pi)
        if self.pose:
            w, log_jac = chart_log(quat_multiply(quat_conjugate(self.q0)[None], X[:, 3:7]))
            lp += (-0.5 * np.sum(w**2, 1) / self.sw**2 - 3 * np.log(self.sw)
                   - 1.5 * np.log(2 * np.pi) - log_jac)
        return lp


def _integral(density: Any, X: np.ndarray, pose: bool, n: int = 4000, seed: int = 0) -> float:
    """Defensive importance sampling: proposal 0.5 density + 0.5 broad reference."""
    g = np.random.default_rng(seed)
    ref = _Proposal(X, pose)
    S = np.concatenate([density.sample(n // 2, g), ref.sample(n - n // 2, g)])
    lp = density.score_samples(S)
    lb = ref.log_pdf(S)
    lq = np.logaddexp(lp, lb) + np.log(0.5)
    return float(np.mean(np.exp(lp - lq)))


@register_check("density")
def check_density_log_density_finite_and_shaped(cls: type) -> None:
    """score_samples returns finite ``(n,)``; score is its mean."""
    X = synthetic_contacts()
    d = _fitted(cls, X)
    ll = d.score_samples(X[:17])
    assert isinstance(ll, np.ndarray) and ll.shape == (17,), f"shape {np.shape(ll)} != (17,)"
    assert np.all(np.isfinite(ll)), "log-density not finite on training points"
    assert abs(d.score(X[:17]) - ll.mean()) < 1e-9, "score(X) must be the mean of score_samples"


@register_check("density")
def check_density_sample_unit_quaternions(cls: type) -> None:
    """sample(n, rng) returns ``(n, d)`` finite rows with unit quaternions."""
    d = _fitted(cls)
    S = d.sample(50, np.random.default_rng(1))
    assert S.shape == (50, 9), f"sample shape {S.shape} != (50, 9)"
    assert np.all(np.isfinite(S))
    assert np.allclose(np.linalg.norm(S[:, 3:7], axis=1), 1.0, atol=1e-9), "non-unit quaternions"


@register_check("density")
def check_density_sign_invariant(cls: type) -> None:
    """``q`` and ``-q`` are one rotation: same log-density."""
    X = synthetic_contacts()
    d = _fitted(cls, X)
    Y = X.copy()
    Y[:, 3:7] *= -1.0
    assert np.allclose(d.score_samples(X), d.score_samples(Y), atol=1e-8), "q/-q differ"


@register_check("density")
def check_density_integrates_to_one(cls: type) -> None:
    """The joint and the feature marginal integrate to one (importance sampling)."""
    X = synthetic_contacts()
    d = _fitted(cls, X)
    tot = _integral(d, X, pose=True)
    assert abs(tot - 1.0) < 0.08, f"joint density integrates to {tot:.3f}, not 1"
    m = d.marginal()
    tot = _integral(m, X[:, 7:], pose=False)
    assert abs(tot - 1.0) < 0.05, f"feature marginal integrates to {tot:.3f}, not 1"


@register_check("density")
def check_density_condition_matches_bayes(cls: type) -> None:
    """``condition(r)`` equals ``p(u, r) / p(r)`` and agrees with re-weighted joint samples."""
    X = synthetic_contacts()
    d = _fitted(cls, X)
    r0 = np.array([12.0, 3.0])
    c = d.condition(r0)
    U = X[:30, :7]
    joint = d.score_samples(np.concatenate([U, np.tile(r0, (len(U), 1))], axis=1))
    bayes = joint - d.marginal().score_samples(r0[None, :])[0]
    got = c.score_samples(U)
    assert np.allclose(got, bayes, atol=1e-6), f"condition != Bayes: max err {np.abs(got - bayes).max()}"
    # brute force: joint samples re-weighted by a narrow feature kernel around r0
    g = np.random.default_rng(3)
    S = d.sample(20000, g)
    w = np.exp(-0.5 * np.sum(((S[:, 7:] - r0) / np.array([1.0, 0.5])) ** 2, axis=1))
    mean_bf = (w[:, None] * S[:, :3]).sum(0) / w.sum()
    mean_c = c.sample(5000, g)[:, :3].mean(0)
    assert np.allclose(mean_bf, mean_c, atol=5e-3), f"conditional mean {mean_c} vs {mean_bf}"


@register_check("density")
def check_density_seeded_determinism(cls: type) -> None:
    """Same data and seed: same fit, same samples."""
    X = synthetic_contacts()
    a, b = _fitted(cls, X), _fitted(cls, X)
    assert np.array_equal(a.score_samples(X[:20]), b.score_samples(X[:20])), "fit not deterministic"
    assert np.array_equal(a.sample(10, 7), b.sample(10, 7)), "sample(n, seed) not deterministic"
    assert np.array_equal(a.sample(10, np.random.default_rng(7)), a.sample(10, 7))


@register_check("density")
def check_density_batch_consistency(cls: type) -> None:
    """Scoring one row at a time equals scoring the batch (B=1 == B=N)."""
    X = synthetic_contacts()
    d = _fitted(cls, X)
    batch = d.score_samples(X[:25])
    one = np.array([d.score_samples(X[i:i + 1])[0] for i in range(25)])
    assert np.allclose(batch, one, rtol=1e-10, atol=1e-10), "B=1 differs from B=N"


@register_check("density")
def check_density_rejects_nan(cls: type) -> None:
    """NaN in fit or score data raises ValidationError; so do wrong widths."""
    X = synthetic_contacts()
    bad = X.copy()
    bad[3, 1] = np.nan
    assert_raises(ValidationError, lambda: _make(cls).fit(bad), "fit with NaN")
    d = _fitted(cls, X)
    assert_raises(ValidationError, lambda: d.score_samples(bad[:5]), "score_samples with NaN")
    assert_raises(ValidationError, lambda: d.score_samples(X[:5, :8]), "score_samples, wrong width")
    zq = X[:2].copy()
    zq[:, 3:7] = 0.0
    assert_raises(ValidationError, lambda: d.score_samples(zq), "score_samples, zero quaternion")


@register_check("density")
def check_density_not_fitted(cls: type) -> None:
    """Every method raises NotFittedError before fit."""
    d = _make(cls)
    X = synthetic_contacts(10)
    for what, fn in [("score_samples", lambda: d.score_samples(X)), ("score", lambda: d.score(X)),
                     ("sample", lambda: d.sample(3)), ("condition", lambda: d.condition([1, 2])),
                     ("marginal", lambda: d.marginal()),
                     ("save", lambda: d.save(os.path.join(tempfile.gettempdir(), "nf.npz")))]:
        assert_raises(NotFittedError, fn, f"{what} before fit")


@register_check("density")
def check_density_save_load_round_trip(cls: type) -> None:
    """save/load through .npz + JSON (no pickle) keeps the density; junk -> ModelFileError."""
    import json

    X = synthetic_contacts()
    d = _fitted(cls, X)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "model.npz")
        d.save(path)
        with np.load(path, allow_pickle=False) as z:  # must not need pickle
            assert all(z[k].dtype != object for k in z.files)
            meta = json.loads(bytes(z["__meta__"]).decode()) if "__meta__" in z.files else None
        assert meta is None or "schema_version" in meta, "metadata lacks schema_version"
        e = type(d).load(path)
        assert np.allclose(e.score_samples(X[:20]), d.score_samples(X[:20]), atol=1e-10)
        assert np.allclose(e.condition([12.0, 3.0]).score_samples(X[:5, :7]),
                           d.condition([12.0, 3.0]).score_samples(X[:5, :7]), atol=1e-10)
        junk = os.path.join(tmp, "junk.npz")
        with open(junk, "wb") as fh:
            fh.write(b"this is not a zip file at all")
        assert_raises(ModelFileError, lambda: type(d).load(junk), "load of a garbage file")
        assert_raises(ModelFileError, lambda: type(d).load(os.path.join(tmp, "missing.npz")),
                "load of a missing file")
        np.savez(os.path.join(tmp, "other.npz"), a=np.zeros(3))
        assert_raises(ModelFileError, lambda: type(d).load(os.path.join(tmp, "other.npz")),
                "load of an unrelated .npz")


@register_check("density")
def check_density_convolve_features(cls: type) -> None:
    """``convolve_features(s)`` adds ``s^2`` to the feature variance and leaves the pose
    marginal alone (checked on samples), and ``s = 0`` changes nothing."""
    X = synthetic_contacts()
    d = _fitted(cls, X)
    g = np.random.default_rng(5)
    base = d.sample(20000, g)
    s = 3.0
    wide = d.convolve_features(s).sample(20000, g)
    dv = wide[:, 7:].var(axis=0) - base[:, 7:].var(axis=0)
    assert np.allclose(dv, s * s, rtol=0.25), f"feature variance grew by {dv}, not {s * s}"
    assert np.allclose(wide[:, :3].std(0), base[:, :3].std(0), rtol=0.1)
    same = d.convolve_features(0.0)
    assert np.allclose(same.score_samples(X[:20]), d.score_samples(X[:20]), atol=1e-9)
    assert_raises(ValidationError, lambda: d.convolve_features(-1.0), "negative sigma")
