"""The analytic quasi-static planar push model (the backend-free stand-in world)."""

import numpy as np
import pytest

from mantra.control.planar_push import PlanarPushModel
from mantra.errors import ValidationError


def test_centre_push_translates_and_off_centre_push_rotates():
    m = PlanarPushModel(push_length=0.05)
    np.testing.assert_allclose(m.step([0, 0, 0], [1, 0, 0.5]), [0.05, 0, 0], atol=1e-12)
    # pushing +x on the -x face below the centre (a = 0, ry < 0) turns the box
    # counter-clockwise: omega = -ry * v / c^2 > 0
    x = m.step([0, 0, 0], [1, 0, 0.0])
    assert x[2] > 0.1 and 0 < x[0] < 0.05
    x = m.step([0, 0, 0], [1, 0, 1.0])
    assert x[2] < -0.1
    # the object frame turns with the box: pushing "+x" of a box at 90 deg moves it along +y
    np.testing.assert_allclose(m.step([0, 0, np.pi / 2], [1, 0, 0.5])[:2], [0, 0.05], atol=1e-12)


def test_push_length_scales_with_direction_norm():
    m = PlanarPushModel(push_length=0.05, through_centre=True)
    np.testing.assert_allclose(m.step([0, 0, 0], [0.0, 0.0, 0.5]), [0, 0, 0])
    np.testing.assert_allclose(m.step([0, 0, 0.3], [0.3, -0.4, 0.2])[:2],
                               0.05 * 0.5 * np.array([np.cos(0.3 + np.arctan2(-0.4, 0.3)),
                                                      np.sin(0.3 + np.arctan2(-0.4, 0.3))]),
                               atol=1e-12)


def test_predict_variance_from_perturbed_rollouts():
    x, u = np.zeros((4, 3)), np.tile([1.0, 0.2, 0.3], (4, 1))
    mean, var = PlanarPushModel().dynamics(x, u)
    assert mean.shape == var.shape == (4, 3) and np.all(var == 0)
    mean, var = PlanarPushModel(contact_noise=0.2, c_noise=0.2, n_rollouts=64).dynamics(x, u)
    assert np.all(var > 0) and np.isfinite(mean).all()


def test_bad_input():
    m = PlanarPushModel()
    with pytest.raises(ValidationError, match=r"\(B, 3\)"):
        m.dynamics(np.zeros((2, 3)), np.zeros((3, 3)))
    with pytest.raises(ValidationError, match="finite"):
        m.step([0, np.nan, 0], [1, 0, 0.5])
