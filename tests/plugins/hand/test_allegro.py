"""The built-in Allegro hand (mani-skill's published URDF, used as it is)."""

import numpy as np
import pytest

import mantra
from mantra.kinematics.hand_adapter import inertial_problems, tensor_problem
from mantra.testing import parametrize_with_checks

ALLEGRO = mantra.registry.get("hand", "allegro")


@parametrize_with_checks([ALLEGRO])
def test_conformance(component, check):
    check(component)


def test_allegro_frame_is_mantras_palm_normal_and_finger_direction():
    hand = ALLEGRO()
    q = np.zeros(hand.n_joints)
    fk = hand.forward_kinematics(q)[0]
    # the middle fingertip extends along +y of the wrist frame, in the palm plane
    tip = fk[hand.link_index("link_7.0_tip"), :3]
    assert tip[1] > 0.12 and abs(tip[0]) < 1e-6 and abs(tip[2]) < 0.01
    # flexing a finger curls it towards +z (the palm normal, the approach axis)
    q[hand.joint_index("joint_5.0")] = 1.0
    bent = hand.forward_kinematics(q)[0][hand.link_index("link_7.0_tip"), :3]
    assert bent[2] > 0.05
    assert hand.palm_pose()[2] == pytest.approx(0.0117)


def test_allegro_inertial_fix_keeps_published_masses():
    """The virtual palm/wrist links get a negligible mass (not PyBullet's 1 kg); links with
    a published mass keep it, and only impossible tensors are replaced."""
    import xml.etree.ElementTree as ET

    hand = ALLEGRO()
    src = {p.link: p for p in inertial_problems(hand.source_urdf_path)}
    assert src["palm"].what == "missing" and src["wrist"].what == "missing"
    assert src["link_1.0"].what == "impossible tensor"
    derived = ET.parse(hand.urdf_path).getroot()
    mass = {el.get("name"): float(el.find("inertial/mass").get("value"))
            for el in derived.findall("link")}
    assert mass["palm"] < 1e-3 and mass["link_1.0"] == pytest.approx(0.065)
    assert mass["base_link"] == pytest.approx(0.4154)
    assert tensor_problem(np.diag([1.0, 1.0, 3.0])) and not tensor_problem(np.diag([1, 1, 1.5]))
