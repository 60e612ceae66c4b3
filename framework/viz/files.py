"""What a file given to ``mantra view`` is, and drawing the kinds the viewer knows.

:func:`detect_kind` looks inside the file (``.npz`` keys and metadata, JSON keys, the
SQLite header) rather than trusting the extension alone. The files are read by the
loaders their writers pair with (:func:`~mantra.geometry.pointcloud.load_point_cloud`,
:meth:`~mantra.grasp.GraspModel.load`, :func:`~mantra.grasp.load_grasps`,
:func:`~mantra.grasp.load_demonstration`); campaign stores are drawn by
:mod:`mantra.eval.trial_scene`.
"""

from __future__ import annotations

import json
import sqlite3
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import UnknownComponentError, ValidationError
from mantra.viz.layers import Scene

#: kind -> what it is (the error message for an unknown file lists these)
KINDS = {
    "cloud": "point cloud or object model (.ply, .pcd, .npz with 'points')",
    "mesh": "object mesh or one-link object URDF (.obj, .stl, .urdf)",
    "grasp_model": "grasp model (.npz from 'mantra grasp learn')",
    "grasps": "ranked grasps (.json from 'mantra grasp synthesize')",
    "demonstration": "grasp demonstration (.yaml/.json with 'waypoints')",
    "store": "campaign result store (.sqlite from 'mantra campaign run')",
}
_SQLITE_MAGIC = b"SQLite format 3\x00"


def _unknown(p: Path, why: str) -> ValidationError:
    kinds = "; ".join(KINDS.values())
    return ValidationError(f"cannot show {str(p)!r}: {why}; the viewer shows: {kinds}")


def detect_kind(path: str | Path) -> str:
    """The kind of ``path``, a key of :data:`KINDS`.

    Raises
    ------
    ValidationError
        The file does not exist or is none of the kinds.
    """
    p = Path(path)
    if not p.is_file():
        raise ValidationError(f"file {str(p)!r} does not exist")
    ext = p.suffix.lower()
    with open(p, "rb") as fh:
        head = fh.read(16)
    if head == _SQLITE_MAGIC:
        try:
            with sqlite3.connect(f"file:{p}?mode=ro", uri=True) as db:
                tables = {r[0] for r in db.execute(
                    "SELECT name FROM sqlite_master WHERE type='table'")}
        except sqlite3.DatabaseError as exc:
            raise _unknown(p, f"an unreadable SQLite file ({exc})") from None
        if "trials" in tables:
            return "store"
        raise _unknown(p, f"an SQLite file without a 'trials' table (tables: {sorted(tables)})")
    if ext in (".ply", ".pcd"):
        return "cloud"
    if ext in (".obj", ".stl", ".urdf"):
        return "mesh"
    if ext == ".npz":
        try:
            with np.load(p, allow_pickle=False) as z:
                keys = set(z.files)
                meta = bytes(z["__meta__"]).decode("utf-8") if "__meta__" in keys else None
        except (OSError, ValueError, zipfile.BadZipFile) as exc:
            raise _unknown(p, f"not a readable .npz ({exc})") from None
        if meta is not None:
            try:
                kind = json.loads(meta).get("kind")
            except (json.JSONDecodeError, AttributeError):
                kind = None
            if kind == "grasp_model":
                return "grasp_model"
            raise _unknown(p, f"an .npz model file of kind {kind!r}")
        if "points" in keys:
            return "cloud"
        raise _unknown(p, f"an .npz without 'points' or grasp-model metadata (keys: "
                          f"{sorted(keys)})")
    if ext in (".json", ".yaml", ".yml"):
        try:
            if ext == ".json":
                doc = json.loads(p.read_text())
            else:
                import yaml

                doc = yaml.safe_load(p.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError, ValueError) as exc:
            raise _unknown(p, f"unparsable {ext} ({exc})") from None
        except Exception as exc:  # yaml.YAMLError
            raise _unknown(p, f"unparsable {ext} ({type(exc).__name__})") from None
        if isinstance(doc, dict) and isinstance(doc.get("grasps"), list):
            return "grasps"
        if isinstance(doc, dict) and "waypoints" in doc and "object_cloud" in doc:
            return "demonstration"
        top = sorted(doc) if isinstance(doc, dict) else type(doc).__name__
        raise _unknown(p, f"a {ext} file that is neither grasps nor a demonstration "
                          f"(top level: {top})")
    raise _unknown(p, f"unknown extension {ext or '(none)'!r}")


def hand_for(name: str, source: str) -> Any:
    """The registered hand ``name`` needed to draw ``source``, or a clear error."""
    from mantra import registry

    try:
        return registry.create("hand", name, {})
    except UnknownComponentError:
        raise ValidationError(
            f"{source} was made for hand {name!r}, which is not installed (installed hands: "
            f"{', '.join(registry.names('hand'))}); install the plugin package that "
            "provides it") from None


def load_object_model(path: str | Path) -> Any:
    """An object model O(v, r) of a cloud file (normals in the file are used)."""
    from mantra.geometry.features import object_model_from_file

    return object_model_from_file(path)


def show_file(scene: Scene, path: str | Path, kind: str | None = None, *,
              top_k: int = 5, collision: bool = False) -> str:
    """Draw ``path`` into ``scene``; returns its kind. Stores: see
    :func:`mantra.eval.trial_scene.add_store_trial`."""
    from mantra.viz import scenes

    p = Path(path)
    kind = kind or detect_kind(p)
    if kind == "cloud":
        scenes.add_object(scene, load_object_model(p), free_name(scene, "object"),
                          label=f"object {p.name}")
    elif kind == "mesh":
        V, F = load_mesh(p)
        scenes.add_object_mesh(scene, V, F, name=free_name(scene, "object_mesh"))
    elif kind == "grasp_model":
        from mantra.grasp import GraspModel

        gm = GraspModel.load(p)
        hand = hand_for(gm.hand, f"grasp model {p.name}")
        scenes.add_grasp_model(scene, gm, _model_demonstration(gm, hand), hand,
                               prefix=_free_prefix(scene), collision=collision)
    elif kind == "demonstration":
        from mantra.grasp import learn

        demo_model = learn(p)
        hand = hand_for(demo_model.hand, f"demonstration {p.name}")
        scenes.add_grasp_model(scene, demo_model, _model_demonstration(demo_model, hand),
                               hand, prefix=_free_prefix(scene), collision=collision)
    elif kind == "grasps":
        from mantra.grasp import load_grasps

        grasps, meta = load_grasps(p)
        if not grasps:
            raise ValidationError(f"grasps file {str(p)!r} holds no grasps")
        hand = hand_for(grasps[0].hand, f"grasps file {p.name}")
        # the cloud the grasps were synthesised on: cloud_file is relative to the grasps
        # file (a sensed cloud is written beside it); older files name only their --cloud
        cands = [meta.get("cloud_file"), meta.get("cloud")]
        found = [c for ref in cands if isinstance(ref, str)
                 for c in (p.parent / ref, Path(ref)) if c.is_file()]
        if found and "object" not in scene.layers:
            scenes.add_object(scene, load_object_model(str(found[0])), "object",
                              label=f"object {found[0].name}")
        scenes.add_grasps(scene, grasps, hand, top_k=top_k, name=free_name(scene, "grasps"),
                          collision=collision)
    else:
        raise ValidationError(f"kind {kind!r} is drawn by mantra.eval.trial_scene, not here")
    return kind


def free_name(scene: Scene, base: str) -> str:
    """``base``, or ``base_2``, ``base_3`` ... if the scene has that layer already (several
    files of one kind side by side)."""
    name, k = base, 1
    while name in scene.layers:
        k += 1
        name = f"{base}_{k}"
    return name


def _free_prefix(scene: Scene) -> str:
    k = 1
    while f"{'' if k == 1 else f'm{k}_'}contact_likelihood" in scene.layers or \
            f"{'' if k == 1 else f'm{k}_'}grasp_model" in scene.layers:
        k += 1
    return "" if k == 1 else f"m{k}_"


def _model_demonstration(gm: Any, hand: Any) -> Any:
    """The demonstration a grasp model was learnt from, if its file is still there."""
    from mantra.grasp import load_demonstration

    src = str(gm.meta.get("demonstration", ""))
    if not src or not Path(src).is_file():
        return None
    return load_demonstration(src, hand=hand, validate=False)


def load_mesh(path: str | Path, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Vertices ``(V, 3)`` and faces ``(F, 3)`` of a mesh file or of a one-link URDF's
    visual geometry (all links merged, link frames at the origin), scaled by ``scale``."""
    from mantra.kinematics.urdf_geometry import link_meshes, mesh_object_urdf, read_urdf_geometry

    p = Path(path)
    urdf = p if p.suffix.lower() == ".urdf" else mesh_object_urdf(p)
    meshes = list(link_meshes(read_urdf_geometry(urdf, scale)).values())
    if not meshes:
        raise ValidationError(f"{str(p)!r} has no visual or collision geometry to show")
    Vs, Fs, off = [], [], 0
    for V, F in meshes:
        Vs.append(V)
        Fs.append(F + off)
        off += len(V)
    return np.concatenate(Vs), np.concatenate(Fs)
