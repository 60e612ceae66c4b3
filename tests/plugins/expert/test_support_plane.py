import numpy as np

from mantra.interfaces.expert import GraspBatch
from mantra.plugins.experts.support_plane import SupportPlaneExpert
from mantra.testing import parametrize_with_checks
from mantra.testing.expert_checks import expert_fixture


@parametrize_with_checks([SupportPlaneExpert])
def test_conformance(component, check):
    check(component)


def test_the_demonstrated_grasp_is_above_its_table_and_a_sunk_one_is_not():
    """On the expert fixture (a demonstration grasp), a table just under the hand's lowest
    point accepts it; the same table 5 cm higher rejects it; no table accepts everything."""
    g, ctx = expert_fixture()
    batch = GraspBatch(g.wrist_poses[:1], g.joints[:1])
    e = SupportPlaneExpert(pregrasp_distance=0.0)
    low = float(e.lowest_point(batch, ctx)[0])
    assert SupportPlaneExpert(table_height=low - 0.01,
                              pregrasp_distance=0.0).log_value(batch, ctx)[0] == 0.0
    assert SupportPlaneExpert(table_height=low + 0.05,
                              pregrasp_distance=0.0).log_value(batch, ctx)[0] == -np.inf
    assert SupportPlaneExpert().log_value(batch, ctx)[0] == 0.0
