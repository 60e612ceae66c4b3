import numpy as np
import pytest

import mantra
from mantra.grasp.execution import grasp_trial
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


def test_jaw_frames_match_pybullet_wsg50_sdf():
    """Our jaw frames sit where pybullet_data's WSG 50 SDF puts its gripper links."""
    import os

    import pybullet as pb
    import pybullet_data

    hand = Hand()
    ours = hand.forward_kinematics(np.zeros(hand.n_joints))[0]
    cid = pb.connect(pb.DIRECT)
    try:
        body = pb.loadSDF(os.path.join(pybullet_data.getDataPath(),
                                       "gripper/wsg50_one_motor_gripper_new_free_base.sdf"),
                          physicsClientId=cid)[0]
        links = {pb.getJointInfo(body, i, physicsClientId=cid)[12].decode(): i
                 for i in range(pb.getNumJoints(body, physicsClientId=cid))}
        base = np.array(pb.getLinkState(body, links["base_link"], physicsClientId=cid)[4])
        for sdf_link, our_link in (("gripper_left", "left_finger"), ("gripper_right", "right_finger")):
            st = pb.getLinkState(body, links[sdf_link], computeForwardKinematics=1,
                                 physicsClientId=cid)
            np.testing.assert_allclose(np.array(st[4]) - base, ours[hand.link_index(our_link), :3],
                                       atol=1e-6)
            q_sdf, q_ours = np.array(st[5]), ours[hand.link_index(our_link), 3:]
            assert min(np.abs(q_sdf - q_ours).max(), np.abs(q_sdf + q_ours).max()) < 1e-5
    finally:
        pb.disconnect(cid)


@pytest.mark.sim
def test_top_grasp_of_a_box_lifts_it_in_pybullet():
    from mantra.motion import reach_trajectory
    from mantra.objects import get_object

    hand = Hand()
    # wrist +z (approach) pointing down; finger pads end 1 cm above the table
    wrist = np.array([0.0, 0.0, 0.1635, 1.0, 0.0, 0.0, 0.0])
    traj = reach_trajectory(wrist, hand.pregrasp_configuration(), hand.grasp_configuration(),
                            approach_distance=0.1, reach_only=True)
    backend = mantra.registry.get("backend", "pybullet")()
    try:
        out = grasp_trial(backend, get_object("box_050_050_050"), hand, traj,
                                  hand.grasp_configuration())
    finally:
        backend.close()
    assert out.success, out.reason
    assert out.slip < 0.01 and out.max_penetration < 0.01
