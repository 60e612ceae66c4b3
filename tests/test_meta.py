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
