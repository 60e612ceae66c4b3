"""The test-object set of the simulated experiments (thesis section 5.6.1, Fig. 5.10).

A versioned manifest, ``mantra/data/objects/manifest.yaml`` (kernel package data), lists at least
60 varied objects (box-like, cylindrical, spherical, convex and non-convex, of several
sizes), each small enough for a parallel gripper with a ~10 cm aperture. Paths are
written with a source prefix so the manifest is portable:

- ``pybullet_data:<relative path>``: a file shipped in the ``pybullet_data`` package;
- ``objects:<relative path>``: a file in the objects folder (generated primitives).

Every object has one rest pose on the table (top at ``z = 0``); the thesis places each
object at the same pose for every trial. ``scripts/generate_object_manifest.py`` rebuilds
the manifest: it writes the primitive URDFs, scales each object into the gripper's range,
drops it just above the table, lets it settle for 1 s in PyBullet and records the
settled pose (objects that keep moving are left out).
"""

from __future__ import annotations

import functools
from pathlib import Path

import yaml
from pydantic import ValidationError as PydanticValidationError

from mantra.component import format_pydantic_errors
from mantra.errors import ConfigError, ValidationError
from mantra.interfaces.backend import ObjectSpec

MANIFEST_VERSION = 1


def objects_dir() -> Path:
    """Folder of the built-in object set (holds ``manifest.yaml`` and ``primitives/``)."""
    return Path(__file__).resolve().parent / "data" / "objects"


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


def load_manifest(path: str | Path | None = None) -> list[ObjectSpec]:
    """Read a manifest into object specs with resolved file paths.

    Parameters
    ----------
    path : path, optional
        A manifest YAML (default: the built-in one).

    Raises
    ------
    ConfigError
        Wrong version, duplicate ids or invalid entries (each named).
    """
    p = Path(path) if path is not None else objects_dir() / "manifest.yaml"
    return list(_load_manifest_cached(str(p.resolve())))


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
    """The spec of one object by id; unknown ids list what is available."""
    for s in load_manifest(manifest):
        if s.id == object_id:
            return s
    ids = ", ".join(s.id for s in load_manifest(manifest))
    raise ValidationError(f"unknown object {object_id!r}; the manifest has: {ids}")


def clear_manifest_cache() -> None:
    """Forget manifests read so far (after a manifest file was rewritten)."""
    _load_manifest_cached.cache_clear()
