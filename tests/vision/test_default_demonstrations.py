"""The demonstration each hand learns from in active vision grasps like the hand can:
the DLR/HIT II's default (the thumb-opposed tripod) lifts a box the four-finger cylinder
wrap knocked off the table (issue 10's thumb, issue 13's dexterous hand)."""

import pytest

from mantra.eval.grasp_trial import run_grasp_trial
from mantra.vision.episode import DEMONSTRATIONS


@pytest.mark.sim
@pytest.mark.slow
@pytest.mark.parametrize("hand", sorted(DEMONSTRATIONS))
def test_default_demonstration_lifts_a_box(hand):
    res = run_grasp_trial("box_050_050_050", density="gmm", noise=True, seed=0,
                          hand=hand, demonstration=DEMONSTRATIONS[hand])
    assert res.success, res.reason
