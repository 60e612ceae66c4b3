"""The Jaco hand (Kinova KG-3) from dm_control's published MJCF (issue 26): a hand declared
by ``mjcf_file``, converted by ``mantra.kinematics.mjcf``, that grasps in MuJoCo."""

import hashlib
from pathlib import Path

import numpy as np
import pytest

import mantra
from mantra.grasp.execution import grasp_trial
from mantra.testing import parametrize_with_checks

pytest.importorskip("mujoco")

Hand = mantra.registry.get("hand", "jaco_hand")
FOLDER = Path(mantra.plugins.__file__).parent / "hands" / "published" / "jaco_hand"


@parametrize_with_checks([Hand])
def test_conformance(component, check):
    check(component)


def test_vendored_files_are_the_published_ones():
    """Every file copied out of the dm-control wheel has the sha256 it had there."""
    listed = dict(reversed(line.split(maxsplit=1)) for line in
                  (FOLDER / "SHA256SUMS").read_text().splitlines() if line)
    assert {n.removeprefix("./") for n in listed} >= {"jaco_hand.xml", "common.xml"}
    for name, digest in listed.items():
        assert hashlib.sha256((FOLDER / name).read_bytes()).hexdigest() == digest, name
    assert (FOLDER / "LICENSE").is_file() and (FOLDER / "SOURCE.md").is_file()


def test_the_kernel_reads_the_mjcf_tree():
    import mujoco

    hand = Hand()
    assert hand.source_mjcf_path == str(FOLDER / "jaco_hand.xml")
    assert sorted(hand.joint_names) == ["finger_1", "finger_2", "finger_3"]
    np.testing.assert_allclose(hand.joint_limits, [[0.15, 1.35]] * 3)
    # MuJoCo's own FK of the MJCF: the fingertips' distances from the hand body's origin
    # and from each other are the kernel's (the wrist frame is turned, not moved)
    m = mujoco.MjModel.from_xml_path(hand.source_mjcf_path)
    d = mujoco.MjData(m)
    q = np.array([0.4, 0.9, 1.2])
    for name, v in zip(("finger_1", "finger_2", "finger_3"), q, strict=True):
        d.qpos[m.jnt_qposadr[m.joint(name).id]] = v
    mujoco.mj_kinematics(m, d)
    tips = [f"b_finger_tip_{i}" for i in (1, 2, 3)]
    ours = hand.forward_kinematics([q[hand.joint_names.index(f"finger_{i}")] for i in (1, 2, 3)])
    P = ours[0, [hand.link_index(t) for t in tips], :3]
    W = np.array([d.xpos[m.body(t).id] - d.xpos[m.body("hand").id] for t in tips])
    np.testing.assert_allclose(np.linalg.norm(P, axis=1), np.linalg.norm(W, axis=1), atol=1e-7)
    np.testing.assert_allclose(np.linalg.norm(P[0] - P[1]), np.linalg.norm(W[0] - W[1]),
                               atol=1e-7)
    # the fingers point along mantra's approach axis, +z
    assert np.all(P[:, 2] > 0.15)


def test_closing_moves_the_fingertips_towards_the_approach_axis():
    hand = Hand()
    tips = [hand.link_index(f"b_finger_tip_{i}") for i in (1, 2, 3)]
    r = [np.linalg.norm(hand.forward_kinematics(q)[0, tips, :2], axis=1)
         for q in (hand.pregrasp_configuration(), hand.grasp_configuration())]
    assert np.all(r[1] < r[0])


@pytest.mark.sim
@pytest.mark.parametrize("backend", ["mujoco", "pybullet"])
def test_a_top_grasp_of_a_box_lifts_it(backend):
    from mantra.motion import reach_trajectory
    from mantra.objects import get_object

    hand = Hand()
    wrist = np.array([0.0, 0.0, 0.16, 1.0, 0.0, 0.0, 0.0])  # palm 3.5 cm above the box
    q_close = np.asarray(hand.grasp_configuration(), dtype=float).reshape(-1)
    traj = reach_trajectory(wrist, hand.pregrasp_configuration(), q_close,
                            approach_distance=0.1, reach_only=True)
    b = mantra.registry.get("backend", backend)()
    try:
        out = grasp_trial(b, get_object("box_050_050_050"), hand, traj, q_close)
    finally:
        b.close()
    assert out.success, out.reason
    assert out.n_contacts_end >= 2


@pytest.mark.sim
@pytest.mark.slow
def test_synthesised_grasps_lift_a_cylinder_in_mujoco():
    """The MJCF hand end to end in MuJoCo: learn from its recorded demonstration, sense a
    new object (noisy cameras), synthesise with the thesis' settings, execute (the
    campaign trial). Seeds 0-4 lift 4 of 5 here (PyBullet: 5 of 5); the first three are
    run."""
    from mantra.eval.grasp_trial import run_grasp_trial

    res = [run_grasp_trial("cylinder_030_090", hand="jaco_hand", demonstration="jaco_hand_box",
                           backend="mujoco", seed=s, noise=True, n_candidates=200,
                           n_iterations=100) for s in range(3)]
    assert all(r.success for r in res), [r.reason for r in res]
