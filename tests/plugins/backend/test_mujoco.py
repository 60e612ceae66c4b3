"""MuJoCo backend: conformance suite, grasp execution, pushing, errors
(the cases are shared with every physics backend: ``tests/sim_cases.py``)."""

import numpy as np
import pytest

pytest.importorskip("mujoco")

import sim_cases  # noqa: E402

import mantra  # noqa: E402
from mantra.testing import parametrize_with_checks  # noqa: E402

Mujoco = mantra.registry.get("backend", "mujoco")
pytestmark = pytest.mark.sim


@parametrize_with_checks([Mujoco])
def test_conformance(component, check):
    check(component)


@sim_cases.parametrize_cases
def test_case(case):
    case(Mujoco)


def _corrupt(b, oid):
    b.data.qvel[b.model.jnt_dofadr[b.model.body_jntadr[b._bodies[oid].index[0]]]] = np.nan


def test_exploding_simulation_is_a_backend_error():
    sim_cases.check_exploding_simulation_is_a_backend_error(Mujoco, _corrupt)
