import pytest

import mantra
from mantra.testing import parametrize_with_checks

Ray = mantra.registry.get("executor", "ray")


@pytest.mark.slow
@parametrize_with_checks([Ray])
def test_conformance(component, check):
    pytest.importorskip("ray", reason="the ray extra is not installed")
    check(component)
