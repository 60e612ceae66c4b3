"""What a folder of meshes holds: one :class:`ObjectSource` per object.

The files of one object share a stem (the file name without its extension), in the same
folder:

- ``mug.obj`` (or ``.stl``, ``.ply``, ``.glb``, ``.gltf``): the visual mesh;
- ``mug_collision.obj``, ``mug_coll.obj`` or ``mug_col.obj`` (several: ``mug_collision_0.obj``,
  ``mug_collision_1.obj``, ...): the collision geometry, one convex part per file (and per
  ``o`` group of an OBJ, per mesh of a GLB);
- ``mug.urdf`` or a MuJoCo ``mug.xml``: the object's description; its collision elements
  (or geoms) are the collision geometry, and the meshes it names belong to it;
- ``mug.yaml``: a sidecar with what the geometry cannot say (``licence``, ``author``,
  ``source``, ``notes``, ``units``, ``mass``, ``density``, ``friction``, ``shape``).

A folder holding exactly one object gives it its name (``002_master_chef_can/textured.obj``
is ``002_master_chef_can``). ``LICENSE``/``COPYING``/``README`` files and a YAML with a
``licence`` key apply to every object in their folder and below. Hidden files are skipped.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from mantra.errors import ValidationError

MESH_SUFFIXES = (".obj", ".stl", ".ply", ".glb", ".gltf")
DESCRIPTION_SUFFIXES = (".urdf", ".xml", ".mjcf")
#: ``<stem>_collision``, ``<stem>_coll``, ``<stem>_col``, ``<stem>_collision_3``: collision
#: files of ``<stem>``
_COLLISION_RE = re.compile(r"^(?P<stem>.+?)_(?:collision|coll|col)(?:_\d+)?$", re.IGNORECASE)
#: keys a sidecar YAML may hold, with their types
SIDECAR_KEYS: dict[str, type | tuple[type, ...]] = {
    "licence": str, "license": str, "author": str, "source": str, "url": str,
    "notes": str, "description": str, "units": str, "mass": (int, float),
    "density": (int, float), "friction": (int, float), "shape": str, "id": str,
}
_LICENCE_FILES = ("license", "licence", "copying")
#: well-known licences recognised in a LICENSE text (first match wins), as SPDX ids
_KNOWN_LICENCES = (
    ("creative commons attribution-noncommercial-sharealike", "CC-BY-NC-SA-4.0"),
    ("attribution-noncommercial-sharealike", "CC-BY-NC-SA-4.0"),
    ("attribution-noncommercial", "CC-BY-NC-4.0"),
    ("attribution-sharealike", "CC-BY-SA-4.0"),
    ("creative commons attribution 4.0", "CC-BY-4.0"),
    ("cc-by-4.0", "CC-BY-4.0"),
    ("cc by 4.0", "CC-BY-4.0"),
    ("cc0", "CC0-1.0"),
    ("public domain", "public domain"),
    ("mit license", "MIT"),
    ("permission is hereby granted, free of charge", "MIT"),
    ("apache license", "Apache-2.0"),
    ("bsd 3-clause", "BSD-3-Clause"),
    ("redistribution and use in source and binary forms", "BSD"),
    ("gnu general public license", "GPL"),
    ("zlib license", "Zlib"),
)


@dataclass
class ObjectSource:
    """The input files of one object (paths absolute) and what its sidecars say."""

    id: str
    folder: Path
    visual: Path | None = None
    collision: list[Path] = field(default_factory=list)
    description: Path | None = None
    description_kind: str = ""  # "urdf" or "mjcf"
    sidecar: dict[str, Any] = field(default_factory=dict)
    sidecar_path: Path | None = None
    licence: str = ""
    licence_file: Path | None = None
    readme: Path | None = None
    readme_title: str = ""

    @property
    def main_file(self) -> Path:
        """The file that names the object in messages (the visual mesh, else the
        description)."""
        return self.visual or self.description or self.collision[0]

    def files(self) -> list[Path]:
        """Every geometry file of the object (for provenance)."""
        return [p for p in [self.visual, self.description, *self.collision] if p]


def object_id(name: str) -> str:
    """A manifest id from a file or folder name: lower case, ``[a-z0-9_]``."""
    s = re.sub(r"[^a-z0-9_]+", "_", name.lower()).strip("_")
    return s or "object"


def _description_kind(path: Path) -> str:
    """``urdf``, ``mjcf`` or ``""`` (another XML) from the root element."""
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        if path.suffix.lower() == ".urdf":
            raise ValidationError(f"{path}: not a readable URDF ({exc}); fix the XML or "
                                  "remove the file from the folder") from None
        return ""
    return {"robot": "urdf", "mujoco": "mjcf"}.get(root.tag, "")


def _referenced_meshes(path: Path, kind: str) -> set[Path]:
    """Mesh files a URDF (``<mesh filename>``) or MJCF (``<asset><mesh file>``) names."""
    root = ET.parse(path).getroot()
    out: set[Path] = set()
    if kind == "urdf":
        for m in root.iter("mesh"):
            fn = m.get("filename", "")
            if fn and not fn.startswith("package://"):
                out.add((path.parent / fn.removeprefix("file://")).resolve())
    else:
        comp = root.find("compiler")
        meshdir = comp.get("meshdir", "") if comp is not None else ""
        for m in root.iter("mesh"):
            fn = m.get("file", "")
            if fn:
                out.add((path.parent / meshdir / fn).resolve())
    return out


def _read_sidecar(path: Path) -> dict[str, Any]:
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise ValidationError(f"{path}: not a readable YAML sidecar ({exc}); fix it or "
                              "remove it from the folder") from None
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise ValidationError(f"{path}: a sidecar must be a mapping of "
                              f"{', '.join(SIDECAR_KEYS)}; got {type(doc).__name__}")
    out: dict[str, Any] = {}
    entries: dict[str, Any] = doc
    for k, v in entries.items():
        if k not in SIDECAR_KEYS:
            continue  # other tools' keys are not ours to judge
        if not isinstance(v, SIDECAR_KEYS[k]) or isinstance(v, bool):
            raise ValidationError(f"{path}: '{k}' must be a "
                                  f"{'number' if k in ('mass', 'density', 'friction') else 'string'};"
                                  f" got {v!r}")
        if isinstance(v, (int, float)) and not (v > 0 or k == "friction" and v == 0):
            raise ValidationError(f"{path}: '{k}' must be > 0 (friction >= 0); got {v!r}")
        if k == "units" and v not in ("m", "cm", "mm"):
            raise ValidationError(f"{path}: 'units' must be m, cm or mm; got {v!r}")
        out["licence" if k == "license" else k] = v
    return out


def licence_from_text(text: str) -> str:
    """An SPDX-like id of a licence text, else its first non-empty line."""
    low = " ".join(text.lower().split())
    for key, spdx in _KNOWN_LICENCES:
        if key in low:
            return spdx
    first = next((ln.strip() for ln in text.splitlines() if ln.strip()), "")
    return first[:80]


def _folder_notes(d: Path) -> tuple[str, Path | None, Path | None, str]:
    """``(licence, licence file, readme, readme title)`` a folder itself declares."""
    licence, lic_file, readme, title = "", None, None, ""
    for p in sorted(d.iterdir()):
        if p.name.startswith(".") or not p.is_file():
            continue
        low = p.stem.lower()
        if low in _LICENCE_FILES or p.name.lower() in _LICENCE_FILES:
            text = p.read_text(encoding="utf-8", errors="replace")
            licence, lic_file = licence_from_text(text), p
        elif low == "readme" and readme is None:
            readme = p
            text = p.read_text(encoding="utf-8", errors="replace")
            title = next((ln.strip().lstrip("#").strip() for ln in text.splitlines()
                          if ln.strip()), "")[:120]
    return licence, lic_file, readme, title


def scan_folder(root: str | Path) -> tuple[list[ObjectSource], list[str]]:
    """The objects of a folder (and its subfolders), sorted by id, and notes about files
    that were left out.

    Raises
    ------
    ValidationError
        The folder does not exist, is a file, holds no mesh or description, or a
        description/sidecar in it cannot be read.
    """
    root_p = Path(root).expanduser()
    if not root_p.exists():
        raise ValidationError(f"folder {str(root)!r} does not exist; give the folder that "
                              "holds your meshes (.obj, .stl, .ply, .glb)")
    if not root_p.is_dir():
        raise ValidationError(f"{str(root)!r} is a file, not a folder; give the folder that "
                              "holds it (every mesh in it becomes an object)")
    root_p = root_p.resolve()
    notes: list[str] = []
    dirs = sorted([root_p, *(p for p in root_p.rglob("*") if p.is_dir()
                             and not any(s.startswith(".") for s in p.relative_to(root_p).parts))])
    per_dir: dict[Path, list[ObjectSource]] = {}
    folder_meta: dict[Path, tuple[str, Path | None, Path | None, str, dict[str, Any]]] = {}
    for d in dirs:
        files = sorted(p for p in d.iterdir() if p.is_file() and not p.name.startswith("."))
        licence, lic_file, readme, title = _folder_notes(d)
        dir_yaml: dict[str, Any] = {}
        descriptions: dict[str, tuple[Path, str]] = {}
        for p in files:
            if p.suffix.lower() in DESCRIPTION_SUFFIXES:
                kind = _description_kind(p)
                if kind:
                    descriptions[p.stem] = (p, kind)
        consumed: set[Path] = set()
        for p, kind in descriptions.values():
            consumed |= _referenced_meshes(p, kind)
        meshes = [p for p in files if p.suffix.lower() in MESH_SUFFIXES]
        yamls = {p.stem: p for p in files if p.suffix.lower() in (".yaml", ".yml")}
        stems: dict[str, ObjectSource] = {}
        collisions: list[tuple[str, Path]] = []
        for p in meshes:
            m = _COLLISION_RE.match(p.stem)
            if m:
                collisions.append((m.group("stem"), p))
            elif p.resolve() in consumed and p.stem not in descriptions:
                continue  # a mesh a description names is part of that object
            else:
                stems.setdefault(p.stem, ObjectSource(p.stem, d)).visual = p
        for stem, (p, kind) in descriptions.items():
            src = stems.setdefault(stem, ObjectSource(stem, d))
            src.description, src.description_kind = p, kind
        for stem, p in collisions:
            if stem in stems:
                stems[stem].collision.append(p)
            elif p.resolve() not in consumed:
                notes.append(f"{p.relative_to(root_p)}: a collision mesh without a visual "
                             f"mesh {stem}.* beside it; left out")
        for stem, src in stems.items():
            if stem in yamls:
                src.sidecar, src.sidecar_path = _read_sidecar(yamls[stem]), yamls[stem]
        for stem, p in yamls.items():
            if stem not in stems:
                try:
                    doc = yaml.safe_load(p.read_text(encoding="utf-8"))
                except (OSError, UnicodeDecodeError, yaml.YAMLError):
                    continue
                if isinstance(doc, dict) and ("licence" in doc or "license" in doc):
                    dir_yaml = _read_sidecar(p)
                    licence = licence or dir_yaml.get("licence", "")
                    lic_file = lic_file or p
        parent_meta = folder_meta.get(d.parent) if d != root_p else None
        if parent_meta is not None:  # inherit what the folders above declare
            licence = licence or parent_meta[0]
            lic_file = lic_file or parent_meta[1]
            readme, title = (readme, title) if readme else (parent_meta[2], parent_meta[3])
            dir_yaml = {**parent_meta[4], **dir_yaml}
        folder_meta[d] = (licence, lic_file, readme, title, dir_yaml)
        for src in stems.values():
            src.licence, src.licence_file = licence, lic_file
            src.readme, src.readme_title = readme, title
            src.sidecar = {**{k: v for k, v in dir_yaml.items() if k != "units"}, **src.sidecar}
        if stems:
            per_dir[d] = sorted(stems.values(), key=lambda s: s.id)
    if not per_dir:
        raise ValidationError(
            f"folder {str(root)!r} holds no mesh ({', '.join(MESH_SUFFIXES)}) and no URDF or "
            "MJCF description (also searched its subfolders); give the folder your meshes are in")
    # a first-level folder holding one object names it (002_master_chef_can/google_16k/
    # textured.obj), else a folder holding one object, else the file's stem
    under: dict[str, int] = {}
    for d, srcs in per_dir.items():
        if d != root_p:
            top = d.relative_to(root_p).parts[0]
            under[top] = under.get(top, 0) + len(srcs)
    out: list[ObjectSource] = []
    for d, srcs in per_dir.items():
        rel = d.relative_to(root_p).parts
        for s in srcs:
            if s.sidecar.get("id"):
                name = s.sidecar["id"]
            elif rel and under[rel[0]] == 1:
                name = rel[0]
            elif rel and len(srcs) == 1:
                name = d.name
            else:
                name = s.id
            s.id = object_id(name)
            out.append(s)
    for s in out:  # the same name in two folders: prefix the folder
        if sum(o.id == s.id for o in out) > 1 and s.folder != root_p:
            s.id = object_id(f"{'_'.join(s.folder.relative_to(root_p).parts)}_{s.id}")
    seen: dict[str, int] = {}
    for s in sorted(out, key=lambda s: str(s.main_file)):
        n = seen.get(s.id, 0)
        seen[s.id] = n + 1
        if n:
            s.id = f"{s.id}_{n + 1}"
    return sorted(out, key=lambda s: s.id), notes
