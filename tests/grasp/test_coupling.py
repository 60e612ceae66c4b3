"""Joint coupling in the search: every grasp a synthesis returns is one its hand can reach
(mimic joints equal, synergy ratios kept), for every built-in hand."""

import numpy as np
import pytest

import mantra
from mantra.grasp import as_object_model, bundled_demo, learn, synthesize
from mantra.grasp.contact_closure import close_to_contact
from mantra.grasp.query_density import fit_query_densities
from mantra.interfaces.expert import ExpertContext, GraspBatch

#: one bundled demonstration per built-in hand
DEMOS = {"wsg50": "wsg50_box", "kg3": "kg3_cylinder", "dlr_hit2": "dlr_hit2_cylinder",
         "softhand": "softhand_box", "allegro": "allegro_tripod",
         "robotiq_2f85": "robotiq_2f85_pinch", "jaco_hand": "jaco_hand_box"}


def test_every_builtin_hand_has_a_demo():
    assert set(DEMOS) == set(mantra.registry.names("hand"))


def test_wsg50_projection_equalises_the_jaws():
    hand = mantra.registry.create("hand", "wsg50", {})
    p = hand.project_to_coupling([[0.0189, 0.0247]])
    np.testing.assert_allclose(p, [[0.0218, 0.0218]], atol=1e-12)
    assert hand.coupling_residual([[0.0189, 0.0247]])[0] == pytest.approx(0.0029)
    assert hand.mimic_residual([[0.0189, 0.0247]])[0] == pytest.approx(0.0058)


@pytest.mark.parametrize("hand_name", sorted(DEMOS))
def test_synthesised_grasps_satisfy_the_coupling(hand_name):
    hand = mantra.registry.create("hand", hand_name, {})
    demo = bundled_demo(DEMOS[hand_name])
    model = learn(demo, "gmm")
    om = as_object_model(str(demo).replace(".yaml", "_cloud.npz"))
    grasps = synthesize(model, om, hand, config={"n_candidates": 60, "n_iterations": 15,
                                                "n_results": 10}, rng=3)
    assert grasps
    for g in grasps:
        assert hand.coupling_residual(g.joints)[0] < 1e-9, (hand_name, g.joints)
        assert hand.mimic_residual(g.joints)[0] < 1e-9
        assert hand.coupling_residual(g.pregrasp_joints)[0] < 1e-9


def test_contact_closure_moves_coupled_joints_together(wsg50, wsg_model_gmm):
    """Closure in actuation space: the WSG 50 jaws stay equal and stop when the first
    touches a box 1 cm off-centre (closing joint by joint, the other jaw went on)."""
    from mantra.geometry.primitives import box_surface

    pts, nrm = box_surface([0.05, 0.07, 0.12], 3000, np.random.default_rng(0))
    om = as_object_model((pts + [0.01, 0.0, 0.0], nrm))  # x in [-0.015, 0.035]
    query = fit_query_densities(wsg_model_gmm, om, rng=0)
    ctx = ExpertContext(hand=wsg50, object_model=om, query=query)
    # jaws open (a = 0) straddling the 5 cm side (pads 6-15 cm along the approach axis),
    # approach along -z (wrist rotated 180 degrees about x)
    W = np.array([[0.0, 0.0, 0.16, 1.0, 0.0, 0.0, 0.0]])
    out = close_to_contact(GraspBatch(W, wsg50.pregrasp_configuration()[None]), ctx)
    q = out.joints[0]
    assert q[0] == pytest.approx(q[1], abs=1e-12)
    gap = 0.104 - 2 * q[0]  # pad gap of the WSG 50 (plugins/hands/wsg50.py)
    assert 0.07 - 0.003 < gap < 0.07 + 0.006, gap  # the +x jaw touches at x = 0.035
