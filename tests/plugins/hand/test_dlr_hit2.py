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
    """The four long fingers curl towards +z; the opposed thumb starts in front of the
    palm and closes towards the fingers (test_thumb_opposes_the_fingers)."""
    hand = Hand()
    tips = [hand.link_index(f"{f}_tip") for f in FINGERS if f != "thumb"]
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


def _pinch_height(tree):
    """Highest midpoint (m, in front of the palm) of thumb and index fingertips 6-8 cm
    apart with their pads (the flexion side, distal link -x) facing each other."""
    from scipy.spatial.transform import Rotation

    s = np.linspace(0.0, 1.57, 24)
    th, ix_ = (g.ravel() for g in np.meshgrid(s, s, indexing="ij"))
    q = np.zeros((len(th), tree.n_joints))
    for f, v in (("thumb", th), ("index", ix_)):
        for j in ("proximal", "middle", "distal"):
            q[:, tree.joint_index(f"{f}_{j}_joint")] = v
    P = tree.forward_kinematics(q)
    ix = tree.link_names.index
    tt, it = P[:, ix("thumb_tip"), :3], P[:, ix("index_tip"), :3]
    pt = -Rotation.from_quat(P[:, ix("thumb_distal"), 3:]).apply([1.0, 0.0, 0.0])
    pi = -Rotation.from_quat(P[:, ix("index_distal"), 3:]).apply([1.0, 0.0, 0.0])
    d = np.linalg.norm(it - tt, axis=1)
    u = (it - tt) / d[:, None]
    facing = np.minimum(np.einsum("ij,ij->i", pt, u), np.einsum("ij,ij->i", pi, -u))
    ok = (d > 0.06) & (d < 0.08) & (facing > 0.5)
    return float(((tt + it) / 2)[ok, 2].max()) if ok.any() else -np.inf


def test_thumb_opposes_the_fingers():
    """Thumb and index fingertips pinch a 6 cm object with their pads facing each other
    well in front of the palm (its midpoint >= 6.5 cm from the palm face): the opposed
    thumb. The first model's thumb lay in the palm plane and swept 1-2 cm in front of
    the palm, so such a pinch was at most 5 cm out and the object hit the palm."""
    hand = Hand()
    assert _pinch_height(hand.tree) > 0.065
    # and closing along the hand's own synergy, the thumb tip moves towards the index tip
    a0, a1 = np.array(hand.pregrasp_actuation), np.array(hand.grasp_actuation)
    A = a0 + np.linspace(0.0, 1.0, 6)[:, None] * (a1 - a0)
    P = hand.link_poses(hand.actuation_to_joints(A), ["thumb_tip", "index_tip"])
    gap = np.linalg.norm(P[:, 0, :3] - P[:, 1, :3], axis=1)
    assert np.all(np.diff(gap) < 0)
    assert np.all(P[:, 0, 2] > 0.03)  # the thumb tip stays in front of the palm
