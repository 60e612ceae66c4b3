"""Closed kinematic loops a URDF's tree cannot express (issue 24, the Robotiq's linkage):
the hand declares the link pairs its mechanism pins together, mantra solves the pins from
the coupled kinematics, and PyBullet, MuJoCo and SAPIEN close the loops, so a pad
pressing the table no longer folds the 2F-85's four-bar linkages."""

from __future__ import annotations

import numpy as np
import pytest

import mantra
from mantra.errors import BackendError, KinematicsError
from mantra.geometry.se3 import compose
from mantra.grasp.execution import follow, squeeze_target

ROBOTIQ = mantra.registry.get("hand", "robotiq_2f85")
#: the mimic multipliers of the 2F-85's six joints (finger_joint leads)
SIGNS = np.array([1.0, 1.0, 1.0, 1.0, -1.0, -1.0])


class Unpinned(ROBOTIQ):
    """The 2F-85 as before the loop closures: every joint its own servo."""

    name = "robotiq_2f85_unpinned"
    loop_closures = ()
    passive_joints = ()
    mimic_drive = "servo"


def test_the_2f85_pins_are_solved_from_its_mimic_kinematics():
    pins = ROBOTIQ().loop_pins()
    assert [(p.link_a, p.link_b) for p in pins] == [
        ("left_inner_knuckle", "left_inner_finger"), ("right_inner_knuckle", "right_inner_finger")]
    for p in pins:
        assert p.residual < 1e-9  # a parallelogram: the pin is exact over the stroke
        # the inner knuckle's distal pin is where the outer knuckle carries the inner
        # finger's joint (0.0315 + 0.0061, -0.0041 + 0.0471 in the URDF)
        np.testing.assert_allclose(p.point_a, [0.0, 0.0376, 0.043], atol=1e-9)
        # and on the inner finger, the offset between the two knuckles' pivots
        np.testing.assert_allclose(p.point_b, [0.0, -0.0179011, 0.006516], atol=1e-9)


def test_a_pair_that_is_not_a_loop_is_named():
    class Crossed(ROBOTIQ):
        name = "robotiq_2f85_crossed"
        loop_closures = (("left_inner_knuckle", "right_inner_finger"),)

    with pytest.raises(KinematicsError, match="'left_inner_knuckle' and 'right_inner_finger'"
                                              " do not keep a common point"):
        Crossed().loop_pins()

    class Same(ROBOTIQ):
        name = "robotiq_2f85_same"
        loop_closures = (("left_inner_knuckle", "left_inner_knuckle"),)

    with pytest.raises(KinematicsError, match="two different link names"):
        Same().loop_pins()

    class NoJoint(ROBOTIQ):
        name = "robotiq_2f85_nojoint"
        passive_joints = ("left_inner_knuckle",)  # a link, not a joint

    with pytest.raises(KinematicsError):
        NoJoint().loop_pins()


def test_passive_joints_without_a_loop_are_refused():
    class Limp(ROBOTIQ):
        name = "robotiq_2f85_limp"
        loop_closures = ()

    be = mantra.registry.create("backend", "pybullet", {})
    try:
        be.reset()
        with pytest.raises(BackendError, match="passive_joints but no loop_closures"):
            be.load_hand(Limp(), np.array([0, 0, 0.3, 0, 0, 0, 1.0]))
    finally:
        be.close()


def _close_on_the_table(hand, backend: str) -> tuple[float, float]:
    """Close the 2F-85 pointing down with its pads reaching the table top at mid stroke,
    squeeze and settle as a grasp does; returns the largest departure (rad) of a joint
    from the coupling of its side's outer knuckle and the largest gap (m) between a
    pin's two ends, placed by the hand's kinematics at the engine's joint angles."""
    pins = ROBOTIQ().loop_pins()
    be = mantra.registry.create("backend", backend, {})
    try:
        be.reset()
        wrist = np.array([0.0, 0.0, 0.155, 1.0, 0.0, 0.0, 0.0])  # approach +z down
        q0, qg = hand.pregrasp_configuration(), hand.actuation_to_joints([0.5])[0]
        qs = squeeze_target(hand, qg)
        be.load_hand(hand, wrist)
        be.set_hand_configuration(q0)
        track = {"max_penetration": 0.0}
        follow(be, [wrist], q0, qg, 0.5, track)
        follow(be, [wrist], qg, qs, 0.5, track)
        follow(be, [wrist], qs, qs, 0.5, track)
        q = np.asarray(be.get_hand_configuration(), dtype=float)
    finally:
        be.close()
    lead = q[[0, 0, 2, 2, 0, 2]]  # finger_joint leads the left side, the right outer
    dev = float(np.max(np.abs(q - SIGNS * lead)))  # knuckle the right one
    gap = 0.0
    for pin in pins:
        ta, tb = hand.link_poses(q, [pin.link_a, pin.link_b])[0]
        a = compose(ta, np.r_[pin.point_a, 0, 0, 0, 1])[:3]
        b = compose(tb, np.r_[pin.point_b, 0, 0, 0, 1])[:3]
        gap = max(gap, float(np.linalg.norm(a - b)))
    return dev, gap


@pytest.mark.sim
@pytest.mark.parametrize("backend", ["pybullet", "mujoco", "sapien"])
def test_the_pins_hold_the_linkage_when_the_pads_press_the_table(backend):
    dev, gap = _close_on_the_table(ROBOTIQ(), backend)
    assert gap < 1.5e-3 and dev < 0.06, (dev, gap)
    # without them the inner knuckles swing to their own targets, hinged to nothing,
    # and the inner fingers fold under the pads: the same closing breaks the linkage
    dev0, gap0 = _close_on_the_table(Unpinned(), backend)
    assert dev0 > 0.3 and gap0 > 0.02, (dev0, gap0)
