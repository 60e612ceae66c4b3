"""The base every plugin component derives from.

A component declares ``kind``, ``name`` and a nested pydantic ``Params`` model with
``extra="forbid"``. It is constructed as ``cls(**params)``: the keywords are validated by
``Params`` so that a config's ``params:`` mapping and Python code look the same. Learned
state (for models) ends in ``_``; ``__init__`` only stores parameters (scikit-learn
style).
"""

from __future__ import annotations

from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict
from pydantic import ValidationError as PydanticValidationError

from mantra.errors import ConfigError


class Params(BaseModel):
    """Base of every component's ``Params`` model: unknown keys are rejected."""

    model_config = ConfigDict(extra="forbid", frozen=True, arbitrary_types_allowed=False)


def format_pydantic_errors(exc: PydanticValidationError, prefix: str = "") -> list[str]:
    """Turn a pydantic error into one line per problem, naming the field."""
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err.get("loc", ()))
        where = f"{prefix}.{loc}" if prefix and loc else (prefix or loc or "<root>")
        kind = err.get("type", "")
        if kind == "extra_forbidden":
            lines.append(f"{where}: unknown parameter")
        else:
            got = err.get("input")
            got_s = repr(got)
            if len(got_s) > 60:
                got_s = got_s[:57] + "..."
            lines.append(f"{where}: {err.get('msg', 'invalid value')} (got {got_s})")
    return lines


class Component:
    """Base class of all plugin components.

    Subclasses set the class attributes ``kind`` and ``name`` and may define a nested
    ``Params(mantra.Params)`` model. Instances keep their validated parameters in
    ``self.params`` (a frozen pydantic model).
    """

    kind: ClassVar[str] = ""
    name: ClassVar[str] = ""
    Params: ClassVar[type[Params]] = Params
    #: checks of the conformance suite this component is known to fail: {check: reason}
    known_check_failures: ClassVar[dict[str, str]] = {}

    def __init__(self, **params: Any) -> None:
        try:
            self.params = self.Params(**params)
        except PydanticValidationError as exc:
            where = f"{self.kind or 'component'} {self.name or type(self).__name__!r}"
            allowed = ", ".join(sorted(self.Params.model_fields)) or "none"
            lines = format_pydantic_errors(exc)
            raise ConfigError(
                [f"parameter {ln}" for ln in lines] + [f"allowed parameters: {allowed}"],
                source=where,
            ) from None

    def get_params(self) -> dict[str, Any]:
        """Return the constructor keywords as a plain dict (``cls(**get_params())``)."""
        return self.params.model_dump(mode="python")

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"
