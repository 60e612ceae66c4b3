"""The forward-model interface: datasets, file helpers and the shared checks."""

import numpy as np
import pytest

import mantra
from mantra.errors import ModelFileError, ValidationError
from mantra.interfaces.forward_model import (
    TransitionDataset,
    as_dataset,
    read_model_type,
    state_change,
)
from mantra.testing.forward_model_checks import synthetic_pushes


def test_dataset_validation_names_the_field():
    X, U = np.zeros((4, 3)), np.zeros((4, 2))
    bad = np.zeros((4, 3))
    bad[2, 1] = np.inf
    with pytest.raises(ValidationError, match="'X_next'.*row 2"):
        TransitionDataset(X, U, bad)
    with pytest.raises(ValidationError, match="'U'"):
        TransitionDataset(X, np.full((4, 2), np.nan), X)
    with pytest.raises(ValidationError, match="'X'.*2-D"):
        TransitionDataset(np.zeros(4), U, X)
    with pytest.raises(ValidationError, match="same number of rows"):
        TransitionDataset(X, U[:3], X)
    with pytest.raises(ValidationError, match="at least 2"):
        TransitionDataset(X[:1], U[:1], X[:1])
    with pytest.raises(ValidationError, match="angle_dims"):
        TransitionDataset(X, U, X, angle_dims=(3,))
    with pytest.raises(ValidationError, match="TransitionDataset"):
        as_dataset(X)


def test_angle_change_is_wrapped():
    X = np.array([[0.0, 3.1], [0.0, -3.1]])
    Xn = np.array([[1.0, -3.1], [0.5, 3.1]])
    d = TransitionDataset(X, np.zeros((2, 1)), Xn, angle_dims=(1,)).delta
    np.testing.assert_allclose(d, [[1.0, 2 * np.pi - 6.2], [0.5, 6.2 - 2 * np.pi]])
    np.testing.assert_allclose(state_change(X, Xn)[:, 1], [-6.2, 6.2])


def test_dataset_file_round_trip_and_bad_files(tmp_path):
    ds = synthetic_pushes(12)
    p = ds.save(tmp_path / "pushes.npz")
    back = TransitionDataset.load(p)
    assert back.angle_dims == (2,)
    np.testing.assert_array_equal(back.X_next, ds.X_next)
    with pytest.raises(ModelFileError, match="does not exist"):
        TransitionDataset.load(tmp_path / "missing.npz")
    model = mantra.registry.get("forward_model", "mdn")(hidden=[4], epochs=1).fit(ds)
    mp = model.save(tmp_path / "model.npz")
    assert read_model_type(mp) == ("mdn", 1)
    with pytest.raises(ModelFileError, match="not a mantra transition dataset"):
        TransitionDataset.load(mp)
    with pytest.raises(ModelFileError, match="not a mantra forward model"):
        read_model_type(p)


def test_predict_rejects_mixed_numpy_and_torch():
    import torch

    ds = synthetic_pushes(12)
    model = mantra.registry.get("forward_model", "mdn")(hidden=[4], epochs=1).fit(ds)
    with pytest.raises(ValidationError, match="both"):
        model.predict(torch.zeros(2, 3), np.zeros((2, 3)))


def test_next_state_tensor_adds_the_change_and_wraps_angles():
    import torch

    ds = synthetic_pushes(20)
    model = mantra.registry.get("forward_model", "mdn")(hidden=[4], epochs=1).fit(ds)
    x = torch.tensor([[0.0, 0.0, 3.14], [0.1, 0.2, -3.14]], dtype=torch.float64)
    u = torch.tensor([[1.0, 0.0, 0.1], [0.0, 1.0, 0.9]], dtype=torch.float64)
    nxt, var = model.next_state_tensor(x, u)
    mean, var2 = model.predict_tensor(x, u)
    want = x + mean
    want[:, 2] = (want[:, 2] + np.pi) % (2 * np.pi) - np.pi
    torch.testing.assert_close(nxt, want)
    torch.testing.assert_close(var, var2)
    assert float(nxt[:, 2].abs().max()) <= np.pi
