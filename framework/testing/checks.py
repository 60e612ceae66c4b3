"""Check registry, generic checks and the pytest parametrisation helper."""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Callable, Iterable
from typing import Any

from pydantic import BaseModel

from mantra.component import Component
from mantra.errors import ConfigError, MantraError

Check = Callable[[Any], None]

_GENERIC: list[Check] = []
_BY_KIND: dict[str, list[Check]] = {}
#: modules holding kind-specific checks, imported on first use (they may need numpy only);
#: a kind with a registered component must have its module (see :func:`kind_checks_module`)
_KIND_MODULES = {
    "density": "mantra.testing.density_checks",
    "hand": "mantra.testing.hand_checks",
    "expert": "mantra.testing.expert_checks",
    "backend": "mantra.testing.backend_checks",
    "sensor": "mantra.testing.sensor_checks",
    "forward_model": "mantra.testing.forward_model_checks",
    "view_utility": "mantra.testing.view_utility_checks",
    "executor": "mantra.testing.executor_checks",
}


def assert_raises(exc: type[BaseException], fn: Callable[[], Any], what: str,
                  contains: tuple[str, ...] = ()) -> None:
    """Fail the check ``what`` unless ``fn()`` raises ``exc`` (a subclass counts) whose
    message mentions every string of ``contains``; another exception or none is a finding.
    The one helper of every kind's conformance checks."""
    try:
        fn()
    except exc as e:
        for c in contains:
            assert c in str(e), f"{what}: message {str(e)!r} does not mention {c!r}"
        return
    except Exception as other:  # noqa: BLE001 - report the wrong type
        raise AssertionError(f"{what}: expected {exc.__name__}, got {type(other).__name__}: "
                             f"{other}") from other
    raise AssertionError(f"{what}: expected {exc.__name__}, nothing was raised")


def check_group(cls: Any) -> str:
    """The group of kind-specific checks for ``cls``: its kind."""
    return getattr(cls, "kind", "")


def register_check(kind: str | None = None) -> Callable[[Check], Check]:
    """Decorator adding a check for every component of ``kind`` (``None``: all kinds)."""

    def deco(fn: Check) -> Check:
        (_GENERIC if kind is None else _BY_KIND.setdefault(kind, [])).append(fn)
        return fn

    return deco


def kind_checks_module(group: str) -> str:
    """Import the module of kind-specific checks of ``group`` (a kind)
    and return its name.

    Raises
    ------
    MantraError
        The group has no checks module, or the module is missing: a component of a kind
        without kind-specific checks would otherwise pass on the generic checks alone.
    """
    mod = _KIND_MODULES.get(group)
    if mod is None:
        raise MantraError(
            f"no conformance checks for components of kind {group!r}; known kinds: "
            f"{', '.join(sorted(_KIND_MODULES))}"
        )
    try:
        importlib.import_module(mod)
    except ModuleNotFoundError as exc:
        if exc.name != mod:
            raise
        raise MantraError(
            f"kind {group!r} has a registered component but its conformance checks module "
            f"{mod} does not exist; write it (one @register_check({group!r}) function per "
            "check, see mantra.testing.density_checks)"
        ) from None
    return mod


def all_checks(cls: type) -> list[Check]:
    """Generic checks followed by the checks registered for ``cls.kind``.

    Raises :class:`MantraError` if the kind's checks module is missing
    (:func:`kind_checks_module`)."""
    kind = check_group(cls)
    kind_checks_module(kind)
    return list(_GENERIC) + list(_BY_KIND.get(kind, []))


def check_component(cls: Any) -> None:
    """Run every applicable check on ``cls``, skipping its declared known failures."""
    known = getattr(cls, "known_check_failures", {})
    for check in all_checks(cls):
        if check.__name__ not in known:
            check(cls)


def parametrize_with_checks(components: Iterable[Any]) -> Any:
    """``pytest.mark.parametrize("component, check", ...)`` with one id per check.

    Known failures (``cls.known_check_failures``) are marked ``xfail(strict=True)`` with
    their reason, so a check that starts passing is noticed.
    """
    import pytest

    params = []
    for cls in components:
        known = getattr(cls, "known_check_failures", {})
        for check in all_checks(cls):
            marks = []
            if check.__name__ in known:
                marks.append(pytest.mark.xfail(reason=known[check.__name__], strict=True))
            params.append(
                pytest.param(cls, check, id=f"{cls.kind}:{cls.name}-{check.__name__}",
                             marks=marks)
            )
    return pytest.mark.parametrize("component, check", params)


# -- generic checks -----------------------------------------------------------------


@register_check()
def check_has_identity(cls: Any) -> None:
    """Declares a kind, a name and derives from Component."""
    assert issubclass(cls, Component), f"{cls} must derive from mantra.Component"
    assert isinstance(cls.kind, str) and cls.kind, f"{cls.__name__}.kind is empty"
    assert isinstance(cls.name, str) and cls.name, f"{cls.__name__}.name is empty"


@register_check()
def check_has_docstring(cls: Any) -> None:
    """The class documents itself."""
    doc = inspect.getdoc(cls)
    assert doc and doc != inspect.getdoc(Component), f"{cls.__name__} has no docstring"


@register_check()
def check_params_forbid_extra(cls: Any) -> None:
    """``Params`` is a pydantic model rejecting unknown keys."""
    assert issubclass(cls.Params, BaseModel)
    assert cls.Params.model_config.get("extra") == "forbid", "Params must set extra='forbid'"


@register_check()
def check_constructible_from_defaults(cls: Any) -> None:
    """``cls()`` works: every parameter has a default."""
    cls()


@register_check()
def check_get_params_round_trip(cls: Any) -> None:
    """``cls(**obj.get_params())`` gives the same parameters; they survive JSON."""
    obj = cls()
    p = obj.get_params()
    assert isinstance(p, dict), "get_params() must return a dict"
    again = cls(**p).get_params()
    assert again == p, f"get_params round trip changed {p} into {again}"
    dumped = cls.Params(**p).model_dump(mode="json")
    assert cls(**dumped).get_params() == p, "params must survive a JSON round trip"


@register_check()
def check_rejects_unknown_params(cls: Any) -> None:
    """An unknown keyword raises ConfigError naming it."""
    try:
        cls(definitely_not_a_parameter=1)
    except ConfigError as exc:
        assert "definitely_not_a_parameter" in str(exc), str(exc)
    else:
        raise AssertionError("an unknown parameter was accepted")
