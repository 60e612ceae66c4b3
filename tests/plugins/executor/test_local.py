import pytest

import mantra
from mantra.errors import ConfigError
from mantra.testing import parametrize_with_checks

Local = mantra.registry.get("executor", "local")


@parametrize_with_checks([Local])
def test_conformance(component, check):
    check(component)


def _cube(x):
    return x**3


def test_pool_runs_all_tasks():
    ex = Local(workers=2)
    out = dict(ex.imap_unordered(_cube, range(10)))
    assert out == {i: i**3 for i in range(10)}


def test_bad_params():
    with pytest.raises(ConfigError):
        Local(workers=-1)
    with pytest.raises(ConfigError):
        Local(start_method="threads")
