"""The base every plugin component derives from.

A component declares ``kind``, ``name`` and a nested pydantic ``Params`` model with
``extra="forbid"``. It is constructed as ``cls(**params)``: the keywords are validated by
``Params`` so that a config's ``params:`` mapping and Python code look the same. Learned
state (for models) ends in ``_``; ``__init__`` only stores parameters (scikit-learn
style).
"""

from __future__ import annotations

import importlib.metadata as md
import importlib.util
import re
from typing import Any, ClassVar

from pydantic import BaseModel, ConfigDict
from pydantic import ValidationError as PydanticValidationError

from mantra.errors import ConfigError, PluginError

#: import names whose distribution name differs (import -> distribution)
_DIST_ALIASES = {"sklearn": "scikit-learn", "cv2": "opencv-python", "yaml": "pyyaml",
                 "octomap": "octomap-python", "serial": "pyserial"}
_found: set[str] = set()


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
    #: import names of the optional packages the component needs at run time (it imports
    #: them lazily). ``mantra plugins`` marks a component when one is missing, naming the
    #: extra of its distribution that installs it; constructing it raises a PluginError.
    requires_packages: ClassVar[tuple[str, ...]] = ()

    def __init__(self, **params: Any) -> None:
        missing = missing_requirements(type(self))
        if missing:
            raise PluginError(
                f"{self.kind or 'component'} {self.name or type(self).__name__!r} needs "
                f"{', '.join(repr(m) for m in missing)}, which is not installed; install it "
                f"with: {install_hint(type(self), missing)}"
            )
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


def missing_requirements(cls: type) -> list[str]:
    """The import names of ``cls.requires_packages`` that this interpreter cannot find."""
    out = []
    for mod in getattr(cls, "requires_packages", ()):
        if mod in _found:
            continue
        try:
            ok = importlib.util.find_spec(mod) is not None
        except (ImportError, ValueError):
            ok = False
        if ok:
            _found.add(mod)
        else:
            out.append(mod)
    return out


def distribution_of(cls: type) -> md.Distribution | None:
    """The installed distribution that ships the module defining ``cls`` (or None)."""
    top = cls.__module__.split(".")[0]
    for name in md.packages_distributions().get(top, []):
        try:
            return md.distribution(name)
        except md.PackageNotFoundError:
            continue
    return None


def extra_providing(dist: md.Distribution | None, module: str) -> str | None:
    """The extra of ``dist`` whose requirements provide the top-level import ``module``."""
    if dist is None or not module:
        return None
    want = {module.lower(), module.lower().replace("_", "-")}
    if module in _DIST_ALIASES:
        want.add(_DIST_ALIASES[module])
    own = (dist.metadata["Name"] or "").lower()
    extras = []
    for req in dist.requires or []:
        m = re.match(r"^\s*([A-Za-z0-9_.\-]+)[^;]*;\s*(.*)$", req)
        if not m:
            continue
        name, marker = m.group(1).lower(), m.group(2)
        em = re.search(r"extra\s*==\s*['\"]([^'\"]+)['\"]", marker)
        if em and name in want and name != own:
            extras.append(em.group(1))
    # the narrowest extra that has it (``learn`` rather than ``all``)
    return next((e for e in extras if e != "all"), extras[0] if extras else None)


def install_hint(cls: type, missing: list[str]) -> str:
    """``pip install ...`` that installs ``missing`` for ``cls``: its distribution's extra
    when one provides them, else the modules by name."""
    dist = distribution_of(cls)
    extras = {extra_providing(dist, m) for m in missing}
    if dist is not None and None not in extras:
        pkg = f"{dist.metadata['Name']}[{','.join(sorted(e for e in extras if e))}]"
        lock = " -c requirements.lock" if dist.metadata["Name"] == "mantra" else ""
        return f"pip install{lock} '{pkg}'"
    return "pip install " + " ".join(_DIST_ALIASES.get(m, m) for m in missing)
