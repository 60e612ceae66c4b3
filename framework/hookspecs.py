"""All hook specifications of the ``mantra`` pluggy project.

A plugin module implements ``mantra_register`` and adds its component classes::

    from mantra import hookimpl

    @hookimpl
    def mantra_register(registry):
        registry.add("expert", MyExpert)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pluggy

if TYPE_CHECKING:
    from mantra.registry import Registry

PROJECT = "mantra"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def mantra_register(registry: Registry) -> None:
    """Add component classes to ``registry`` with ``registry.add(kind, cls)``.

    Called once per plugin, with keyword arguments only.
    """
