"""Conformance checks for ``forward_model`` components (registered for that kind).

Each check fits the component on a small synthetic planar-pushing data set (state
``[x, y, theta]``, action ``[px, py, a]`` in the object frame, section 7.2.1), built with
``cls(**cls.check_params)`` (a small training budget the component declares for these
checks), and raises ``AssertionError`` on failure.
"""

from __future__ import annotations

import json
import os
import tempfile
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from mantra.errors import ModelFileError, NotFittedError, PredictionError, ValidationError
from mantra.interfaces.forward_model import TransitionDataset
from mantra.testing.checks import assert_raises, register_check


def synthetic_pushes(n: int = 60, seed: int = 0) -> TransitionDataset:
    """``n`` noisy planar pushes of a box: ``X, X_next (n, 3)``, ``U (n, 3)``.

    The object-frame displacement is 2 cm along the push direction ``(px, py)`` plus a
    rotation proportional to the contact offset ``a - 0.5``; it is rotated into the world
    frame by ``theta`` (the interface's convention) and theta is an angle column.
    """
    g = np.random.default_rng(seed)
    X = np.column_stack([g.uniform(-0.3, 0.3, n), g.uniform(-0.3, 0.3, n),
                         g.uniform(-np.pi, np.pi, n)])
    ang = g.uniform(-np.pi, np.pi, n)
    a = g.uniform(0.0, 1.0, n)
    U = np.column_stack([np.cos(ang), np.sin(ang), a])
    d_obj = 0.02 * U[:, :2] + 0.002 * g.standard_normal((n, 2))
    dth = -0.4 * (a - 0.5) + 0.01 * g.standard_normal(n)
    c, s = np.cos(X[:, 2]), np.sin(X[:, 2])
    dw = np.column_stack([c * d_obj[:, 0] - s * d_obj[:, 1], s * d_obj[:, 0] + c * d_obj[:, 1]])
    X_next = X + np.column_stack([dw, dth])
    X_next[:, 2] = (X_next[:, 2] + np.pi) % (2 * np.pi) - np.pi
    return TransitionDataset(X, U, X_next, angle_dims=(2,))


def _make(cls: Any, **extra: Any) -> Any:
    kw = dict(getattr(cls, "check_params", {}))
    kw.update(extra)
    return cls(**kw)


def _fitted(cls: Any, ds: TransitionDataset | None = None, **extra: Any) -> Any:
    ds = synthetic_pushes() if ds is None else ds
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return _make(cls, **extra).fit(ds)




@register_check("forward_model")
def check_forward_model_predict_shapes(cls: type) -> None:
    """fit returns self; predict gives float64 ``(B, dx)`` mean and variance > 0, finite;
    one sample ``(dx,)`` in gives ``(dx,)`` out."""
    ds = synthetic_pushes()
    m = _make(cls)
    assert m.fit(ds) is m, "fit() must return self"
    assert (m.dx_, m.du_) == (3, 3), f"dx_, du_ = {m.dx_}, {m.du_}; expected 3, 3"
    mean, var = m.predict(ds.X[:7], ds.U[:7])
    for name, a in (("mean", mean), ("variance", var)):
        assert isinstance(a, np.ndarray) and a.dtype == np.float64, f"{name} not float64 numpy"
        assert a.shape == (7, 3), f"{name} shape {a.shape} != (7, 3)"
        assert np.all(np.isfinite(a)), f"{name} not finite"
    assert np.all(var > 0), f"variance must be > 0; got min {var.min()}"
    m1, v1 = m.predict(ds.X[0], ds.U[0])
    assert m1.shape == (3,) and v1.shape == (3,), "one sample must give (dx,) outputs"
    empty = m.predict(np.zeros((0, 3)), np.zeros((0, 3)))
    assert empty[0].shape == (0, 3), "an empty batch must give (0, dx)"


@register_check("forward_model")
def check_forward_model_numpy_torch_round_trip(cls: type) -> None:
    """torch in -> torch out on the same device and dtype, equal to the numpy result;
    predict_tensor is the same function."""
    import torch

    ds = synthetic_pushes()
    m = _fitted(cls, ds)
    mean, var = m.predict(ds.X[:9], ds.U[:9])
    x, u = torch.from_numpy(ds.X[:9]), torch.from_numpy(ds.U[:9])
    for dtype, tol in ((torch.float64, 1e-6), (torch.float32, 1e-4)):
        tm, tv = m.predict(x.to(dtype), u.to(dtype))
        assert isinstance(tm, torch.Tensor) and isinstance(tv, torch.Tensor), "not tensors"
        assert tm.dtype == dtype and tv.dtype == dtype, f"dtype {tm.dtype} != {dtype}"
        assert tm.device == x.device and tuple(tm.shape) == (9, 3)
        np.testing.assert_allclose(tm.double().numpy(), mean, rtol=tol, atol=tol * 1e-2)
        np.testing.assert_allclose(tv.double().numpy(), var, rtol=tol, atol=tol * 1e-4)
    fm, fv = m.predict_tensor(x, u)
    np.testing.assert_allclose(fm.numpy(), mean, rtol=1e-6, atol=1e-9)
    fm2, _ = m.predict_tensor(x, u, check_finite=False)
    np.testing.assert_allclose(fm2.numpy(), fm.numpy(), rtol=0, atol=0)
    one_m, _ = m.predict(x[0], u[0])
    assert tuple(one_m.shape) == (3,), "one-sample tensor must give (dx,)"


@register_check("forward_model")
def check_forward_model_batch_consistency(cls: type) -> None:
    """Predicting rows one at a time equals predicting the batch."""
    ds = synthetic_pushes()
    m = _fitted(cls, ds)
    mean, var = m.predict(ds.X[:6], ds.U[:6])
    for i in range(6):
        mi, vi = m.predict(ds.X[i:i + 1], ds.U[i:i + 1])
        np.testing.assert_allclose(mi[0], mean[i], rtol=1e-5, atol=1e-8)
        np.testing.assert_allclose(vi[0], var[i], rtol=1e-5, atol=1e-10)


@register_check("forward_model")
def check_forward_model_seeded_determinism(cls: type) -> None:
    """Same data and parameters (seed): identical predictions."""
    ds = synthetic_pushes()
    a, b = _fitted(cls, ds), _fitted(cls, ds)
    ma, va = a.predict(ds.X[:10], ds.U[:10])
    mb, vb = b.predict(ds.X[:10], ds.U[:10])
    assert np.array_equal(ma, mb) and np.array_equal(va, vb), "fit is not deterministic"


@register_check("forward_model")
def check_forward_model_save_load_round_trip(cls: Any) -> None:
    """save/load (npz + JSON, no pickle) gives identical predictions; files of another
    model type or version, junk and missing files raise ModelFileError naming both."""
    ds = synthetic_pushes()
    m = _fitted(cls, ds)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "model.npz")
        m.save(path)
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        assert all(v.dtype != object for v in arrays.values()), "object arrays in the file"
        meta = json.loads(bytes(arrays["__meta__"]).decode())
        assert meta["model_type"] == cls.name and "schema_version" in meta
        e = type(m).load(path)
        a, b = m.predict(ds.X[:10], ds.U[:10]), e.predict(ds.X[:10], ds.U[:10])
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1]), \
            "loaded model predicts differently"
        for key, val in (("model_type", "another_model"), ("schema_version", 999)):
            bad = dict(meta, **{key: val})
            other = dict(arrays, __meta__=np.frombuffer(json.dumps(bad).encode(), np.uint8))
            p2 = os.path.join(tmp, f"other_{key}.npz")
            np.savez(p2, allow_pickle=False, **other)
            assert_raises(ModelFileError, _loader(type(m), p2), f"load with other {key}",
                    contains=(str(val), repr(cls.name)))
        junk = os.path.join(tmp, "junk.npz")
        with open(junk, "wb") as fh:
            fh.write(b"not a zip file")
        assert_raises(ModelFileError, lambda: type(m).load(junk), "load of a garbage file")
        assert_raises(ModelFileError, lambda: type(m).load(os.path.join(tmp, "missing.npz")),
                "load of a missing file")


def _loader(cls: Any, path: str) -> Callable[[], Any]:
    return lambda: cls.load(path)


@register_check("forward_model")
def check_forward_model_rejects_bad_input(cls: type) -> None:
    """NaN, one sample, mismatched dimensions (fit and predict): ValidationError naming
    the field."""
    ds = synthetic_pushes()
    bad = ds.X.copy()
    bad[4, 1] = np.nan
    assert_raises(ValidationError, lambda: _make(cls).fit((bad, ds.U, ds.X_next)), "NaN in X",
            contains=("'X'",))
    assert_raises(ValidationError, lambda: _make(cls).fit((ds.X[:1], ds.U[:1], ds.X_next[:1])),
            "one sample")
    assert_raises(ValidationError, lambda: _make(cls).fit((ds.X, ds.U, ds.X_next[:, :2])),
            "X_next of another width", contains=("'X_next'",))
    assert_raises(ValidationError, lambda: _make(cls).fit((ds.X, ds.U[:-1], ds.X_next)),
            "U with fewer rows")
    assert_raises(ValidationError, lambda: _make(cls).fit(ds.X), "fit on a bare array")
    m = _fitted(cls, ds)
    assert_raises(ValidationError, lambda: m.predict(bad[:6], ds.U[:6]), "predict with NaN x",
            contains=("row 4",))
    assert_raises(ValidationError, lambda: m.predict(ds.X[:5, :2], ds.U[:5]), "x of wrong width")
    assert_raises(ValidationError, lambda: m.predict(ds.X[:5], ds.U[:4]), "different batch sizes")
    import torch

    xt = torch.from_numpy(bad[:6])
    assert_raises(ValidationError, lambda: m.predict_tensor(xt, torch.from_numpy(ds.U[:6])),
            "predict_tensor with NaN x")
    assert_raises(ValidationError, lambda: m.predict_tensor(ds.X[:2], ds.U[:2]),
            "predict_tensor with numpy")


@register_check("forward_model")
def check_forward_model_reports_nan_predictions(cls: type) -> None:
    """A NaN prediction raises PredictionError showing the offending input."""
    ds = synthetic_pushes()
    m = _fitted(cls, ds)

    def nan_numpy(X: np.ndarray, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        mean = np.zeros((len(X), 3))
        mean[1] = np.nan
        return mean, np.ones((len(X), 3))

    m._predict_numpy = nan_numpy  # instance override: exercises the shared checks
    assert_raises(PredictionError, lambda: m.predict(ds.X[:3], ds.U[:3]), "NaN prediction",
            contains=(str(ds.X[1, 0])[:6],))


@register_check("forward_model")
def check_forward_model_not_fitted(cls: type) -> None:
    """predict, predict_tensor and save raise NotFittedError before fit."""
    import torch

    m = _make(cls)
    ds = synthetic_pushes(5)
    x, u = torch.from_numpy(ds.X), torch.from_numpy(ds.U)
    for what, fn in [("predict", lambda: m.predict(ds.X, ds.U)),
                     ("predict_tensor", lambda: m.predict_tensor(x, u)),
                     ("save", lambda: m.save(os.path.join(tempfile.gettempdir(), "nf.npz")))]:
        assert_raises(NotFittedError, fn, f"{what} before fit")
