"""The conformance suite over every registered ``forward_model``, including third-party
plugins installed next to mantra (the built-ins also run it in their own test modules,
by default; this sweep is marked slow)."""

import pytest

import mantra
from mantra.testing import parametrize_with_checks

ALL = [mantra.registry.get("forward_model", n) for n in mantra.registry.names("forward_model")]


def test_the_thesis_models_are_registered():
    assert {"emdn", "mdn", "gp", "physics"} <= set(mantra.registry.names("forward_model"))


@pytest.mark.slow
@parametrize_with_checks(ALL)
def test_conformance_of_every_registered_forward_model(component, check):
    check(component)
