"""Meta-tests: every registered built-in component and benchmark has a test module."""

from pathlib import Path

import pytest

import mantra
import mantra.bench

TESTS = Path(__file__).parent


def _builtins():
    return [(k, n) for k, n, _c, s in mantra.registry.items() if s.distribution == "mantra"]


@pytest.mark.parametrize("kind, name", _builtins())
def test_component_has_a_test_module(kind, name):
    path = TESTS / "plugins" / kind / f"test_{name}.py"
    assert path.is_file(), f"{kind} {name!r} has no test module {path.relative_to(TESTS)}"
    text = path.read_text()
    assert "parametrize_with_checks" in text, f"{path.name} does not run the conformance suite"


@pytest.mark.parametrize("name", mantra.bench.available())
def test_benchmark_is_tested(name):
    text = (TESTS / "test_benchmarks.py").read_text()
    assert f'"{name}"' in text, f"benchmark {name!r} is not run by tests/test_benchmarks.py"


def test_no_plugin_failed_to_load():
    assert mantra.registry.failures == [], [str(f) for f in mantra.registry.failures]


def _check_groups():
    from mantra.testing.checks import check_group

    return sorted({check_group(c) for _k, _n, c, _s in mantra.registry.items()})


@pytest.mark.parametrize("group", _check_groups())
def test_every_kind_with_a_component_has_its_checks_module(group):
    """A kind (or the executor group) with a registered component has kind-specific
    conformance checks; kinds with no component yet are not required to."""
    from mantra.testing.checks import _BY_KIND, kind_checks_module

    kind_checks_module(group)  # raises naming the missing module
    assert _BY_KIND.get(group), f"mantra.testing has no checks registered for {group!r}"
