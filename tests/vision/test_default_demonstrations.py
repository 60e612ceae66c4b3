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
    """At least 3 of 4 seeds lift (with the DLR/HIT II's data-sheet grip force of 10 N per
    fingertip, seed 0 lifts the box and lets it slide out during the hold; 1-3 hold it)."""
    res = [run_grasp_trial("box_050_050_050", density="gmm", noise=True, seed=s,
                           hand=hand, demonstration=default_demonstration(hand))
           for s in range(4)]
    assert sum(r.success for r in res) >= 3, [r.reason for r in res]
