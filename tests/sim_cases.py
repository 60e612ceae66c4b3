"""Shared simulation test cases, run against every physics backend.

The gripper is the test fixture ``tests/fixtures/two_finger_gripper.urdf`` (root link =
wrist, approach axis +z, q = [left, right] opening of each finger).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mantra.control.push import push
from mantra.errors import BackendError, ValidationError
from mantra.geometry import compose, inverse
from mantra.grasp.execution import execute_grasp, follow, grasp_trial, segment
from mantra.objects import get_object

GRIPPER = str(Path(__file__).parent / "fixtures" / "two_finger_gripper.urdf")
DOWN = [1.0, 0.0, 0.0, 0.0]  # wrist z axis pointing down: a top grasp
OPEN, CLOSED = [0.045, 0.045], [0.0, 0.0]


def box_scene(cls):
    b = cls()
    b.reset()
    oid = b.load_object(get_object("box_050_050_050"))
    b.load_hand(GRIPPER, [0, 0, 0.3, *DOWN])
    return b, oid


def top_grasp(x: float = 0.0, y: float = 0.0, wrist_z: float = 0.1):
    """Reach from 15 cm above down to ``wrist_z`` (fingertips 1 cm above the table)."""
    return [([x, y, wrist_z + 0.15, *DOWN], OPEN), ([x, y, wrist_z, *DOWN], OPEN)]


def check_box_grasp_lifts(cls):
    b, oid = box_scene(cls)
    z0 = b.get_object_pose(oid)[2]
    out = execute_grasp(b, top_grasp(), CLOSED)
    assert out.success, out
    assert out.reason == ""
    assert 0.15 < out.lift_height_achieved < 0.25
    assert b.get_object_pose(oid)[2] > z0 + 0.15
    assert out.n_contacts_closed > 0 and out.n_contacts_end > 0
    assert len(out.contacts_end) == out.n_contacts_end
    assert all(c[4] >= 0 for c in out.contacts_end)
    assert set(out.to_dict()) >= {"success", "slip", "max_penetration", "reason"}
    assert out.slip < 0.01
    # the vertical part of that motion, signed (sinking > 0), bounded by it (the hand may
    # turn a little, so the hand and world frames differ by a few mm at most)
    assert "slip_down" in out.to_dict() and abs(out.slip_down) <= out.slip + 2e-3
    assert 0.0 <= out.max_penetration < 0.01
    assert out.sim_time_s > 2.0  # at least the 2 s hold
    return out


def check_empty_grasp_fails(cls):
    b, oid = box_scene(cls)
    out = execute_grasp(b, top_grasp(x=0.2), CLOSED)  # 20 cm beside the box
    assert not out.success
    assert out.n_contacts_closed == 0
    assert "never held" in out.reason
    assert abs(out.lift_height_achieved) < 0.005
    return out


def check_push_moves_box(cls):
    b = cls()
    b.reset()
    oid = b.load_object(get_object("box_050_050_050"))
    p0 = b.get_object_pose(oid)
    traj = push(b, oid, [1, 0, 0], [-0.025, 0, 0.02], distance=0.05, speed=0.1)
    assert traj.ndim == 2 and traj.shape[1] == 7 and len(traj) > 10
    moved = traj[-1, :3] - p0[:3]
    assert 0.02 < moved[0] < 0.08, moved  # pushed forward, by about the push distance
    assert abs(moved[1]) < 0.02
    assert len(b.scene_meshes()) == 2  # the pusher is gone again: table + box


def check_scene_meshes(cls):
    b, oid = box_scene(cls)
    meshes = b.scene_meshes()
    assert len(meshes) == 1 + 1 + 3  # table, box, palm + 2 fingers
    V_box = meshes[1][0]
    np.testing.assert_allclose(V_box.min(0), [-0.025, -0.025, 0.0], atol=2e-3)
    np.testing.assert_allclose(V_box.max(0), [0.025, 0.025, 0.05], atol=2e-3)
    table_top = meshes[0][0][:, 2].max()
    assert abs(table_top) < 1e-9


def check_mesh_object_loads(cls):
    """An ObjectSpec naming a mesh file (no URDF) loads with its mass and friction."""
    import pybullet_data

    from mantra.interfaces.backend import ObjectSpec

    path = Path(pybullet_data.getDataPath()) / "cube.obj"  # a 1 m cube, scaled to 4 cm
    spec = ObjectSpec(id="cube_mesh", path=str(path), scale=0.04, mass=0.05, friction=0.7,
                      pose=[0.0, 0.0, 0.021, 0, 0, 0, 1])
    assert spec.kind == "mesh"
    b = cls()
    b.reset()
    oid = b.load_object(spec)
    b.step(120)
    p = b.get_object_pose(oid)
    assert abs(p[2] - 0.02) < 2e-3, p  # resting on the table (pybullet: +1 mm margin)
    V = b.scene_meshes()[1][0]
    np.testing.assert_allclose(V.max(0) - V.min(0), [0.04, 0.04, 0.04], atol=1e-3)


class _HandLike:
    """Stands in for a hand component: only ``urdf_path`` and ``joint_names`` are used."""

    urdf_path = GRIPPER
    joint_names = ["right_finger_joint", "left_finger_joint"]


def check_load_hand_from_component(cls):
    b = cls()
    b.reset()
    h = b.load_hand(_HandLike(), [0, 0, 0.3, *DOWN])
    assert h.joint_names == ("right_finger_joint", "left_finger_joint")
    np.testing.assert_allclose(h.effort, [40.0, 40.0])
    np.testing.assert_allclose(h.upper, [0.05, 0.05])


def check_grasp_trial(cls):
    from mantra.interfaces.backend import ObjectSpec

    b = cls()
    ok = grasp_trial(b, get_object("box_050_050_050"), GRIPPER, top_grasp(), CLOSED)
    assert ok.success and not ok.error, ok
    again = grasp_trial(b, get_object("box_050_050_050"), GRIPPER, top_grasp(), CLOSED)
    assert again.final_object_pose == ok.final_object_pose  # trials are reproducible
    bad = grasp_trial(b, ObjectSpec(id="gone", path="/no/such/object.urdf"), GRIPPER,
                        top_grasp(), CLOSED)
    assert not bad.success and bad.error and "does not exist" in bad.reason


def check_hand_errors(cls):
    b, _ = box_scene(cls)
    with pytest.raises(BackendError, match="no movable joints"):
        b.load_hand(GRIPPER, [0, 0, 0.3, 0, 0, 0, 1], joint_names=["nope"])
    b.load_hand(GRIPPER, [0, 0, 0.3, 0, 0, 0, 1],
                joint_names=["right_finger_joint", "left_finger_joint"])
    b.set_hand_configuration([0.01, 0.03])
    np.testing.assert_allclose(b.get_hand_configuration(), [0.01, 0.03], atol=1e-9)
    with pytest.raises(ValidationError):
        b.set_hand_configuration([0.01])
    with pytest.raises(ValidationError):
        b.set_hand_target([0, 0, np.nan, 0, 0, 0, 1], [0.0, 0.0])


def check_hand_follows_target(cls):
    b, _ = box_scene(cls)
    target = np.array([0.1, -0.05, 0.25, *DOWN])
    b.set_hand_target(target, [0.02, 0.02])
    b.step(240)
    np.testing.assert_allclose(b.get_hand_pose()[:3], target[:3], atol=2e-3)
    np.testing.assert_allclose(b.get_hand_configuration(), [0.02, 0.02], atol=2e-3)


def _tilted_wsg50_drift(cls, mimic_drive: str, turn: float = 1.0) -> tuple[float, np.ndarray]:
    """The WSG 50 (its right jaw a URDF mimic of the left) grips the 5 cm box from above,
    lifts it, and turns so that its closing axis is vertical: the object's shift along
    that axis in the hand frame over 1 s, and the two jaws' values at the end."""
    import mantra

    hand = mantra.registry.get("hand", "wsg50")()
    b = cls(mimic_drive=mimic_drive)
    b.reset()
    oid = b.load_object(get_object("box_050_050_050"))
    wz, q_open, q_closed = 0.16, np.array([-0.003, -0.003]), np.array([0.052, 0.052])
    b.load_hand(hand, [0, 0, wz + 0.15, *DOWN])
    out = execute_grasp(b, [([0, 0, wz + 0.15, *DOWN], q_open), ([0, 0, wz, *DOWN], q_open)],
                        q_closed, hold_s=0.2)
    assert out.success, out
    up = np.r_[0.0, 0.0, wz + 0.2, DOWN]
    before = compose(inverse(b.get_hand_pose()), b.get_object_pose(oid))
    turned = up.copy()  # a quarter turn about the wrist's y axis: its x axis (closing) vertical
    turned[3:] = (Rotation.from_rotvec([0, turn * np.pi / 2, 0])
                  * Rotation.from_quat(DOWN)).as_quat()
    poses, dur = segment(up, turned, 0.1, 1.0, b.timestep)
    track = {"max_penetration": 0.0}
    follow(b, poses, q_closed, q_closed, dur, track)
    follow(b, [turned], q_closed, q_closed, 1.0, track)
    after = compose(inverse(b.get_hand_pose()), b.get_object_pose(oid))
    q = b.get_hand_configuration()
    b.close()
    return float(after[0] - before[0]), q


def check_mimic_joints_are_a_rigid_transmission(cls):
    """A URDF mimic joint is a transmission (the WSG 50's jaws run on one belt): turned
    with its closing axis vertical, the gripper holds the box where it gripped it. With
    the followers only servoed to the coupled target (``mimic_drive: servo``) both jaws
    press with their whole effort and nothing ties them together, so box and jaws slide
    down the closing axis until a jaw meets its limit."""
    for turn in (1.0, -1.0):  # either jaw below: the transmission holds both ways
        shift, q = _tilted_wsg50_drift(cls, "rigid", turn)
        assert abs(shift) < 0.003, (turn, shift)
        assert abs(q[0] - q[1]) < 0.002, (turn, q)
    shift, q = _tilted_wsg50_drift(cls, "servo")
    assert abs(shift) > 0.01, shift
    assert abs(q[0] - q[1]) > 0.02, q


def check_mimic_followers_take_the_coupled_target(cls):
    """With a rigid mimic drive a follower's servo aims at ``multiplier * leader target +
    offset`` whatever target it is given (a squeeze target clipped joint by joint is off
    the coupling), so no servo fights the transmission; with servos it aims at its own."""
    import mantra

    hand = mantra.registry.get("hand", "wsg50")()
    for mode, expect in (("rigid", [0.01, 0.01]), ("servo", [0.01, 0.04])):
        b = cls(mimic_drive=mode)
        b.reset()
        b.load_hand(hand, [0, 0, 0.4, 0, 0, 0, 1])
        b.set_hand_target([0, 0, 0.4, 0, 0, 0, 1], [0.01, 0.04])
        b.step(240)
        np.testing.assert_allclose(b.get_hand_configuration(), expect, atol=2e-3, err_msg=mode)
        b.close()


def check_exploding_simulation_is_a_backend_error(cls, corrupt):
    """``corrupt(backend, object_id)`` puts a NaN into the engine state behind the
    backend's back, as a blow-up would; the next step must say so."""
    b, oid = box_scene(cls)
    corrupt(b, oid)
    with pytest.raises(BackendError, match="exploded"):
        b.step(1)


#: the cases every physics backend runs: ``check(cls)`` each
CASES = [check_box_grasp_lifts, check_empty_grasp_fails, check_push_moves_box,
         check_scene_meshes, check_hand_errors, check_hand_follows_target,
         check_mesh_object_loads, check_load_hand_from_component, check_grasp_trial,
         check_mimic_joints_are_a_rigid_transmission,
         check_mimic_followers_take_the_coupled_target]


def parametrize_cases(test):
    """``@parametrize_cases def test_case(case): case(Backend)``: one test per case,
    named after it (``test_case[box_grasp_lifts]``...)."""
    return pytest.mark.parametrize(
        "case", CASES, ids=[c.__name__.removeprefix("check_") for c in CASES])(test)
