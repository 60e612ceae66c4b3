"""FK/Jacobian maths: batch == loop (hypothesis), Jacobian == finite differences, pybullet."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mantra.geometry.se3 import matrices_to_poses
from mantra.geometry.so3 import matrix_to_quaternion, quat_to_matrix
from mantra.kinematics import KinematicTree, parse_urdf
from mantra.kinematics.arm import Arm

ARM = Arm.from_pybullet_data("kuka_iiwa")
TREE = ARM.tree


@settings(max_examples=25, deadline=None)
@given(st.integers(1, 12), st.integers(0, 2**31 - 1))
def test_fk_batch_equals_loop(B, seed):
    q = TREE.sample_configurations(B, seed)
    batch = TREE.forward_kinematics(q)
    loop = np.concatenate([TREE.forward_kinematics(qi) for qi in q])
    assert batch.shape == (B, TREE.n_links, 7)
    np.testing.assert_allclose(batch, loop, atol=1e-12)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(
    lambda v: np.linalg.norm(v) > 0.1))
def test_quaternion_matrix_round_trip(v):
    q = np.asarray(v) / np.linalg.norm(v)
    back = matrix_to_quaternion(quat_to_matrix(q))
    assert back[3] >= 0
    # q and -q are one rotation (they differ only in sign when qw = 0)
    assert min(np.abs(back - q).max(), np.abs(back + q).max()) < 1e-10


def test_jacobian_matches_finite_differences():
    q = TREE.sample_configurations(3, 1)
    point = [0.01, -0.02, 0.05]
    J = TREE.jacobian(q, "lbr_iiwa_link_7", point)
    eps = 1e-6
    li = TREE.link_index("lbr_iiwa_link_7")
    for b in range(3):
        for i in range(TREE.n_joints):
            dq = np.zeros(TREE.n_joints)
            dq[i] = eps
            Tp, Tm = TREE.link_matrices(np.stack([q[b] + dq, q[b] - dq]))[:, li]
            pp, pm = Tp[:3, :3] @ point + Tp[:3, 3], Tm[:3, :3] @ point + Tm[:3, 3]
            np.testing.assert_allclose(J[b, :3, i], (pp - pm) / (2 * eps), atol=1e-7)
            dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * eps) @ Tp[:3, :3].T
            w = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
            np.testing.assert_allclose(J[b, 3:, i], w, atol=1e-6)


@pytest.mark.parametrize("name", ["kuka_iiwa", "panda"])
def test_arm_fk_matches_pybullet(name):
    from mantra.kinematics.pybullet_oracle import PybulletFK

    arm = Arm.from_pybullet_data(name)
    tree = KinematicTree(arm.model)  # the whole URDF (panda: fingers too)
    q = tree.sample_configurations(20, 0)
    with PybulletFK(arm.urdf_path, tree.joint_names, tree.link_names) as oracle:
        ref = oracle.link_poses(q)
    ours = tree.forward_kinematics(q)
    assert np.abs(ours[..., :3] - ref[..., :3]).max() < 1e-6
    dq = np.minimum(np.abs(ours[..., 3:] - ref[..., 3:]).max(-1),
                    np.abs(ours[..., 3:] + ref[..., 3:]).max(-1))
    assert dq.max() < 1e-6


def test_arm_parses_even_without_meshes(tmp_path):
    src = ARM.urdf_path
    text = open(src).read().replace('filename="meshes/', 'filename="missing_meshes/')
    p = tmp_path / "iiwa.urdf"
    p.write_text(text)
    arm = Arm(str(p), "lbr_iiwa_link_7")
    assert arm.n_joints == 7
    assert len(arm.missing_meshes) == 8 and "missing_meshes/link_0.stl" in arm.missing_meshes[0]
    assert ARM.missing_meshes == []
    q = TREE.sample_configurations(4, 2)
    np.testing.assert_allclose(arm.wrist_pose(q), ARM.wrist_pose(q), atol=1e-12)
    with pytest.raises(Exception, match="not found"):
        parse_urdf(p)


def test_link_matrices_agree_with_poses_across_chunks():
    import mantra

    hand = mantra.registry.get("hand", "dlr_hit2")()
    q = hand.sample_configurations(2100, 5)  # more than one FK chunk
    np.testing.assert_allclose(hand.forward_kinematics(q),
                               matrices_to_poses(hand.tree.link_matrices(q)), atol=1e-12)


@pytest.mark.parametrize("name", ["wsg50", "kg3", "dlr_hit2", "softhand"])
def test_hand_fk_matches_yourdfpy(name):
    """A second independent oracle: yourdfpy's FK of the same URDF.

    yourdfpy drives mimic joints from their master, so the configurations come from the
    synergy map (which honours the mimic relations).
    """
    import mantra

    yourdfpy = pytest.importorskip("yourdfpy")
    hand = mantra.registry.get("hand", name)()
    robot = yourdfpy.URDF.load(hand.urdf_path, load_meshes=False, build_scene_graph=True)
    q = hand.actuation_to_joints(np.random.default_rng(0).uniform(size=(5, hand.n_actuated)))
    ours = hand.forward_kinematics(q)
    for b in range(len(q)):
        robot.update_cfg(dict(zip(hand.joint_names, q[b], strict=True)))
        T = np.stack([robot.get_transform(frame_to=lk, frame_from=hand.base_link)
                      for lk in hand.link_names])
        ref = matrices_to_poses(T)
        np.testing.assert_allclose(ours[b, :, :3], ref[:, :3], atol=1e-9)
        d = np.minimum(np.abs(ours[b, :, 3:] - ref[:, 3:]).max(-1),
                       np.abs(ours[b, :, 3:] + ref[:, 3:]).max(-1))
        assert d.max() < 1e-9
