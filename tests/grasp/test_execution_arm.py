"""Grasp execution with the hand on an arm's flange (the active-vision arm condition):
the arm is a body of the scene, driven along its planned joint trajectory."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("pybullet")
pytest.importorskip("trimesh")

from mantra import registry  # noqa: E402
from mantra.grasp.execution import execute_synthesised_grasp  # noqa: E402
from mantra.kinematics.arm import Arm  # noqa: E402
from mantra.motion.arm_reach import plan_arm_reach  # noqa: E402
from mantra.objects import get_object  # noqa: E402

pytestmark = pytest.mark.sim
BASE = [-0.55, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]


def _grasp(hand, wrist, approach=0.1):
    """A grasp at ``wrist`` with its pre-grasp ``approach`` m back along the wrist's -z."""
    from scipy.spatial.transform import Rotation

    w = np.asarray(wrist, dtype=float)
    pre = w.copy()
    pre[:3] -= approach * Rotation.from_quat(w[3:]).apply([0.0, 0.0, 1.0])
    lift = w.copy()
    lift[2] += 0.1
    return SimpleNamespace(wrist_pose=w, trajectory=np.stack([pre, w, lift]),
                           pregrasp_joints=np.asarray(hand.pregrasp_configuration()),
                           joints=np.asarray(hand.grasp_configuration()))


@pytest.fixture
def scene():
    hand = registry.create("hand", "wsg50", {})
    arm = Arm.from_pybullet_data("kuka_iiwa", mount=hand.flange_mount_pose(), base=BASE)
    backend = registry.create("backend", "pybullet", {})
    yield hand, arm, backend
    backend.close()


def test_the_arm_carries_the_hand_from_home_and_lifts(scene):
    hand, arm, backend = scene
    spec = get_object("box_050_050_050")
    # top grasp: the WSG 50's fingertips 3.5 cm down the sides of the 5 cm cube
    g = _grasp(hand, [0.0, 0.0, 0.17, 1.0, 0.0, 0.0, 0.0])
    reach = plan_arm_reach(arm, g.trajectory[0], g.trajectory[1], lift_height=0.2)
    assert reach.reachable, reach.reason
    out = execute_synthesised_grasp(backend, spec, hand, g, arm=reach, lift_height=0.2,
                                    hold_s=0.5)
    assert not out.error, out.reason
    assert backend.arm_body is not None
    # the engine followed the plan: the arm's joints end on its lift, the hand with it
    q_end = backend.get_arm_configuration()
    assert np.max(np.abs(q_end - reach.q_lift[-1])) < 0.05
    lifted = arm.wrist_pose(reach.q_lift[-1:])[0]
    assert np.linalg.norm(backend.get_hand_pose()[:3] - lifted[:3]) < 0.02
    assert out.arm_contacts_table == 0 and out.object_moved_reach < 0.005
    assert out.success, out.reason


def test_an_arm_driven_into_the_table_is_stopped_by_it(scene):
    """A reach the planner refuses (a link below the table top), executed anyway: the
    table pushes back on the arm's links and the hand does not get where IK put it."""
    hand, arm, backend = scene
    spec = get_object("box_050_050_050")
    side = [-0.2, 0.25, 0.03, 0.0, np.sin(np.pi / 4), 0.0, np.cos(np.pi / 4)]
    g = _grasp(hand, side)
    assert not plan_arm_reach(arm, g.trajectory[0], g.trajectory[1], lift_height=0.05).reachable
    reach = plan_arm_reach(arm, g.trajectory[0], g.trajectory[1], lift_height=0.05,
                           table_height=None)
    assert reach.reachable, reach.reason
    out = execute_synthesised_grasp(backend, spec, hand, g, arm=reach, lift_height=0.05,
                                    hold_s=0.0)
    assert not out.error, out.reason
    assert out.arm_contacts_table > 0


@pytest.mark.slow
def test_an_arm_episode_executes():
    from mantra.vision.episode import run_episode

    ep = run_episode("box_050_050_050", {
        "hand": "wsg50", "arm": "kuka_iiwa", "width": 160, "height": 120, "noise": False,
        "hold_s": 0.5, "max_cycles": 1, "max_safety_views": 2,
        "synthesis": {"n_candidates": 50, "n_iterations": 20}}, seed=0)
    assert ep.plan.chosen is not None and ep.plan.chosen.motion is not None
    m = ep.metrics()
    assert m["swept_arm"] > 0 and m["swept_voxels"] > m["swept_arm"]
    assert len(ep.executed["arm_q"]) == m["arm_waypoints"]
    assert ep.execution and not ep.execution["error"], ep.reason
