import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mantra
from mantra.errors import ConfigError, ValidationError
from mantra.interfaces.expert import ExpertContext, GraspBatch
from mantra.testing import parametrize_with_checks

Expert = mantra.registry.get("expert", "axis_alignment")


@parametrize_with_checks([Expert])
def test_conformance(component, check):
    check(component)


def _grasps(quats):
    q = np.asarray(quats, float)
    w = np.concatenate([np.zeros((len(q), 3)), q], axis=1)
    return GraspBatch(w, np.zeros((len(q), 1)))


def test_aligned_is_best_and_value_in_unit_interval():
    ex = Expert(axis=[0, 0, -1], concentration=3.0)
    # identity: hand z points up (+z); flipped about x: hand z points down
    down = Rotation.from_euler("x", 180, degrees=True).as_quat()
    side = Rotation.from_euler("x", 90, degrees=True).as_quat()
    v = ex.log_value(_grasps([down, side, [0, 0, 0, 1]]), ExpertContext())
    assert v[0] == pytest.approx(0.0, abs=1e-12)
    assert v[1] == pytest.approx(-3.0)
    assert v[2] == pytest.approx(-6.0)
    assert np.all(np.exp(v) <= 1)


def test_bad_params_and_input():
    with pytest.raises(ConfigError, match="non-zero"):
        Expert(axis=[0, 0, 0])
    with pytest.raises(ConfigError):
        Expert(concentration=-1)
    with pytest.raises(ValidationError):
        Expert().log_value(GraspBatch(np.full((1, 7), np.nan), np.zeros((1, 1))),
                           ExpertContext())
