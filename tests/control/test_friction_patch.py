"""The friction-patch push world (Experiments 3-4): behaviour, not constants."""

import numpy as np
import pytest

from mantra.control.friction_patch import FrictionPatchWorld, patch_random_pushes
from mantra.control.planar_push import PlanarPushModel
from mantra.errors import ValidationError

RIGHT = np.array([1.0, 0.0, 0.5])


def _push_many(world, x, u, n):
    x = np.asarray(x, dtype=float)
    for _ in range(n):
        x = world.step(x, u)
    return x


def test_off_the_patch_a_push_through_the_centre_translates_like_the_analytic_world():
    w = FrictionPatchWorld(push_length=0.03, half_extents=(0.05, 0.05), seed=1)
    ref = PlanarPushModel(push_length=0.03, through_centre=True)
    rng = np.random.default_rng(0)
    X = np.column_stack([rng.uniform(-0.5, -0.2, 20), rng.uniform(-0.3, 0.3, 20),
                         rng.uniform(-np.pi, np.pi, 20)])
    d = rng.normal(size=(20, 2))
    U = np.column_stack([d / np.linalg.norm(d, axis=1, keepdims=True), rng.uniform(0, 1, 20)])
    np.testing.assert_allclose(w.push(X, U, w._noise(20)), ref.dynamics(X, U)[0], atol=1e-12)
    mean, var = w.dynamics(X, U)
    assert np.all(var < 1e-20)  # no noise off the patch


def test_the_world_executes_only_the_direction():
    w = FrictionPatchWorld(seed=0)
    a = w.step([0.0, 0.0, 0.0], [0.1, 0.1, 0.0])
    b = w.step([0.0, 0.0, 0.0], [0.9, 0.9, 1.0])
    np.testing.assert_allclose(a, b)
    assert np.linalg.norm(a[:2]) == pytest.approx(w.params.push_length)
    np.testing.assert_allclose(w.step([0.1, 0.2, 0.3], [0.0, 0.0, 0.5]), [0.1, 0.2, 0.3])


def test_a_uniform_patch_under_the_whole_box_changes_nothing():
    # quasi-static: scaling every support point's friction scales the limit surface only
    w = FrictionPatchWorld(patch_roughness=0.0, patch_radius=0.3, seed=0)
    x = np.array([[0.3, 0.0, 0.4]])
    off = FrictionPatchWorld(patch_roughness=0.0, patch_centre=(5.0, 5.0))
    np.testing.assert_allclose(w.push(x, RIGHT[None]), off.push(x, RIGHT[None]), atol=1e-12)


def test_straddling_the_patch_edge_turns_the_box_towards_it():
    # the box's upper half on a high-friction patch: the centre of friction moves up and a
    # push through the centre along +x passes below it
    w = FrictionPatchWorld(patch_roughness=0.0, patch_centre=(0.0, 0.1), patch_radius=0.1)
    up = w.push(np.array([[0.0, 0.0, 0.0]]), RIGHT[None])[0]
    w2 = FrictionPatchWorld(patch_roughness=0.0, patch_centre=(0.0, -0.1), patch_radius=0.1)
    down = w2.push(np.array([[0.0, 0.0, 0.0]]), RIGHT[None])[0]
    assert abs(up[2]) > 0.01
    assert np.sign(up[2]) == -np.sign(down[2])
    assert up[2] == pytest.approx(-down[2])
    # the side on the patch drags, so the nose turns towards the patch: counter-clockwise
    assert up[2] > 0


def test_the_rough_patch_makes_pushes_noisy_and_only_there():
    w = FrictionPatchWorld(seed=3)
    X = np.array([[0.3, 0.0, 0.0], [0.0, 0.0, 0.0], [0.6, 0.2, 0.0]])
    _, var = w.dynamics(X, np.tile(RIGHT, (3, 1)))
    assert var[0, 2] > 1e-5 and var[0, 1] > 1e-8  # a random turn and sideways drift
    assert np.all(var[1:] < 1e-20)
    assert w.patch_fraction(X)[0] == 1.0 and w.patch_fraction(X)[1] == 0.0
    assert list(w.on_patch(X)) == [True, False, False]


def test_crossing_the_patch_leaves_an_orientation_error_that_pushes_off_it_cannot_undo():
    errs = []
    for seed in range(8):
        w = FrictionPatchWorld(seed=seed)
        x = _push_many(w, [0.0, 0.0, 0.0], RIGHT, 30)  # 0.6 m straight over the patch
        errs.append(abs(x[2]))
        assert not w.on_patch(x[None])[0]
        # more pushes off the patch, in any direction, keep the orientation
        y = x
        for u in ([1.0, 0.3, 0.5], [-0.2, 1.0, 0.5], [0.0, -1.0, 0.5]):
            y = w.step(y, u)
        assert y[2] == pytest.approx(x[2], abs=1e-12)
    assert np.mean(errs) > np.radians(1.0)
    # a path beside the patch: no turn at all
    w = FrictionPatchWorld(seed=0)
    x = _push_many(w, [0.0, 0.25, 0.0], RIGHT, 30)
    assert x[2] == pytest.approx(0.0, abs=1e-12)


def test_seeded_worlds_repeat_and_bad_input_is_rejected():
    a = _push_many(FrictionPatchWorld(seed=5), [0.15, 0.02, 0.0], RIGHT, 12)
    b = _push_many(FrictionPatchWorld(seed=5), [0.15, 0.02, 0.0], RIGHT, 12)
    np.testing.assert_array_equal(a, b)
    with pytest.raises(ValidationError, match="finite"):
        FrictionPatchWorld().step([np.nan, 0, 0], RIGHT)
    with pytest.raises(ValidationError, match=r"\(B, 3\)"):
        FrictionPatchWorld().dynamics(np.zeros((2, 3)), np.zeros((3, 3)))


def test_random_pushes_reset_in_the_workspace_and_store_unit_directions():
    w = FrictionPatchWorld(seed=0)
    ds = patch_random_pushes(60, w, workspace=(-0.1, 0.7, -0.3, 0.3), reset_every=10, seed=0)
    assert ds.n == 60
    np.testing.assert_allclose(np.linalg.norm(ds.U[:, :2], axis=1), 1.0)
    step = np.linalg.norm(ds.X_next[:, :2] - ds.X[:, :2], axis=1)
    off = ~w.on_patch(ds.X) & (w.patch_fraction(ds.X) == 0)
    np.testing.assert_allclose(step[off], w.params.push_length)
    assert np.all(ds.X[::10, 2] == 0.0)
