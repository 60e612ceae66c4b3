import numpy as np

import mantra
from mantra.testing import parametrize_with_checks

Hand = mantra.registry.get("hand", "wsg50")


@parametrize_with_checks([Hand])
def test_conformance(component, check):
    check(component)


def _gap(hand, q):
    poses = hand.forward_kinematics(q)
    left = poses[:, hand.link_index("left_fingertip"), :3]
    right = poses[:, hand.link_index("right_fingertip"), :3]
    return right[:, 0] - left[:, 0], left, right


def test_stroke_is_110_mm_and_jaws_close_along_x():
    hand = Hand()
    gap_open, left, right = _gap(hand, hand.pregrasp_configuration())
    assert np.isclose(gap_open[0], 0.110, atol=1e-9)
    gap_closed, left_c, right_c = _gap(hand, hand.grasp_configuration())
    assert np.isclose(gap_closed[0], 0.0, atol=1e-9)
    # jaws move only along x, symmetric about the approach axis
    assert np.allclose(left[:, 1:], left_c[:, 1:]) and np.allclose(left_c[:, 0], -right_c[:, 0])


def test_one_doa_couples_both_jaws():
    hand = Hand()
    q = hand.actuation_to_joints(np.linspace(0, 1, 5)[:, None])
    assert np.allclose(q[:, 0], q[:, 1])
    assert np.all(np.diff(q[:, 0]) > 0)


def test_fingertips_lie_ahead_along_approach_axis():
    hand = Hand()
    _, left, _ = _gap(hand, hand.pregrasp_configuration())
    assert left[0, 2] > hand.palm_pose()[2] > 0
