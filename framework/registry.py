"""The component registry: (kind, name) -> class.

Plugins add classes from their ``mantra_register`` hook; the kernel and users look them
up by kind and name. Plugins are discovered lazily, on the first lookup, so importing
``mantra`` stays cheap.
"""

from __future__ import annotations

import re
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from mantra.component import Component
from mantra.errors import PluginError, UnknownComponentError

#: the component kinds the kernel knows, with the interface module that defines each
KINDS: dict[str, str] = {
    "hand": "mantra.interfaces.hand:BaseHand",
    "density": "mantra.interfaces.density:BaseDensity",
    "expert": "mantra.interfaces.expert:BaseExpert",
    "sensor": "mantra.interfaces.sensor:BaseSensor",
    "view_utility": "mantra.interfaces.view_utility:BaseViewUtility",
    "forward_model": "mantra.interfaces.forward_model:BaseForwardModel",
    "backend": "mantra.interfaces.backend:BaseBackend",
    # compute executors (campaign trials in a process pool or on a cluster): their own
    # kind, not a family of ``backend`` (issue 21)
    "executor": "mantra.interfaces.executor:BaseExecutor",
}

_NAME_RE = re.compile(r"^[a-z][a-z0-9_]*$")


def interface_of(kind: str) -> tuple[type, ...]:
    """Return the base classes a component of ``kind`` may derive from (one of them)."""
    import importlib

    bases = []
    for ref in KINDS[kind].split("|"):
        mod, _, attr = ref.partition(":")
        bases.append(getattr(importlib.import_module(mod), attr))
    return tuple(bases)


@dataclass(frozen=True)
class Source:
    """Where a registered component came from."""

    plugin: str = "<direct>"
    distribution: str = "<none>"
    version: str = ""


@dataclass
class Entry:
    cls: type
    source: Source


@dataclass
class PluginFailure:
    """A plugin that could not be loaded; the others still load."""

    plugin: str
    distribution: str
    version: str
    message: str
    missing_module: str | None = None
    extra: str | None = None

    def __str__(self) -> str:
        s = f"plugin {self.plugin!r} from {self.distribution} {self.version} failed to load: "
        s += self.message
        if self.missing_module:
            lock = " -c requirements.lock" if self.distribution == "mantra" else ""
            hint = (
                f"pip install{lock} '{self.distribution}[{self.extra}]'"
                if self.extra
                else f"pip install {self.missing_module}"
            )
            s += f" (missing package {self.missing_module!r}; install it with: {hint})"
        return s


@dataclass
class Registry:
    """Maps ``(kind, name)`` to component classes.

    Use the module-level instance ``mantra.registry``; create private ones in tests.
    """

    autoload: bool = True
    _entries: dict[str, dict[str, Entry]] = field(default_factory=lambda: {k: {} for k in KINDS})
    failures: list[PluginFailure] = field(default_factory=list)
    _loaded: bool = False
    _loading: bool = False
    _current: Source = field(default_factory=Source)
    _lock: threading.RLock = field(default_factory=threading.RLock)
    #: demonstrations plugins ship: name -> (YAML path, where it came from)
    _demonstrations: dict[str, tuple[Path, Source]] = field(default_factory=dict)
    #: object sets plugins ship: name -> (manifest YAML path, where it came from)
    _object_sets: dict[str, tuple[Path, Source]] = field(default_factory=dict)

    # -- registration -------------------------------------------------------------
    def add(self, kind: str, cls: type, *, override: bool = False) -> type:
        """Register component class ``cls`` under ``kind`` and ``cls.name``.

        Raises
        ------
        PluginError
            If the kind is unknown, the class is not a proper component of that kind, or
            the name is taken and ``override`` is false.
        """
        src = self._current
        who = f"plugin {src.plugin!r} ({src.distribution} {src.version}) in hook mantra_register"
        if kind not in KINDS:
            raise PluginError(
                f"{who} registered {cls!r} under unknown kind {kind!r}; "
                f"kinds are: {', '.join(KINDS)}"
            )
        if not isinstance(cls, type) or not issubclass(cls, Component):
            raise PluginError(f"{who}: {cls!r} must be a class deriving from mantra.Component")
        bases = interface_of(kind)
        if not issubclass(cls, bases):
            names = " or ".join(f"{b.__module__}.{b.__qualname__}" for b in bases)
            raise PluginError(
                f"{who}: {cls.__qualname__} is registered as a {kind} but does not derive "
                f"from {names}"
            )
        if getattr(cls, "kind", None) != kind:
            raise PluginError(
                f"{who}: {cls.__qualname__}.kind is {getattr(cls, 'kind', None)!r}, "
                f"expected {kind!r}"
            )
        name = getattr(cls, "name", "")
        if not isinstance(name, str) or not _NAME_RE.match(name):
            raise PluginError(
                f"{who}: {cls.__qualname__}.name {name!r} is not a valid component name "
                "(lower-case letters, digits and '_', starting with a letter)"
            )
        params = getattr(cls, "Params", None)
        if (
            not isinstance(params, type)
            or not issubclass(params, BaseModel)
            or params.model_config.get("extra") != "forbid"
        ):
            raise PluginError(
                f"{who}: {cls.__qualname__}.Params must be a pydantic model with "
                "extra='forbid' (derive it from mantra.Params)"
            )
        with self._lock:
            table = self._entries[kind]
            if name in table and not override and table[name].cls is not cls:
                old = table[name].source
                raise PluginError(
                    f"{who}: {kind} {name!r} is already registered by plugin {old.plugin!r} "
                    f"({old.distribution} {old.version}); pass override=True to replace it"
                )
            table[name] = Entry(cls, src)
        return cls

    # -- lookup ---------------------------------------------------------------------
    def _ensure_loaded(self) -> None:
        if self._loaded or self._loading or not self.autoload:
            return
        from mantra.plugin_manager import load_plugins

        with self._lock:
            if self._loaded or self._loading:
                return
            self._loading = True
            try:
                load_plugins(self)
            finally:
                self._loading = False
                self._loaded = True

    def _check_kind(self, kind: str) -> None:
        if kind not in KINDS:
            raise UnknownComponentError("kind", kind, KINDS)

    def get(self, kind: str, name: str) -> type:
        """Return the class registered as ``(kind, name)``.

        Raises
        ------
        UnknownComponentError
            Listing the names available for ``kind``.
        """
        self._check_kind(kind)
        self._ensure_loaded()
        try:
            return self._entries[kind][name].cls
        except KeyError:
            raise UnknownComponentError(kind, name, self._entries[kind]) from None

    def add_pipeline(self, name: str, model: type, *, override: bool = False) -> type:
        """Make ``pipeline: <name>`` configs validate against ``model`` (a
        :class:`mantra.config.PipelineModel`); what a capability's plugin module calls
        from its ``mantra_register`` hook (``plugins/pipelines.py`` registers grasp and
        push). See :func:`mantra.config.register_pipeline`."""
        from mantra.config import register_pipeline
        from mantra.errors import ConfigError

        try:
            register_pipeline(name, model, override=override)
        except ConfigError as exc:
            src = self._current
            raise PluginError(f"plugin {src.plugin!r} ({src.distribution} {src.version}): "
                              f"{' '.join(str(exc).split())}") from None
        return model

    def add_demonstration(self, name: str, path: str | Path, *, override: bool = False
                          ) -> None:
        """Ship a demonstration: ``mantra grasp demos`` lists it and a config, a campaign
        or a hand's ``default_demonstration`` may name it. ``path`` is its YAML file (its
        cloud beside it), package data of the plugin's distribution."""
        src = self._current
        if not isinstance(name, str) or not _NAME_RE.match(name):
            raise PluginError(f"plugin {src.plugin!r}: demonstration name {name!r} must be "
                              "lower-case letters, digits and '_', starting with a letter")
        with self._lock:
            old = self._demonstrations.get(name)
            if old is not None and not override and old[0] != Path(path):
                raise PluginError(
                    f"plugin {src.plugin!r}: demonstration {name!r} is already shipped by "
                    f"plugin {old[1].plugin!r} ({old[0]}); pass override=True to replace it")
            self._demonstrations[name] = (Path(path), src)

    def demonstrations(self) -> dict[str, Path]:
        """Demonstrations the plugins ship, ``{name: YAML path}``."""
        self._ensure_loaded()
        return {k: v[0] for k, v in sorted(self._demonstrations.items())}

    def add_object_set(self, name: str, path: str | Path, *, override: bool = False) -> None:
        """Ship an object set: ``mantra objects sets`` lists it, and every command taking
        an object (``--objects NAME``) and a campaign (``objects: {manifest: NAME}``) may
        name it. ``path`` is its manifest YAML (:mod:`mantra.objects`; relative ``objects:``
        paths are taken from its folder), package data of the plugin's distribution."""
        src = self._current
        if not isinstance(name, str) or not _NAME_RE.match(name):
            raise PluginError(f"plugin {src.plugin!r}: object set name {name!r} must be "
                              "lower-case letters, digits and '_', starting with a letter")
        with self._lock:
            old = self._object_sets.get(name)
            if old is not None and not override and old[0] != Path(path):
                raise PluginError(
                    f"plugin {src.plugin!r}: object set {name!r} is already shipped by "
                    f"plugin {old[1].plugin!r} ({old[0]}); pass override=True to replace it")
            self._object_sets[name] = (Path(path), src)

    def object_sets(self) -> dict[str, Path]:
        """Object sets the plugins ship, ``{name: manifest path}``."""
        self._ensure_loaded()
        return {k: v[0] for k, v in sorted(self._object_sets.items())}

    def object_set_source(self, name: str) -> Source:
        """Which plugin shipped object set ``name`` (KeyError if none did)."""
        self._ensure_loaded()
        return self._object_sets[name][1]

    def create(self, kind: str, name: str, params: dict[str, Any] | None = None) -> Any:
        """Instantiate ``(kind, name)`` with ``params`` validated by its ``Params``."""
        return self.get(kind, name)(**(params or {}))

    def names(self, kind: str) -> list[str]:
        """Sorted names registered under ``kind``."""
        self._check_kind(kind)
        self._ensure_loaded()
        return sorted(self._entries[kind])

    def source(self, kind: str, name: str) -> Source:
        self.get(kind, name)
        return self._entries[kind][name].source

    def items(self) -> list[tuple[str, str, type, Source]]:
        """All registered ``(kind, name, cls, source)``, sorted."""
        self._ensure_loaded()
        return [
            (k, n, e.cls, e.source)
            for k in KINDS
            for n, e in sorted(self._entries[k].items())
        ]

    def remove(self, kind: str, name: str) -> None:
        self._check_kind(kind)
        self._entries[kind].pop(name, None)

    def reload(self, **kw: Any) -> None:
        """Forget everything and discover plugins again (tests, after installs)."""
        with self._lock:
            self._entries = {k: {} for k in KINDS}
            self._demonstrations = {}
            self._object_sets = {}
            self.failures = []
            self._loaded = False
        from mantra.plugin_manager import load_plugins

        with self._lock:
            self._loading = True
            try:
                load_plugins(self, **kw)
            finally:
                self._loading = False
                self._loaded = True


registry = Registry()
