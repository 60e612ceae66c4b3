"""MuJoCo backend: conformance suite, grasp execution, pushing, errors
(the cases are shared with every physics backend: ``tests/sim_cases.py``)."""

import numpy as np
import pytest

pytest.importorskip("mujoco")

import sim_cases  # noqa: E402

import mantra  # noqa: E402
from mantra.testing import parametrize_with_checks  # noqa: E402

Mujoco = mantra.registry.get("backend", "mujoco")
pytestmark = pytest.mark.sim


@parametrize_with_checks([Mujoco])
def test_conformance(component, check):
    check(component)


@sim_cases.parametrize_cases
def test_case(case):
    case(Mujoco)


def _corrupt(b, oid):
    b.data.qvel[b.model.jnt_dofadr[b.model.body_jntadr[b._bodies[oid].index[0]]]] = np.nan


def test_exploding_simulation_is_a_backend_error():
    sim_cases.check_exploding_simulation_is_a_backend_error(Mujoco, _corrupt)


def test_revolute_joints_reach_targets_in_radians():
    """Joint ranges reach MuJoCo in radians (its compiler's default is degrees): the KG-3's
    fingers, driven in free space, settle on targets across their range."""
    hand = mantra.registry.get("hand", "kg3")()
    b = Mujoco()
    b.reset()
    b.load_hand(hand, [0, 0, 0.4, 1.0, 0, 0, 0])
    for a in (0.1, 0.9):
        q = hand.actuation_to_joints([a, a, a])[0]
        b.set_hand_target([0, 0, 0.4, 1.0, 0, 0, 0], q)
        b.step(240)
        np.testing.assert_allclose(b.get_hand_configuration(), q, atol=0.02)
    np.testing.assert_allclose(b.hand.upper, hand.joint_limits[:, 1])


def test_a_mesh_body_leaves_the_scene_with_its_assets():
    """Loading and resetting trial after trial does not grow the model (campaign workers
    reuse one backend): a removed hand takes its mesh assets along."""
    hand = mantra.registry.get("hand", "jaco_hand")()
    b = Mujoco()
    b.reset()
    b.load_hand(hand, [0, 0, 0.4, 1.0, 0, 0, 0])
    n = b.model.nmesh
    assert n > 0
    b.load_hand(hand, [0, 0, 0.4, 1.0, 0, 0, 0])  # replaces the first
    assert b.model.nmesh == n and len(b.scene_meshes()) == 1 + len(hand.link_names) - 1
