"""The demonstration each hand learns from in active vision grasps like the hand can:
the DLR/HIT II's default (the thumb-opposed tripod) lifts a box the four-finger cylinder
wrap knocked off the table (issue 10's thumb, issue 13's dexterous hand)."""

import pytest

from mantra import registry
from mantra.eval.grasp_trial import run_grasp_trial
from mantra.grasp.demonstration import default_demonstration


def test_each_built_in_hand_declares_its_default_demonstration():
    from mantra.grasp import bundled_demos
    from mantra.grasp.demonstration import demonstration_path as demo_path
    from mantra.grasp.demonstration import read_demonstration_hand

    for hand in registry.names("hand"):
        d = default_demonstration(hand)
        assert d in bundled_demos() and read_demonstration_hand(demo_path(d)) == hand
    assert default_demonstration("dlr_hit2") == "dlr_hit2_tripod"


@pytest.mark.sim
@pytest.mark.slow
@pytest.mark.parametrize("hand", ["dlr_hit2", "wsg50"])
def test_default_demonstration_lifts_a_box(hand):
    res = run_grasp_trial("box_050_050_050", density="gmm", noise=True, seed=0,
                          hand=hand, demonstration=default_demonstration(hand))
    assert res.success, res.reason
