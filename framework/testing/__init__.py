"""The conformance suite every plugin component must pass (like sklearn's check_estimator).

Usage in a test module::

    from mantra.testing import parametrize_with_checks

    @parametrize_with_checks([MyDensity])
    def test_conformance(component, check):
        check(component)

Each check is a function ``check_<what>(component_cls)`` that raises ``AssertionError``
on failure. Generic checks apply to every kind; kind-specific checks are registered with
:func:`register_check` (see ``mantra.testing.density_checks`` etc.). A component lists
known failures in ``known_check_failures = {"check_name": "reason"}``; they become xfail.
"""

from mantra.testing.checks import (
    all_checks,
    check_component,
    parametrize_with_checks,
    register_check,
)

__all__ = ["all_checks", "check_component", "parametrize_with_checks", "register_check"]
