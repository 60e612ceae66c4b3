"""PyBullet backend: conformance suite, grasp execution, pushing, errors
(the cases are shared with every physics backend: ``tests/sim_cases.py``)."""

import numpy as np
import pytest

pytest.importorskip("pybullet")

import pybullet as pb  # noqa: E402
import sim_cases  # noqa: E402

import mantra  # noqa: E402
from mantra.testing import parametrize_with_checks  # noqa: E402

Pybullet = mantra.registry.get("backend", "pybullet")
pytestmark = pytest.mark.sim


@parametrize_with_checks([Pybullet])
def test_conformance(component, check):
    check(component)


@sim_cases.parametrize_cases
def test_case(case):
    case(Pybullet)


def _corrupt(b, oid):
    pb.resetBasePositionAndOrientation(oid, [np.nan, 0, 0], [0, 0, 0, 1], physicsClientId=b.client)


def test_exploding_simulation_is_a_backend_error():
    sim_cases.check_exploding_simulation_is_a_backend_error(Pybullet, _corrupt)
