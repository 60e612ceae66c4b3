"""The quaternion kernels of geometry/so3 against scipy's Rotation (an independent oracle)."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from mantra.geometry import se3, so3

seeds = st.integers(0, 2**31 - 1)


def quats(seed, n=16):
    return Rotation.random(n, random_state=seed).as_quat()


@settings(max_examples=40, deadline=None)
@given(seeds)
def test_product_rotation_and_matrices_match_scipy(seed):
    a, b = quats(seed), quats(seed + 1)
    ab = so3.quat_multiply(a, b)
    ref = (Rotation.from_quat(a) * Rotation.from_quat(b)).as_quat()
    assert np.allclose(np.abs(np.sum(ab * ref, axis=1)), 1.0, atol=1e-12)
    # component-first layout, written into a given array
    out = np.empty((4, len(a)))
    so3.quat_multiply_soa(a.T, b.T, out=out)
    assert np.array_equal(out.T, ab)
    v = np.random.default_rng(seed).normal(size=(len(a), 3))
    assert np.allclose(so3.quat_rotate_soa(a.T, v.T).T, Rotation.from_quat(a).apply(v), atol=1e-12)
    R = so3.quat_to_matrix(a)
    assert np.allclose(R, Rotation.from_quat(a).as_matrix(), atol=1e-12)
    q = so3.matrix_to_quaternion(R)
    assert np.all(q[:, 3] >= 0)
    assert np.allclose(np.abs(np.sum(q * a, axis=1)), 1.0, atol=1e-12)
    assert np.allclose(so3.quat_multiply(so3.quat_conjugate(a), a), [0, 0, 0, 1], atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(seeds)
def test_rotation_error_is_the_rotation_vector_of_rd_rt(seed):
    a, b = quats(seed), quats(seed + 7)
    Ra, Rb = so3.quat_to_matrix(a), so3.quat_to_matrix(b)
    ref = (Rotation.from_quat(a) * Rotation.from_quat(b).inv()).as_rotvec()
    got = so3.rotation_error(Ra, Rb)
    # near pi the axis sign is ambiguous: compare rotations, not vectors
    assert np.allclose(Rotation.from_rotvec(got).as_matrix(), Rotation.from_rotvec(ref).as_matrix(),
                       atol=1e-6)


@settings(max_examples=40, deadline=None)
@given(seeds)
def test_charts_and_mean(seed):
    q = quats(seed)
    w, log_jac = so3.chart_log(q)
    assert np.all(np.linalg.norm(w, axis=1) <= np.pi / 2 + 1e-12)
    back = so3.chart_exp(w)
    assert np.allclose(np.abs(np.sum(back * q, axis=1)), 1.0, atol=1e-12)
    assert np.allclose(w, so3.chart_log(-q)[0])  # q and -q: one rotation
    th = np.linalg.norm(w, axis=1)
    assert np.allclose(log_jac, 2 * np.log(np.sin(th) / th))
    # the left-multiplication matrix applies q0^-1 on the left
    M = so3.left_multiplication_matrix(q[0])
    assert np.allclose(q @ M.T, so3.quat_multiply(so3.quat_conjugate(q[0])[None], q))
    # se3's maps are front ends of the charts
    assert np.array_equal(se3.exp_map(w), back)
    # a tight cluster's mean is its centre, whatever the signs of its members
    c = q[0]
    cl = so3.quat_multiply(c[None], so3.chart_exp(1e-3 * np.random.default_rng(seed).normal(
        size=(50, 3))))
    cl[::2] *= -1
    m = so3.mean_rotation(cl)
    assert m[3] >= 0 and abs(abs(m @ c) - 1.0) < 1e-5
