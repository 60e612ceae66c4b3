import numpy as np

import mantra
from mantra.testing import parametrize_with_checks

Hand = mantra.registry.get("hand", "softhand")


@parametrize_with_checks([Hand])
def test_conformance(component, check):
    check(component)


def test_nineteen_joints_one_synergy():
    hand = Hand()
    assert hand.n_joints == 19 and hand.n_actuated == 1
    assert hand.synergy_matrix.shape == (19, 1)


def test_synergy_closes_monotonically():
    hand = Hand()
    a = np.linspace(0, 1, 11)[:, None]
    tips = [hand.link_index(f"{f}_tip") for f in ("index", "middle", "ring", "little")]
    palm = hand.palm_pose()[:3]
    d = np.linalg.norm(hand.forward_kinematics(hand.actuation_to_joints(a))[:, tips, :3] - palm,
                       axis=-1)
    assert np.all(np.diff(d, axis=0) < 1e-9)  # fingertips approach the palm as a grows


def test_open_hand_is_spread_and_grasp_is_not():
    hand = Hand()
    i, lt = hand.joint_index("index_abduction_joint"), hand.joint_index("little_abduction_joint")
    q_open, q_grasp = hand.pregrasp_configuration(), hand.grasp_configuration()
    assert q_open[i] > 0 > q_open[lt]
    assert np.isclose(q_grasp[i], 0.0) and np.isclose(q_grasp[lt], 0.0)


def test_thumb_opposes_the_fingers():
    """Closing, the thumb's pad faces the fingers (+y) in front of the palm (+z): it does not
    sweep across the palm with its pad sideways (the defect of the first model)."""
    from scipy.spatial.transform import Rotation

    hand = Hand()
    a = np.linspace(0.5, 1.0, 6)[:, None]
    P = hand.link_poses(hand.actuation_to_joints(a), ["thumb_distal", "thumb_tip"])
    pad = -Rotation.from_quat(P[:, 0, 3:]).apply([1.0, 0.0, 0.0])  # flexion side, link -x
    assert np.all(pad[:, 1] > 0.3)
    assert np.all(P[:, 1, 2] > 0.02)  # the tip is in front of the palm
