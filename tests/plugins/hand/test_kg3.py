import numpy as np
import pytest

import mantra
from mantra.grasp.execution import grasp_trial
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


def test_finger_link_normals_in_wrist_frame_face_each_other_half_closed():
    hand = Hand()
    q = hand.actuation_to_joints([0.4, 0.4, 0.4])
    # inner face of a distal phalanx: local -x side (towards the thumb for finger 1)
    p, n = hand.sample_link_surface("finger_1_distal", 200, 0)
    inner = n[:, 0] < -0.99
    pw, nw = hand.link_points_in_wrist(q, "finger_1_distal", p[inner], n[inner])
    assert pw.shape == (1, int(inner.sum()), 3)
    assert np.all(nw[0, :, 0] < 0)  # finger 1 sits at +x and its pad faces -x
    p3, n3 = hand.sample_link_surface("finger_3_distal", 200, 0)
    inner3 = n3[:, 0] < -0.99
    _, nw3 = hand.link_points_in_wrist(q, "finger_3_distal", p3[inner3], n3[inner3])
    assert np.all(nw3[0, :, 0] > 0)  # the thumb's pad faces +x: the pads oppose


@pytest.mark.sim
def test_three_finger_top_grasp_of_a_box_lifts_it_in_pybullet():
    from mantra.motion import reach_trajectory
    from mantra.objects import get_object

    hand = Hand()
    wrist = np.array([0.0, 0.0, 0.17, 1.0, 0.0, 0.0, 0.0])  # palm 4 cm above the box
    q_close = hand.actuation_to_joints([0.6, 0.6, 0.6])[0]
    traj = reach_trajectory(wrist, hand.pregrasp_configuration(), q_close, approach_distance=0.1, reach_only=True)
    backend = mantra.registry.get("backend", "pybullet")()
    try:
        out = grasp_trial(backend, get_object("box_050_050_050"), hand, traj, q_close)
    finally:
        backend.close()
    assert out.success, out.reason
