"""SAPIEN backend: conformance suite, grasp execution, pushing, errors
(the cases are shared with every physics backend: ``tests/sim_cases.py``)."""

import numpy as np
import pytest

pytest.importorskip("sapien")

import sim_cases  # noqa: E402

import mantra  # noqa: E402
from mantra.testing import parametrize_with_checks  # noqa: E402

Sapien = mantra.registry.get("backend", "sapien")
pytestmark = pytest.mark.sim


@parametrize_with_checks([Sapien])
def test_conformance(component, check):
    check(component)


@sim_cases.parametrize_cases
def test_case(case):
    case(Sapien)


def _corrupt(b, oid):
    b._bodies[oid].components[0].set_linear_velocity([np.nan, 0.0, 0.0])


def test_exploding_simulation_is_a_backend_error():
    sim_cases.check_exploding_simulation_is_a_backend_error(Sapien, _corrupt)
