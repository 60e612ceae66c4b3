"""Recording demonstrations for any hand (mantra.grasp.recording)."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mantra
from mantra.errors import ValidationError
from mantra.geometry.primitives import box_cloud, cylinder_cloud
from mantra.grasp.recording import approach_rotation, finger_reach, record_demonstration


def test_finger_reach_is_the_fingertip_height_from_fk():
    wsg = mantra.registry.create("hand", "wsg50", {})
    # URDF: finger joint at z = 0.06, finger box top at 0.057 + 0.073 / 2 -> 0.1535 m
    assert np.isclose(finger_reach(wsg, [0.0]), 0.1535, atol=1e-3)


def test_side_approach_stops_the_fingertips_depth_past_the_first_surface():
    wsg = mantra.registry.create("hand", "wsg50", {})
    P, N = cylinder_cloud(0.03, 0.09, n=2000, rng=0)
    d = record_demonstration(wsg, P, N, approach="side", depth=0.02)
    w = d.wrist_poses[-1]
    R = Rotation.from_quat(w[3:]).as_matrix()
    assert np.allclose(R[:, 2], [1, 0, 0], atol=1e-9)  # approach along world +x
    assert np.allclose(R[:, 0], [0, 1, 0], atol=1e-9)  # the jaws close horizontally
    assert np.isclose(w[2], 0.5 * (P[:, 2].min() + P[:, 2].max()), atol=1e-6)
    assert np.isclose(w[0] + 0.1535, P[:, 0].min() + 0.02, atol=2e-3)
    # the pre-grasp waypoint is retreated along the approach axis, the fingers closed on it
    assert np.allclose(d.wrist_poses[0][:3], w[:3] - 0.1 * R[:, 2])
    assert d.joints[-1][0] > d.joints[0][0]


def test_grasp_centre_goes_on_the_centre_line():
    """The closed fingers' meeting point (not the palm centre: issue 24, a thumb-opposed
    hand would put the object where its thumb is) goes over the object's centre."""
    from mantra.grasp.recording import grasp_centre

    soft = mantra.registry.create("hand", "softhand", {})
    P, N = box_cloud((0.05, 0.05, 0.10), n=2000, rng=1)
    d = record_demonstration(soft, P, N, approach="top", adaptive=True)
    w = d.wrist_poses[-1]
    gc_world = w[:3] + Rotation.from_quat(w[3:]).apply(grasp_centre(soft))
    assert np.allclose(gc_world[:2], 0.5 * (P.min(0) + P.max(0))[:2], atol=1e-6)
    # a parallel gripper's meeting point is midway between its pads: its palm centre
    wsg = mantra.registry.create("hand", "wsg50", {})
    assert np.allclose(grasp_centre(wsg)[:2], wsg.palm_pose()[:2], atol=1e-4)
    # the Allegro's tripod meets between the thumb and the two fingers, in front of the
    # palm and off its centre (1.9 cm with the level tripod)
    allegro = mantra.registry.create("hand", "allegro", {})
    gc = grasp_centre(allegro)
    assert gc[2] > 0.06 and abs(gc[1] - allegro.palm_pose()[1]) > 0.015


def test_depth_is_measured_from_the_fingers_median_reach():
    """A long opposed thumb does not set the depth (issue 24): the median reach of the
    links that close, not the farthest link."""
    from mantra.grasp.recording import finger_reach, hand_reach

    allegro = mantra.registry.create("hand", "allegro", {})
    a = allegro.pregrasp_actuation
    assert hand_reach(allegro, a) > finger_reach(allegro, a) + 0.01
    wsg = mantra.registry.create("hand", "wsg50", {})
    assert finger_reach(wsg, [0.0]) == pytest.approx(hand_reach(wsg, [0.0]))


def test_bad_arguments():
    wsg = mantra.registry.create("hand", "wsg50", {})
    P, N = box_cloud((0.05, 0.05, 0.05), n=500, rng=0)
    with pytest.raises(ValidationError, match="unknown approach 'below'"):
        approach_rotation("below")
    with pytest.raises(ValidationError, match="depth must be >= 0"):
        record_demonstration(wsg, P, N, depth=-1)
    with pytest.raises(ValidationError, match="points and normals"):
        record_demonstration(wsg, P, N[:10])


def test_closed_actuation_is_where_the_fingers_close_towards():
    wsg = mantra.registry.create("hand", "wsg50", {})
    P, N = box_cloud((0.03, 0.05, 0.08), n=1500, rng=2)
    half = record_demonstration(wsg, P, N, closed_actuation=[0.2])
    full = record_demonstration(wsg, P, N)
    # 20 % of the stroke does not reach the 3 cm box: the jaws stop at 0.2, not at contact
    assert np.isclose(half.joints[-1][0], wsg.actuation_to_joints([0.2])[0][0])
    assert full.joints[-1][0] > half.joints[-1][0]
    with pytest.raises(ValidationError, match="one per DoA"):
        record_demonstration(wsg, P, N, closed_actuation=[0.5, 0.5])


@pytest.mark.parametrize("hand_name", ["softhand", "dlr_hit2", "wsg50"])
def test_a_recorded_demonstration_stays_above_the_table(hand_name):
    """Nothing from below the table (issue 23): on a 2 cm flat box recorded from the top,
    no link of the hand goes under the table at any waypoint (the support plane's test),
    although the fingers close on the object's sides."""
    from mantra.interfaces.expert import ExpertContext, GraspBatch

    hand = mantra.registry.create("hand", hand_name, {})
    P, N = box_cloud((0.06, 0.06, 0.02), n=2000, rng=2)
    d = record_demonstration(hand, P, N, approach="top")
    plane = mantra.registry.create("expert", "support_plane",
                                   {"table_height": 0.0, "pregrasp_distance": 0.0})
    low = plane.lowest_point(GraspBatch(np.asarray(d.wrist_poses), np.asarray(d.joints)),
                             ExpertContext(hand=hand))
    assert np.all(low >= -0.002), low


def test_a_pinch_is_centred_on_its_own_fingers():
    """``closed_actuation`` that closes the thumb and the index only (a pinch of the
    DLR/HIT II) puts their meeting point over the object and measures the depth from
    them, not from the three fingers it leaves at their pre-shape."""
    from mantra.grasp.recording import _moving_contact_links, grasp_centre

    dlr = mantra.registry.create("hand", "dlr_hit2", {})
    pinch = [0.5, 0.5, 0.5] + [0.5, 0.0, 0.0] * 3 + [0.5, 0.5, 0.5]
    moving = _moving_contact_links(dlr, pinch)
    assert moving and {ln.split("_")[0] for ln in moving} == {"index", "thumb"}
    assert {ln.split("_")[0] for ln in _moving_contact_links(dlr)} == {
        "index", "middle", "ring", "little", "thumb"}
    # the centroid of the pinching links, not of all five fingers
    gc = grasp_centre(dlr, pinch)
    q = dlr.actuation_to_joints(np.asarray(pinch, float))
    rng = np.random.default_rng(0)
    own = np.concatenate([dlr.link_points_in_wrist(
        q, ln, dlr.sample_link_surface(ln, 128, rng)[0])[0][0] for ln in moving])
    assert np.linalg.norm(gc - own.mean(axis=0)) < 0.01
    assert np.linalg.norm(gc - grasp_centre(dlr, dlr.grasp_actuation)) > 0.01
    # the depth is measured from the pinching fingers' reach
    a = dlr.pregrasp_actuation
    assert finger_reach(dlr, a, closed=pinch) != pytest.approx(finger_reach(dlr, a))
    P, N = box_cloud((0.03, 0.03, 0.03), n=1500, rng=2)
    P[:, 2] += 0.015
    d = record_demonstration(dlr, P, N, closed_actuation=pinch, depth=0.02)
    w = d.wrist_poses[-1]
    gc_world = w[:3] + Rotation.from_quat(w[3:]).apply(gc)
    assert np.allclose(gc_world[:2], 0.5 * (P.min(0) + P.max(0))[:2], atol=1e-6)
