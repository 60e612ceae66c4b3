import numpy as np

import mantra
from mantra.testing import parametrize_with_checks

Hand = mantra.registry.get("hand", "dlr_hit2")
FINGERS = ("index", "middle", "ring", "little", "thumb")


@parametrize_with_checks([Hand])
def test_conformance(component, check):
    check(component)


def test_twenty_joints_fifteen_doa():
    hand = Hand()
    assert hand.n_joints == 20 and hand.n_actuated == 15
    assert len([lk for lk in hand.link_names if lk.endswith("_tip")]) == 5


def test_distal_joint_is_coupled_to_middle_joint():
    hand = Hand()
    a = np.random.default_rng(0).uniform(size=(50, 15))
    q = hand.actuation_to_joints(a)
    for f in FINGERS:
        assert np.allclose(q[:, hand.joint_index(f"{f}_distal_joint")],
                           q[:, hand.joint_index(f"{f}_middle_joint")])
    mimic = {j.name: j.mimic_joint for j in hand.model.joints if j.mimic_joint}
    assert mimic == {f"{f}_distal_joint": f"{f}_middle_joint" for f in FINGERS}


def test_flexion_curls_fingers_in_front_of_the_palm():
    hand = Hand()
    tips = [hand.link_index(f"{f}_tip") for f in FINGERS]
    z_open = hand.forward_kinematics(hand.pregrasp_configuration())[0, tips, 2]
    z_grasp = hand.forward_kinematics(hand.grasp_configuration())[0, tips, 2]
    assert np.all(z_grasp > z_open + 0.02)  # towards +z, the approach axis / palm normal


def test_fk_matches_pybullet_on_a_large_batch():
    from mantra.kinematics.pybullet_oracle import PybulletFK

    hand = Hand()
    q = hand.sample_configurations(200, 3)
    with PybulletFK(hand.urdf_path, hand.joint_names, hand.link_names) as oracle:
        ref = oracle.link_poses(q)
    assert np.abs(hand.forward_kinematics(q)[..., :3] - ref[..., :3]).max() < 1e-6
