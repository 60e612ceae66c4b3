"""mantra: generative grasp synthesis, active vision and uncertainty-averse pushing.

Public API (stable)::

    import mantra
    mantra.registry.get(kind, name)     # component class; UnknownComponentError lists names
    mantra.registry.names(kind)         # sorted names
    mantra.load_pipeline(path_or_dict)  # validated pipeline config
"""

from __future__ import annotations

from typing import Any

from mantra.component import Component, Params
from mantra.errors import (
    BackendError,
    ConfigError,
    MantraError,
    NotFittedError,
    PluginError,
    UnknownComponentError,
    ValidationError,
)
from mantra.hookspecs import hookimpl, hookspec
from mantra.registry import KINDS, Registry, registry

__version__ = "0.1.0"


def load_pipeline(source: Any) -> Any:
    """Load and validate a pipeline config from a YAML path, YAML text or a dict.

    Raises :class:`ConfigError` naming every bad field at once.
    """
    from mantra.config import load_pipeline as _load

    return _load(source)


__all__ = [
    "KINDS",
    "BackendError",
    "Component",
    "ConfigError",
    "MantraError",
    "NotFittedError",
    "Params",
    "PluginError",
    "Registry",
    "UnknownComponentError",
    "ValidationError",
    "__version__",
    "hookimpl",
    "hookspec",
    "load_pipeline",
    "registry",
]
