"""PyBullet backend: conformance suite, grasp execution, pushing, errors."""

import numpy as np
import pytest

pytest.importorskip("pybullet")

import pybullet as pb  # noqa: E402
import sim_cases  # noqa: E402

import mantra  # noqa: E402
from mantra.errors import BackendError, ValidationError  # noqa: E402
from mantra.testing import parametrize_with_checks  # noqa: E402

Pybullet = mantra.registry.get("backend", "pybullet")
pytestmark = pytest.mark.sim


@parametrize_with_checks([Pybullet])
def test_conformance(component, check):
    check(component)


def test_box_grasp_lifts():
    sim_cases.check_box_grasp_lifts(Pybullet)


def test_empty_grasp_fails():
    sim_cases.check_empty_grasp_fails(Pybullet)


def test_push_moves_box():
    sim_cases.check_push_moves_box(Pybullet)


def test_scene_meshes():
    sim_cases.check_scene_meshes(Pybullet)


def test_exploding_simulation_is_a_backend_error():
    b, oid = sim_cases.box_scene(Pybullet)
    # corrupt the engine state behind the backend's back, as a blow-up would
    pb.resetBasePositionAndOrientation(oid, [np.nan, 0, 0], [0, 0, 0, 1], physicsClientId=b.client)
    with pytest.raises(BackendError, match="exploded"):
        b.step(1)


def test_hand_errors():
    b, _ = sim_cases.box_scene(Pybullet)
    with pytest.raises(BackendError, match="no movable joints"):
        b.load_hand(sim_cases.GRIPPER, [0, 0, 0.3, 0, 0, 0, 1], joint_names=["nope"])
    b.load_hand(sim_cases.GRIPPER, [0, 0, 0.3, 0, 0, 0, 1],
                joint_names=["right_finger_joint", "left_finger_joint"])
    b.set_hand_configuration([0.01, 0.03])
    np.testing.assert_allclose(b.get_hand_configuration(), [0.01, 0.03], atol=1e-9)
    with pytest.raises(ValidationError):
        b.set_hand_configuration([0.01])
    with pytest.raises(ValidationError):
        b.set_hand_target([0, 0, np.nan, 0, 0, 0, 1], [0.0, 0.0])


def test_hand_follows_target():
    b, _ = sim_cases.box_scene(Pybullet)
    target = np.array([0.1, -0.05, 0.25, *sim_cases.DOWN])
    b.set_hand_target(target, [0.02, 0.02])
    b.step(240)
    np.testing.assert_allclose(b.get_hand_pose()[:3], target[:3], atol=2e-3)
    np.testing.assert_allclose(b.get_hand_configuration(), [0.02, 0.02], atol=2e-3)


def test_mesh_object_loads():
    sim_cases.check_mesh_object_loads(Pybullet)


def test_load_hand_from_component():
    sim_cases.check_load_hand_from_component(Pybullet)


def test_grasp_trial():
    sim_cases.check_grasp_trial(Pybullet)
