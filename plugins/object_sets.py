"""The built-in object set, ``builtin`` (thesis section 5.6.1): registered like any
plugin's set (``registry.add_object_set``), so ``mantra objects sets`` lists it beside
the sets of installed packages and ``--objects builtin`` names it."""

from mantra import hookimpl


@hookimpl
def mantra_register(registry):
    from mantra.objects import BUILTIN_SET, builtin_manifest

    registry.add_object_set(BUILTIN_SET, builtin_manifest())
