import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from mantra.errors import ValidationError
from mantra.geometry import se3

seeds = st.integers(0, 2**31 - 1)


def poses(seed, n=4):
    return se3.random_poses(n, seed)


@settings(max_examples=50, deadline=None)
@given(seeds)
def test_inverse_and_identity(seed):
    a = poses(seed)
    e = se3.compose(a, se3.inverse(a))
    assert np.allclose(e[:, :3], 0, atol=1e-12)
    assert np.allclose(se3.quat_angle(e[:, 3:], se3.identity(4)[:, 3:]), 0, atol=1e-6)


@settings(max_examples=50, deadline=None)
@given(seeds)
def test_associativity_and_matrix_agreement(seed):
    a, b, c = poses(seed), poses(seed + 1), poses(seed + 2)
    lhs = se3.compose(se3.compose(a, b), c)
    rhs = se3.compose(a, se3.compose(b, c))
    assert np.allclose(se3.to_matrix(lhs), se3.to_matrix(rhs), atol=1e-10)
    assert np.allclose(se3.to_matrix(se3.compose(a, b)),
                       se3.to_matrix(a) @ se3.to_matrix(b), atol=1e-10)
    assert np.allclose(se3.to_matrix(se3.from_matrix(se3.to_matrix(a))), se3.to_matrix(a))


@settings(max_examples=50, deadline=None)
@given(seeds)
def test_relative_pose_eq_5_11(seed):
    v, s = poses(seed), poses(seed + 7)
    u = se3.relative(v, s)
    assert np.allclose(se3.to_matrix(se3.compose(v, u)), se3.to_matrix(s), atol=1e-10)


@settings(max_examples=50, deadline=None)
@given(seeds)
def test_batch_equals_loop(seed):
    a, b = poses(seed, 6), poses(seed + 3, 6)
    pts = np.random.default_rng(seed).normal(size=(6, 5, 3))
    batch = se3.compose(a, b)
    tp = se3.transform_points(a, pts)
    for i in range(6):
        assert np.allclose(se3.compose(a[i], b[i]), batch[i])
        assert np.allclose(se3.transform_points(a[i], pts[i]), tp[i])
    # one pose broadcasts over a batch
    assert np.allclose(se3.compose(a[0], b), se3.compose(np.repeat(a[:1], 6, 0), b))


@settings(max_examples=100, deadline=None)
@given(arrays(float, (3,), elements=st.floats(-1.5, 1.5)))
def test_log_exp_round_trip(w):
    if np.linalg.norm(w) > np.pi / 2 - 1e-6:
        w = w / np.linalg.norm(w) * (np.pi / 2 - 1e-3)
    q = se3.exp_map(w)
    assert np.isclose(np.linalg.norm(q), 1)
    assert np.allclose(se3.log_map(q), w, atol=1e-9)


@settings(max_examples=50, deadline=None)
@given(seeds)
def test_log_map_sign_invariant_half_angle(seed):
    q = Rotation.random(8, random_state=seed).as_quat()
    w1, w2 = se3.log_map(q), se3.log_map(-q)
    assert np.allclose(w1, w2, atol=1e-9)  # q and -q: one rotation, one tangent vector
    assert np.all(np.linalg.norm(w1, axis=1) <= np.pi / 2 + 1e-9)
    # half-angle convention: |w| = theta / 2
    theta = Rotation.from_quat(q).magnitude()
    assert np.allclose(np.linalg.norm(w1, axis=1), theta / 2)
    back = se3.exp_map(w1)
    assert np.allclose(se3.quat_angle(back, q), 0, atol=1e-6)


def test_bad_input_is_a_clear_error():
    with pytest.raises(ValidationError, match=r"shape \(N, 7\)"):
        se3.compose(np.zeros((3, 6)), se3.identity(3))
    with pytest.raises(ValidationError, match="NaN"):
        se3.validate_poses(np.full((2, 7), np.nan))
    with pytest.raises(ValidationError, match="zero quaternion"):
        se3.validate_poses(np.zeros((1, 7)))
    with pytest.raises(ValidationError, match="cannot compose"):
        se3.compose(se3.identity(2), se3.identity(3))
