"""Batched DLS IK (Alg. 4): golden targets from FK of random configurations are recovered."""

import numpy as np
import pytest

from mantra.errors import KinematicsError
from mantra.geometry.so3 import quat_to_matrix
from mantra.kinematics.arm import Arm, pose_to_matrix
from mantra.kinematics.ik import solve_ik
from mantra.motion import reach_trajectory, trajectory_arrays


@pytest.fixture(scope="module")
def iiwa():
    return Arm.from_pybullet_data("kuka_iiwa")


def _pose_errors(arm, q, X):
    W = arm.wrist_pose(q)
    pe = np.linalg.norm(W[:, :3] - X[:, :3], axis=1)
    R1, R2 = quat_to_matrix(W[:, 3:]), quat_to_matrix(X[:, 3:])
    cos = (np.trace(R1 @ np.swapaxes(R2, 1, 2), axis1=1, axis2=2) - 1) / 2
    return pe, np.arccos(np.clip(cos, -1, 1))


@pytest.mark.parametrize("name", ["kuka_iiwa", "panda"])
def test_golden_targets_recovered(name):
    arm = Arm.from_pybullet_data(name)
    q_true = arm.tree.sample_configurations(200, 7)
    X = arm.wrist_pose(q_true)
    res = arm.inverse_kinematics(X, rng=0)
    assert res.success.mean() >= 0.95
    pe, re = _pose_errors(arm, res.q, X)
    assert np.all(pe[res.success] < 1e-3) and np.all(re[res.success] < 1e-2)
    lim = arm.joint_limits
    assert np.all(res.q >= lim[:, 0]) and np.all(res.q <= lim[:, 1])


def test_warm_start_near_solution_converges_fast(iiwa):
    q_true = iiwa.tree.sample_configurations(50, 3)
    X = iiwa.wrist_pose(q_true)
    res = iiwa.inverse_kinematics(X, q_true + 0.05, restarts=0, max_iter=30)
    assert res.success.all()


def test_unreachable_target_fails(iiwa):
    X = np.array([[3.0, 0, 0.5, 0, 0, 0, 1]])
    res = iiwa.inverse_kinematics(X, restarts=1, max_iter=50)
    assert not res.success[0] and res.position_error[0] > 1.0


def test_position_only(iiwa):
    q_true = iiwa.tree.sample_configurations(20, 4)
    X = iiwa.wrist_pose(q_true)
    X[:, 3:] = [0, 0, 0, 1]  # orientation ignored
    res = iiwa.inverse_kinematics(X, position_only=True, rng=0)
    assert res.success.mean() >= 0.95


def test_bad_targets_rejected(iiwa):
    with pytest.raises(KinematicsError, match=r"\(B, 7\)"):
        solve_ik(iiwa.tree, "lbr_iiwa_link_7", np.zeros((2, 6)))
    with pytest.raises(KinematicsError, match="unknown link"):
        solve_ik(iiwa.tree, "flange", np.zeros((1, 7)) + [0, 0, 0, 0, 0, 0, 1])


def test_mount_transform_is_applied():
    mount = np.array([0, 0, 0.1, 0, 0, 0.7071067811865476, 0.7071067811865476])
    arm = Arm.from_pybullet_data("kuka_iiwa", mount=mount)
    bare = Arm.from_pybullet_data("kuka_iiwa")
    q = arm.tree.sample_configurations(5, 0)
    T = np.stack([pose_to_matrix(p) for p in bare.wrist_pose(q)]) @ pose_to_matrix(mount)
    np.testing.assert_allclose(arm.wrist_pose(q)[:, :3], T[:, :3, 3], atol=1e-12)
    res = arm.inverse_kinematics(arm.wrist_pose(q), rng=0)
    assert res.success.all()


def test_reach_to_grasp_trajectory_reachability(iiwa):
    q_grasp_arm = np.array([0.2, 0.6, 0.0, -1.2, 0.0, 0.9, 0.0])
    wrist = iiwa.wrist_pose(q_grasp_arm)[0]
    traj = reach_trajectory(wrist, [0.0], [1.0], approach_distance=0.1, lift_height=0.1)
    poses, _ = trajectory_arrays(traj)
    r = iiwa.trajectory_reachable(poses, q_grasp_arm + 0.1)
    assert r.reachable and r.success.all() and r.max_joint_jump < 0.5
    far = poses.copy()
    far[:, 0] += 2.0  # out of the arm's reach
    assert not iiwa.trajectory_reachable(far, max_iter=60, restarts=1).reachable
    both = iiwa.trajectories_reachable(np.stack([poses, far]), max_iter=100, restarts=2)
    assert both.tolist() == [True, False]


def test_arm_base_pose_in_the_world():
    base = np.array([1.0, -0.5, 0.2, 0, 0, 0.3826834323650898, 0.9238795325112867])  # 45 deg yaw
    arm = Arm.from_pybullet_data("kuka_iiwa", base=base)
    bare = Arm.from_pybullet_data("kuka_iiwa")
    q = arm.tree.sample_configurations(20, 9)
    W, W0 = arm.wrist_pose(q), bare.wrist_pose(q)
    Tb = pose_to_matrix(base)
    np.testing.assert_allclose(W[:, :3], W0[:, :3] @ Tb[:3, :3].T + Tb[:3, 3], atol=1e-12)
    np.testing.assert_allclose(arm.to_base_frame(W), W0, atol=1e-9)
    res = arm.inverse_kinematics(W, rng=0)
    assert res.success.mean() >= 0.9


def test_joint_weights_and_gain(iiwa):
    q_true = iiwa.tree.sample_configurations(30, 11)
    X = iiwa.wrist_pose(q_true)
    q0 = np.clip(q_true + 0.1, iiwa.joint_limits[:, 0], iiwa.joint_limits[:, 1])
    heavy = np.ones(7)
    heavy[0] = 1e4  # joint 1 nearly frozen by the weighted pseudo-inverse (eq. 4.28)
    one = iiwa.inverse_kinematics(X, q0, restarts=0, max_iter=1, joint_weights=heavy)
    plain = iiwa.inverse_kinematics(X, q0, restarts=0, max_iter=1)
    moved_heavy = np.abs(one.q[:, 0] - q0[:, 0]).mean()
    assert moved_heavy < 0.1 * np.abs(plain.q[:, 0] - q0[:, 0]).mean()
    assert np.abs(one.q[:, 1:] - q0[:, 1:]).mean() > 10 * moved_heavy
    res = iiwa.inverse_kinematics(X, q0, gain=[1, 1, 1, 0.8, 0.8, 0.8], rng=0)
    assert res.success.mean() >= 0.9
    with pytest.raises(KinematicsError, match="'gain'"):
        iiwa.inverse_kinematics(X, gain=-1.0)
    with pytest.raises(KinematicsError, match="'joint_weights'"):
        iiwa.inverse_kinematics(X, joint_weights=np.ones(3))


def test_arm_errors(iiwa):
    with pytest.raises(KinematicsError, match="available: kuka_iiwa, panda"):
        Arm.from_pybullet_data("ur5")
    with pytest.raises(KinematicsError, match="unknown link 'flange'"):
        Arm(iiwa.urdf_path, "flange")
    with pytest.raises(KinematicsError, match="mount"):
        Arm.from_pybullet_data("kuka_iiwa", mount=np.eye(3))
    with pytest.raises(KinematicsError, match="waypoints"):
        iiwa.trajectory_reachable(np.zeros((3, 6)))
    with pytest.raises(KinematicsError, match="NaN"):
        iiwa.wrist_pose(np.full(7, np.nan))
