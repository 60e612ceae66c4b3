"""Object sets: the objects a command grasps, pushes or looks at (thesis section 5.6.1).

An object set is a versioned manifest YAML listing objects (:class:`ObjectSpec` entries).
The built-in one, ``mantra/data/objects/manifest.yaml`` (kernel package data), is the
test-object set of the simulated experiments (Fig. 5.10): at least 60 varied objects
(box-like, cylindrical, spherical, convex and non-convex, of several sizes), each small
enough for a parallel gripper with a ~10 cm aperture. Any other manifest is a set too:
``mantra objects import FOLDER -o set.yaml`` turns a folder of meshes into one
(:mod:`mantra.object_import`), and a plugin ships its own with
``registry.add_object_set(name, path)`` (the built-in set is registered that way, as
``builtin``). Every command taking an object id takes ``--objects NAME|FILE``
(:func:`object_set_path`).

Paths are written with a source prefix so a manifest is portable:

- ``pybullet_data:<relative path>``: a file shipped in the ``pybullet_data`` package;
- ``objects:<relative path>``: a file relative to the manifest's folder (the built-in
  set's generated primitives, an imported set's meshes and URDFs);
- anything else is a file path (relative ones from the current directory).

Every object has one rest pose on the table (top at ``z = 0``), ``pose``; the thesis
places each object at the same pose for every trial. Imported objects also list every
stable pose found (``rest_poses``, with their frequency). For the built-in set
``scripts/generate_object_manifest.py`` rebuilds the manifest: it writes the primitive
URDFs, scales each object into the gripper's range, drops it just above the table, lets
it settle for 1 s in PyBullet and records the settled pose (objects that keep moving are
left out).
"""

from __future__ import annotations

import functools
import re
from pathlib import Path

import yaml
from pydantic import ValidationError as PydanticValidationError

from mantra.component import format_pydantic_errors
from mantra.errors import ConfigError, ValidationError
from mantra.interfaces.backend import ObjectSpec

MANIFEST_VERSION = 1

#: the name the built-in set is registered under (the ``object_sets`` plugin), the
#: documented default of every ``--objects`` option
BUILTIN_SET = "builtin"

_SET_NAME = re.compile(r"^[a-z][a-z0-9_]*$")


def objects_dir() -> Path:
    """Folder of the built-in object set (holds ``manifest.yaml`` and ``primitives/``)."""
    return Path(__file__).resolve().parent / "data" / "objects"


def builtin_manifest() -> Path:
    """The built-in set's manifest file."""
    return objects_dir() / "manifest.yaml"


def object_set_path(objects: str | Path | None = None) -> Path:
    """The manifest file of an object set.

    Parameters
    ----------
    objects : str or path, optional
        ``None`` or ``"default"``: the built-in set; a name (lower-case letters, digits,
        ``_``): a set a plugin registered (``registry.add_object_set``, ``mantra objects
        sets`` lists them); anything else: a manifest YAML file.

    Raises
    ------
    ConfigError
        An unknown set name (listing the registered ones) or a missing manifest file.
    """
    if objects is None or str(objects) == "default":
        return builtin_manifest()
    ref = str(objects)
    if isinstance(objects, str) and _SET_NAME.match(ref):
        from mantra.registry import registry

        sets = registry.object_sets()
        if ref in sets:
            return sets[ref]
        from mantra.plugin_manager import autoload_disabled

        why = (" (plugin autoloading is off: MANTRA_DISABLE_PLUGIN_AUTOLOAD)"
               if autoload_disabled() else "")
        raise ConfigError(
            f"unknown object set {ref!r}; registered sets: {', '.join(sets) or 'none'}{why}. "
            "Give one of them or a manifest YAML file (e.g. one written by 'mantra objects "
            "import FOLDER -o set.yaml')")
    p = Path(ref).expanduser()
    if not p.is_file():
        raise ConfigError(
            f"object manifest {ref!r} does not exist"
            + (" (it is a folder; give its manifest YAML)" if p.is_dir() else "")
            + "; give a manifest YAML file or a registered set name ('mantra objects sets')")
    return p


def _pybullet_data() -> Path:
    try:
        import pybullet_data
    except ImportError as exc:  # pragma: no cover - depends on the install
        raise ConfigError(
            "objects with a 'pybullet_data:' path need pybullet; install mantra[sim]"
        ) from exc
    return Path(pybullet_data.getDataPath())


def resolve_path(path: str, base: Path | None = None) -> Path:
    """Turn a manifest path (``pybullet_data:...``, ``objects:...`` or a file path) into a
    file path."""
    if path.startswith("pybullet_data:"):
        return _pybullet_data() / path.split(":", 1)[1]
    if path.startswith("objects:"):
        return (base or objects_dir()) / path.split(":", 1)[1]
    return Path(path)


def object_set_ref(objects: str | Path | None) -> str | None:
    """How a stored result names an object set: ``None`` for the built-in one, a
    registered set by its name, a manifest by its absolute path (checked to exist)."""
    if objects is None or str(objects) in ("default", BUILTIN_SET):
        return None
    p = object_set_path(objects)
    return str(objects) if isinstance(objects, str) and _SET_NAME.match(str(objects)) \
        else str(p.resolve())


def load_manifest(path: str | Path | None = None) -> list[ObjectSpec]:
    """Read an object set into object specs with resolved file paths.

    Parameters
    ----------
    path : str or path, optional
        A manifest YAML or a registered set name (see :func:`object_set_path`; default:
        the built-in set).

    Raises
    ------
    ConfigError
        Unknown set, wrong version, duplicate ids or invalid entries (each named).
    """
    return list(_load_manifest_cached(str(object_set_path(path).resolve())))


@functools.lru_cache(maxsize=4)
def _load_manifest_cached(path: str) -> tuple[ObjectSpec, ...]:
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"object manifest {path!r} does not exist")
    try:
        data = yaml.safe_load(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ConfigError(f"object manifest {path!r} is not a YAML text file ({exc}); give a "
                          "manifest like configs/objects_random_100_139.yaml") from None
    if not isinstance(data, dict) or data.get("version") != MANIFEST_VERSION:
        got = data.get("version") if isinstance(data, dict) else type(data).__name__
        raise ConfigError(
            f"object manifest {path!r} must have 'version: {MANIFEST_VERSION}'; got {got!r}"
        )
    entries = data.get("objects")
    if not isinstance(entries, list) or not entries:
        raise ConfigError(f"object manifest {path!r} has no 'objects' list")
    problems, specs, seen = [], [], set()
    for i, e in enumerate(entries):
        if not isinstance(e, dict):
            problems.append(f"objects[{i}]: must be a mapping")
            continue
        e = dict(e)
        oid = e.get("id", f"#{i}")
        if oid in seen:
            problems.append(f"objects[{i}]: duplicate id {oid!r}")
        seen.add(oid)
        raw = str(e.get("path", ""))
        if not e.get("source"):
            e["source"] = raw.split(":", 1)[0] if ":" in raw else "file"
        e["path"] = str(resolve_path(raw, p.parent))
        try:
            specs.append(ObjectSpec(**e))
        except PydanticValidationError as exc:
            problems += [f"objects[{i}] ({oid}): {ln}" for ln in format_pydantic_errors(exc)]
    if problems:
        raise ConfigError(problems, source=f"object manifest {path}")
    return tuple(specs)


def get_object(object_id: str, manifest: str | Path | None = None) -> ObjectSpec:
    """The spec of one object by id from an object set (a manifest path or a registered
    set name, default the built-in set); unknown ids list what is available."""
    specs = load_manifest(manifest)
    for s in specs:
        if s.id == object_id:
            return s
    ids = ", ".join(s.id for s in specs)
    where = "the manifest" if manifest is None else f"object set {str(manifest)!r}"
    raise ValidationError(f"unknown object {object_id!r}; {where} has: {ids}")


def clear_manifest_cache() -> None:
    """Forget manifests read so far (after a manifest file was rewritten)."""
    _load_manifest_cached.cache_clear()
