"""Grip force from the hand's data sheet (issue 23): a declared fingertip force becomes
each joint's effort at its lever arm, in both engines, and the built-in URDFs say the
same; a failed grasp says when it lost the object."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mantra
from mantra.errors import KinematicsError
from mantra.grasp.execution import NEVER_ROSE, failure_reason, loss_phase
from mantra.kinematics.urdf import parse_urdf


def test_levers_of_the_dlr_hit2_are_its_phalanx_lengths():
    h = mantra.registry.create("hand", "dlr_hit2", {})
    lever = dict(zip(h.joint_names, h.joint_levers(), strict=True))
    # phalanges 55 / 30 / 25 mm: the proximal joint moves 110 mm of finger, the middle 55
    assert lever["index_proximal_joint"] == pytest.approx(0.11)
    assert lever["index_middle_joint"] == pytest.approx(0.055)
    assert lever["index_distal_joint"] == pytest.approx(0.025)
    assert lever["index_abduction_joint"] == pytest.approx(0.11)
    eff = dict(zip(h.joint_names, h.joint_efforts(), strict=True))
    assert eff["index_proximal_joint"] == pytest.approx(1.1)  # 10 N at 11 cm
    np.testing.assert_allclose(h.fingertip_forces(), 10.0)


def _published(name: str) -> bool:
    h = mantra.registry.create("hand", name, {})
    return "published" in Path(h.source_mjcf_path or h.source_urdf_path).parts


@pytest.mark.parametrize("name", sorted(n for n in mantra.registry.names("hand")
                                         if not _published(n)))
def test_builtin_urdfs_carry_the_declared_efforts(name):
    """scripts/generate_hand_urdfs.py writes the plugin's declared efforts into its URDF
    (so other tools reading the file get the same grip). Published URDFs (Allegro,
    Robotiq, the Jaco MJCF) are used as they are: the engines take the declared efforts from the
    plugin, not from the file."""
    h = mantra.registry.create("hand", name, {})
    assert h.fingertip_force is not None and h.grip_force_source
    urdf = {j.name: j.effort for j in parse_urdf(h.urdf_path).joints}
    np.testing.assert_allclose([urdf[n] for n in h.joint_names], h.joint_efforts(),
                               rtol=1e-3)


def test_a_hand_without_a_declaration_keeps_its_urdf_efforts():
    base = mantra.registry.get("hand", "kg3")
    cls = type("KG3Undeclared", (base,), {"fingertip_force": None,
                                          "__module__": base.__module__})
    h = cls()
    urdf = {j.name: j.effort for j in parse_urdf(h.urdf_path).joints}
    np.testing.assert_allclose(h.joint_efforts(), [urdf[n] for n in h.joint_names])
    strong = type("KG3Strong", (base,), {"fingertip_force": 40.0,
                                         "__module__": base.__module__})()
    np.testing.assert_allclose(strong.joint_efforts(), 2 * base().joint_efforts())


def test_a_declared_joint_torque_drives_every_revolute_joint():
    """The Allegro's data sheet gives a joint torque (0.7 N m, every joint): declared as
    such, every joint gets it, including the abduction and thumb-rotation joints whose
    axes run along the stretched finger (lever 0 there), which a fingertip force at the
    stretched finger's lever left at 0.045 N m."""
    allegro = mantra.registry.get("hand", "allegro")
    h = allegro()
    lever = dict(zip(h.joint_names, h.joint_levers(), strict=True))
    assert lever["joint_0.0"] < 0.005 and lever["joint_13.0"] < 0.005
    np.testing.assert_allclose(h.joint_efforts(), 0.7)
    as_force = type("AllegroTipForce", (allegro,), {"joint_torque": None, "fingertip_force": 9.0,
                                                    "__module__": allegro.__module__})()
    eff = dict(zip(h.joint_names, as_force.joint_efforts(), strict=True))
    assert eff["joint_0.0"] == pytest.approx(0.045) and eff["joint_1.0"] > 1.0
    # a prismatic joint keeps its fingertip force: the WSG 50's jaws with a joint torque
    wsg = mantra.registry.get("hand", "wsg50")
    both = type("WSGTorque", (wsg,), {"joint_torque": 0.7, "__module__": wsg.__module__})()
    np.testing.assert_allclose(both.joint_efforts(), wsg().joint_efforts())
    bad = type("AllegroBad", (allegro,), {"joint_torque": -1.0, "__module__": allegro.__module__})()
    with pytest.raises(KinematicsError, match="joint_torque must be a positive"):
        bad.joint_efforts()


@pytest.mark.sim
@pytest.mark.parametrize("backend", ["pybullet", "sapien", "mujoco"])
def test_engines_drive_the_joints_with_the_declared_efforts(backend):
    pytest.importorskip(backend)
    base = mantra.registry.get("hand", "dlr_hit2")
    cls = type("DLRStrong", (base,), {"fingertip_force": 25.0, "__module__": base.__module__})
    hand = cls()
    sim = mantra.registry.create("backend", backend, {})
    try:
        sim.reset()
        h = sim.load_hand(hand, [0, 0, 0.3, 0, 0, 0, 1])
        assert list(h.joint_names) == hand.joint_names
        np.testing.assert_allclose(h.effort, hand.joint_efforts())
        assert h.effort.max() == pytest.approx(2.75)  # 25 N at 11 cm, not the URDF's 1.1
        h2 = sim.load_hand(hand.urdf_path, [0, 0, 0.3, 0, 0, 0, 1],
                           list(hand.joint_names))  # a bare URDF path: its efforts
        np.testing.assert_allclose(h2.effort, base().joint_efforts())
    finally:
        sim.close()


def test_loss_phase_names_when_the_object_was_lost():
    L = 0.2
    assert loss_phase(True, 3, 0.2, 0.2, L) == ""
    assert loss_phase(False, 0, 0.001, 0.0, L) == "never_touched"
    assert loss_phase(False, 4, NEVER_ROSE / 2, 0.0, L) == "never_rose"
    assert loss_phase(False, 4, 0.08, 0.03, L) == "dropped_in_lift"
    assert loss_phase(False, 4, 0.21, 0.2, L) == "dropped_in_hold"
    # contact only after closing, then lifted and dropped during the hold
    assert loss_phase(False, 0, 0.2, 0.2, L) == "dropped_in_hold"
    assert "never lifted" in failure_reason(0.0, L, 5, 0, "never_rose")
    assert "during the hold" in failure_reason(0.0, L, 5, 0, "dropped_in_hold")
    # it rose and fell in the lift: said so even with no contact right after closing
    for n_closed in (0, 5):
        r = failure_reason(0.0, L, n_closed, 0, "dropped_in_lift")
        assert r.startswith("the object rose, then slipped out") and "never held" not in r


def test_hand_check_reports_the_force_the_engines_apply():
    """`mantra hand check`'s grip-force line: per-joint efforts for servo hands, the
    tendon's tension limit and the fingertip force it gives for the SoftHand (its
    proximal joints at the declared 12 N, a distal phalanx blocked alone pressing more)."""
    from mantra.testing.hand_checks import check_hand_grip_force

    dlr = check_hand_grip_force(mantra.registry.get("hand", "dlr_hit2"))
    assert dlr.startswith("fingertip force 10-10 N over the joints' levers")
    allegro = check_hand_grip_force(mantra.registry.get("hand", "allegro"))
    assert allegro.startswith("joint torque 0.7 N m at every revolute joint (declared")
    assert "(4 joints with levers under 1 cm left out)" in allegro
    # a fingertip force with joints that have no lever at the stretched finger: said
    base = mantra.registry.get("hand", "allegro")
    as_force = type("AllegroTipForce", (base,), {"joint_torque": None, "fingertip_force": 9.0,
                                                 "__module__": base.__module__})
    note = check_hand_grip_force(as_force)
    assert ("joints ['joint_0.0', 'joint_4.0', 'joint_8.0', 'joint_13.0'] have no lever at the "
            "stretched finger and get the 5 mm floor (0.045 N m)") in note
    assert "have no lever" not in dlr
    sh = check_hand_grip_force(mantra.registry.get("hand", "softhand"))
    assert sh.startswith("tendon over 18 joints, tension limit ")
    prox = sh.split("fingertip force ")[1].split(" N at the proximal")[0]
    lo, hi = (float(x) for x in prox.split("-"))
    assert 10.0 < lo <= 12.0 <= hi < 13.0, sh
    distal = float(sh.split("up to ")[1].split(" N")[0])
    assert distal > hi, sh
