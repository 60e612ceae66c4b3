"""Reach-to-grasp trajectories: approach along +z of the wrist, close in place, lift."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mantra
from mantra.errors import ValidationError
from mantra.motion import reach_trajectory, trajectory_arrays


def test_waypoints_of_a_wsg50_grasp():
    hand = mantra.registry.get("hand", "wsg50")()
    quat = Rotation.from_euler("x", 180, degrees=True).as_quat()  # approach from the top
    wrist = np.concatenate([[0.5, 0.1, 0.3], quat])
    traj = reach_trajectory(wrist, hand.pregrasp_configuration(), hand.grasp_configuration(),
                            approach_distance=0.1, lift_height=0.15)
    poses, qs = trajectory_arrays(traj)
    assert len(traj) == 1 + 5 + 3 + 3 and poses.shape == (12, 7) and qs.shape == (12, 2)
    # pre-grasp is 0.1 m back along the approach axis: wrist +z points down, so it is above
    np.testing.assert_allclose(poses[0, :3], [0.5, 0.1, 0.4], atol=1e-12)
    np.testing.assert_allclose(poses[5, :3], wrist[:3], atol=1e-12)
    np.testing.assert_allclose(qs[:6], np.tile(hand.pregrasp_configuration(), (6, 1)))
    np.testing.assert_allclose(qs[8], hand.grasp_configuration())
    np.testing.assert_allclose(poses[-1, :3], [0.5, 0.1, 0.45], atol=1e-12)
    assert np.all(np.diff(poses[:6, 2]) < 0) and np.all(np.diff(poses[8:, 2]) > 0)
    reach = reach_trajectory(wrist, hand.pregrasp_configuration(), hand.grasp_configuration(),
                             approach_distance=0.1, reach_only=True)
    assert len(reach) == 6 and all(np.allclose(a[0], b[0]) for a, b in zip(reach, traj[:6], strict=True))


def test_bad_input():
    with pytest.raises(ValidationError, match="approach_distance"):
        reach_trajectory([0, 0, 0, 0, 0, 0, 1], [0.0], [1.0], approach_distance=-1)
    with pytest.raises(ValidationError, match="q_pregrasp"):
        reach_trajectory([0, 0, 0, 0, 0, 0, 1], [0.0], [1.0, 2.0])
