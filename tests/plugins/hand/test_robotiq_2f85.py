"""The built-in Robotiq 2F-85 (pybullet-grasper's published URDF, used as it is)."""

import numpy as np

import mantra
from mantra.testing import parametrize_with_checks

ROBOTIQ = mantra.registry.get("hand", "robotiq_2f85")


@parametrize_with_checks([ROBOTIQ])
def test_conformance(component, check):
    check(component)


def test_robotiq_root_is_its_base_and_its_pads_close_along_y():
    hand = ROBOTIQ()
    assert "world" not in hand.link_names and "forward_joint" not in hand.joint_names
    assert hand.joint_names[0] == "finger_joint" and hand.n_joints == 6
    i, j = hand.link_index("left_inner_finger_pad"), hand.link_index("right_inner_finger_pad")
    fk_open = hand.forward_kinematics(hand.pregrasp_configuration())[0]
    fk_closed = hand.forward_kinematics(hand.grasp_configuration())[0]
    gap_open = abs(fk_open[i, 1] - fk_open[j, 1])
    gap_closed = abs(fk_closed[i, 1] - fk_closed[j, 1])
    # 85 mm stroke: the pad frames (pads 5.2 mm thick) are 92 mm apart open
    assert 0.09 < gap_open < 0.095 and gap_closed < 0.01
    assert np.allclose(fk_open[[i, j], 0], 0.0, atol=1e-6)  # the pads stay in the y-z plane
    assert np.allclose(hand.palm_pose(), [0, 0, 0.0903, 0, 0, 0, 1])
    assert float(hand.mimic_residual(hand.grasp_configuration()).max()) < 1e-12
