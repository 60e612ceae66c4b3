import numpy as np

import mantra
from mantra.testing import parametrize_with_checks

Hand = mantra.registry.get("hand", "kg3")


@parametrize_with_checks([Hand])
def test_conformance(component, check):
    check(component)


def test_three_fingers_two_joints_one_doa_each():
    hand = Hand()
    assert hand.n_joints == 6 and hand.n_actuated == 3
    S = hand.synergy_matrix
    # each DoA drives exactly the two joints of its finger
    assert np.all((S != 0).sum(axis=0) == 2) and np.all((S != 0).sum(axis=1) == 1)


def test_closing_moves_fingertips_towards_the_approach_axis():
    hand = Hand()
    tips = [hand.link_index(f"finger_{i}_tip") for i in (1, 2, 3)]
    r_open = np.linalg.norm(hand.forward_kinematics(hand.pregrasp_configuration())[0, tips, :2], axis=1)
    r_grasp = np.linalg.norm(hand.forward_kinematics(hand.grasp_configuration())[0, tips, :2], axis=1)
    assert np.all(r_grasp < r_open)


def test_finger_actuation_is_independent():
    hand = Hand()
    q = hand.actuation_to_joints([1.0, 0.0, 0.0])
    tip1, tip3 = hand.link_index("finger_1_tip"), hand.link_index("finger_3_tip")
    base = hand.forward_kinematics(hand.actuation_to_joints([0.0, 0.0, 0.0]))
    moved = hand.forward_kinematics(q)
    assert not np.allclose(base[0, tip1], moved[0, tip1])
    assert np.allclose(base[0, tip3], moved[0, tip3])
