"""Tests of the ``physics`` (pymunk) forward model: conformance plus pushing mechanics."""

import numpy as np
import pytest

import mantra
from mantra.control.push_world import push_contact
from mantra.errors import ValidationError
from mantra.interfaces.forward_model import TransitionDataset
from mantra.plugins.forward_models.physics import PhysicsForwardModel
from mantra.testing import parametrize_with_checks
from mantra.testing.forward_model_checks import synthetic_pushes


@parametrize_with_checks([PhysicsForwardModel])
def test_conformance(component, check):
    check(component)


def test_registered():
    assert mantra.registry.get("forward_model", "physics") is PhysicsForwardModel


@pytest.fixture(scope="module")
def model():
    """Uncalibrated (the given parameters), fitted only to fix the dimensions."""
    return PhysicsForwardModel(calibrate=False, n_rollouts=8).fit(synthetic_pushes(10))


def test_centre_push_moves_straight_without_rotation(model):
    x = np.array([[0.2, -0.1, 0.0]])
    mean, var = model.predict(x, np.array([[1.0, 0.0, 0.5]]))
    assert mean[0, 0] == pytest.approx(0.03, abs=2e-3)  # the push distance, along +x
    assert abs(mean[0, 1]) < 1e-3 and abs(mean[0, 2]) < 5e-3
    # in a rotated box the same object-frame push moves along the box's x axis (world)
    th = np.pi / 2
    m2, _ = model.predict(np.array([[0.0, 0.0, th]]), np.array([[1.0, 0.0, 0.5]]))
    assert m2[0, 1] == pytest.approx(0.03, abs=2e-3) and abs(m2[0, 0]) < 1e-3


def test_off_centre_push_rotates_the_right_way(model):
    x = np.zeros((2, 3))
    # pushing +x on the -x edge: a = 0.1 is near the +y corner -> clockwise (theta < 0)
    mean, _ = model.predict(x, np.array([[1.0, 0.0, 0.1], [1.0, 0.0, 0.9]]))
    assert mean[0, 2] < -0.02 and mean[1, 2] > 0.02
    exact = PhysicsForwardModel(calibrate=False, contact_sd=0.0, friction_sd=0.0,
                                n_rollouts=2).fit(synthetic_pushes(10))
    mean, _ = exact.predict(x, np.array([[1.0, 0.0, 0.1], [1.0, 0.0, 0.9]]))
    np.testing.assert_allclose(mean[0], mean[1] * [1, -1, -1], atol=1e-6)  # mirror image
    # pushing +y on the -y edge: a = 0.1 is near the -x corner; torque r x F =
    # (-w/2)(+F) < 0 -> clockwise as well
    mean, _ = model.predict(x[:1], np.array([[0.0, 1.0, 0.1]]))
    assert mean[0, 1] > 0.01 and mean[0, 2] < -0.02


def test_off_centre_pushes_are_more_uncertain_than_centre_pushes(model):
    x = np.zeros((2, 3))
    _, var = model.predict(x, np.array([[1.0, 0.0, 0.5], [1.0, 0.0, 0.1]]))
    assert var[1, 2] > 10 * var[0, 2]


def test_contact_geometry_of_the_push_convention():
    d, p, nrm, valid = push_contact(np.array([[2.0, 0.0, 0.0], [0.0, -1.0, 0.5],
                                             [0.0, 0.0, 0.3]]), (0.1, 0.2))
    np.testing.assert_allclose(d[:2], [[1, 0], [0, -1]])
    np.testing.assert_allclose(p[:2], [[-0.05, 0.1], [0.0, 0.1]])
    np.testing.assert_allclose(nrm[:2], [[-1, 0], [0, 1]])
    assert valid.tolist() == [True, True, False]


def test_calibration_recovers_push_distance_and_friction():
    truth = PhysicsForwardModel(calibrate=False, push_distance=0.05, contact_friction=0.6,
                                n_rollouts=2)
    data = synthetic_pushes(30, seed=3)
    truth.fit(data)
    g = np.random.default_rng(0)
    ang = g.uniform(-np.pi, np.pi, 30)
    U = np.column_stack([np.cos(ang), np.sin(ang), g.uniform(0.05, 0.95, 30)])
    from mantra.plugins.forward_models.physics import simulate_pushes

    obj = simulate_pushes(U, np.full(30, 0.6), size=(0.1, 0.1), pusher_radius=0.01,
                          push_distance=0.05, speed=0.1, ground_friction=0.5, dt=0.005)
    X = np.zeros((30, 3))
    ds = TransitionDataset(X, U, X + obj, angle_dims=(2,))
    # simulated like the truth above (slow pusher, 5 ms steps)
    m = PhysicsForwardModel(n_rollouts=4, calibration_samples=30, dt=0.005,
                            push_speed=0.1).fit(ds)
    assert m.push_distance_ == pytest.approx(0.05, rel=0.1)
    assert m.contact_friction_ >= 0.45
    mean, var = m.predict(ds.X, ds.U)
    rmse = np.sqrt(np.mean((mean - ds.delta) ** 2, axis=0))
    assert np.all(rmse < 0.3 * ds.delta.std(0)), (rmse, ds.delta.std(0))
    z = (mean - ds.delta) / np.sqrt(var)  # calibrated: residuals within a few sd
    assert np.mean(np.abs(z) < 3) > 0.8


def test_rejects_non_pushing_dimensions():
    g = np.random.default_rng(0)
    ds = TransitionDataset(g.normal(size=(5, 2)), g.normal(size=(5, 3)), g.normal(size=(5, 2)))
    with pytest.raises(ValidationError, match="dx=3"):
        PhysicsForwardModel().fit(ds)
