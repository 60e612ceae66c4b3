"""The package's own tests: mantra's conformance suites on its components.

    pip install --no-deps . && python -m pytest tests
"""

import pytest

from mantra.testing import parametrize_with_checks
from mantra_example_plugin.min_height import MinHeightExpert
from mantra_example_plugin.panda_like import PandaLikeHand


@parametrize_with_checks([PandaLikeHand, MinHeightExpert])
def test_conformance(component, check):
    check(component)


@pytest.mark.sim
def test_a_recorded_top_grasp_lifts_a_box():
    from mantra.testing.hand_checks import check_hand_lifts_box

    check_hand_lifts_box(PandaLikeHand)
