"""Plugin discovery through the ``mantra.plugins`` entry-point group.

Built-in plugins are declared in mantra's own pyproject.toml exactly as a third-party
package declares its own. Each entry point names a module implementing the
``mantra_register`` hook. A plugin that fails to import (or whose hook raises) is
recorded in ``registry.failures`` with its name, distribution, the missing package and
the extra that installs it; the other plugins still load.

Autoloading is turned off by ``MANTRA_DISABLE_PLUGIN_AUTOLOAD=1``; single plugins by
``MANTRA_DISABLED_PLUGINS=a,b`` or a pipeline's ``settings.disabled_plugins``.
"""

from __future__ import annotations

import importlib.metadata as md
import os
import warnings
from collections.abc import Iterable
from types import ModuleType
from typing import TYPE_CHECKING

import pluggy

from mantra import hookspecs
from mantra.component import extra_providing
from mantra.errors import MantraError, MantraWarning
from mantra.registry import PluginFailure, Source

if TYPE_CHECKING:
    from mantra.registry import Registry

GROUP = "mantra.plugins"


class PluginLoadWarning(MantraWarning):
    """A plugin failed to load; the others were loaded."""


def autoload_disabled() -> bool:
    return os.environ.get("MANTRA_DISABLE_PLUGIN_AUTOLOAD", "").strip() not in ("", "0", "false")


def env_disabled() -> set[str]:
    raw = os.environ.get("MANTRA_DISABLED_PLUGINS", "")
    return {p.strip() for p in raw.split(",") if p.strip()}


def new_plugin_manager() -> pluggy.PluginManager:
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    return pm


def _failure(ep_name: str, dist: md.Distribution | None, exc: BaseException) -> PluginFailure:
    dname = dist.metadata["Name"] if dist is not None else "<unknown distribution>"
    ver = dist.version if dist is not None else ""
    missing = None
    if isinstance(exc, ModuleNotFoundError) and exc.name:
        top = exc.name.split(".")[0]
        own = {dname.lower().replace("-", "_")}
        own |= {str(f).split("/")[0] for f in (dist.files or [])[:50]} if dist else set()
        # a module of the plugin's own package that is missing is a packaging bug of the
        # plugin, not a missing dependency
        if top.lower() not in own and top != "mantra":
            missing = top
    msg = f"{type(exc).__name__}: {exc}"
    return PluginFailure(ep_name, dname, ver, msg, missing, extra_providing(dist, missing or ""))


def register_module(registry: Registry, module: ModuleType, source: Source,
                    pm: pluggy.PluginManager | None = None) -> None:
    """Run one plugin module's ``mantra_register`` hook against ``registry``."""
    pm = pm or new_plugin_manager()
    if pm.get_plugin(source.plugin) is None:
        pm.register(module, name=source.plugin)
    registry._current = source
    try:
        for impl in pm.hook.mantra_register.get_hookimpls():
            if impl.plugin is module:
                impl.function(registry=registry)
    finally:
        registry._current = Source()


def iter_entry_points() -> Iterable[md.EntryPoint]:
    """The plugins' entry points, mantra's own first (a third-party plugin may subclass a
    built-in component at import time), then in ``sys.path`` order."""
    seen = set()

    def builtin_first(ep: md.EntryPoint) -> int:
        dist = getattr(ep, "dist", None)
        return 0 if dist is not None and dist.metadata["Name"] == "mantra" else 1

    for ep in sorted(md.entry_points(group=GROUP), key=builtin_first):
        key = (ep.name, ep.value)
        if key in seen:  # the same distribution found twice on sys.path
            continue
        seen.add(key)
        yield ep


def load_plugins(registry: Registry, *, disabled: Iterable[str] = (),
                 force: bool = False) -> None:
    """Discover and register all plugins of the ``mantra.plugins`` entry-point group."""
    if autoload_disabled() and not force:
        return
    skip = set(disabled) | env_disabled()
    pm = new_plugin_manager()
    for ep in iter_entry_points():
        if ep.name in skip:
            continue
        dist = getattr(ep, "dist", None)
        src = Source(ep.name, dist.metadata["Name"] if dist else "<unknown>",
                     dist.version if dist else "")
        try:
            module = ep.load()
            register_module(registry, module, src, pm)
        except MantraError as exc:  # bad registration: the plugin is at fault
            f = PluginFailure(src.plugin, src.distribution, src.version, str(exc))
            registry.failures.append(f)
            warnings.warn(str(f), PluginLoadWarning, stacklevel=2)
        except Exception as exc:  # import failure or hook crash: report, keep going
            f = _failure(ep.name, dist, exc)
            registry.failures.append(f)
            warnings.warn(str(f), PluginLoadWarning, stacklevel=2)
