"""Turn a folder of meshes into an object set: :func:`import_folder`.

For each object of the folder (:func:`mantra.object_import.folder.scan_folder`): its units
(detected or given), its collision geometry (given, or made: see
:mod:`mantra.object_import.geometry`), its mass (volume times density), its stable rest
poses (settled in a backend: :mod:`mantra.object_import.rest_poses`), its licence and
where it came from. The output is a manifest YAML (version 1, the built-in set's schema
plus ``rest_poses``, ``licence`` and ``provenance``) and, beside it, a folder
``<manifest stem>_objects/`` with one folder per object: its visual mesh and convex
collision parts as OBJ files in metres, and a one-link URDF joining them (the manifest's
``path``). The input folder is only read.

Everything is written into a hidden temporary folder beside the output first and moved
into place at the end, so a failure leaves nothing half-written and an existing set is
replaced only when the new one is complete (``force=True``).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field

from mantra.errors import MantraError, ValidationError
from mantra.geometry.se3 import compose, inverse, to_matrix, transform_points
from mantra.object_import import geometry as geo
from mantra.object_import.descriptions import read_mjcf, read_urdf
from mantra.object_import.folder import ObjectSource, scan_folder
from mantra.object_import.rest_poses import RestPoseSearch, find_rest_poses, stays
from mantra.objects import MANIFEST_VERSION, clear_manifest_cache

#: the file marking a folder as written by :func:`import_folder` (only such a folder is
#: ever replaced)
MARKER = ".mantra-object-set"


class ImportOptions(BaseModel):
    """How :func:`import_folder` turns meshes into objects.

    Parameters
    ----------
    units : {"auto", "m", "cm", "mm"}, default "auto"
        Unit of the mesh coordinates; ``auto`` detects it per object
        (:func:`mantra.object_import.geometry.detect_units`). A sidecar's ``units`` wins.
    density : float, default 500
        kg/m^3 of the solid the mesh encloses. Real objects are often hollow or light
        (a box, a bottle, a wooden toy: 100-700 kg/m^3 averaged over their volume), few are
        as dense as water; 500 gives a 6 cm cube 108 g, in the range the built-in set uses
        (30-400 g) and a parallel gripper holds. A sidecar's ``mass`` or ``density`` wins.
    friction : float, default 0.8
        Coulomb friction coefficient (the built-in set's).
    collision : {"auto", "hull", "coacd", "vhacd"}, default "auto"
        ``auto``: the given collision geometry, else the mesh's own convex bodies, else
        its convex hull if it is convex within ``concavity``, else a CoACD decomposition
        (V-HACD if coacd is not installed). ``hull``: always the hull (unless given);
        ``coacd``/``vhacd``: always that decomposition (unless given).
    replace_collision : bool, default False
        Make the collision geometry from the visual mesh (as ``collision`` says) even where
        a collision mesh or a URDF/MJCF collision is given: for given geometry that fills a
        cavity the visual mesh shows open, which the import warns of.
    concavity : float, default 0.05
        How deep a concavity (fraction of the bounding-box diagonal) a convex part may
        bridge: the convexity test of ``auto`` and CoACD's threshold.
    max_parts : int, default 16
        Most convex parts of a decomposition.
    licence : str, optional
        Licence of every object (overrides what the folder says).
    backend : str, default "pybullet"
        Simulation backend the rest poses are settled in.
    max_drops : int, default 24
        Drops per object (from the faces it most likely rests on).
    settle_s : float, default 1.5
        Simulated seconds per drop.
    skip_bad : bool, default False
        Leave out objects whose files cannot be used (each reported) instead of stopping.
    seed : int, default 0
        Seed of the surface samples and the decomposition (the import is deterministic).
    """

    model_config = ConfigDict(extra="forbid")

    units: Literal["auto", "m", "cm", "mm"] = "auto"
    density: float = Field(500.0, gt=0)
    friction: float = Field(0.8, ge=0)
    collision: Literal["auto", "hull", "coacd", "vhacd"] = "auto"
    replace_collision: bool = False
    concavity: float = Field(0.05, gt=0, le=1)
    max_parts: int = Field(16, ge=1, le=256)
    licence: str | None = None
    backend: str = "pybullet"
    max_drops: int = Field(24, ge=1, le=1000)
    settle_s: float = Field(1.5, ge=0.6, le=60)
    skip_bad: bool = False
    seed: int = Field(0, ge=0)


@dataclass
class ImportedObject:
    """One object of an import: its manifest entry and what was found on the way."""

    id: str
    source: ObjectSource
    entry: dict[str, Any]
    units: geo.UnitChoice
    collision: str
    n_parts: int
    volume: float
    volume_from: str
    mass: float
    gap_mm: tuple[float, float]
    rest: RestPoseSearch
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


@dataclass
class ImportResult:
    """What :func:`import_folder` wrote and left out."""

    manifest: Path
    objects_folder: Path
    objects: list[ImportedObject]
    skipped: list[tuple[str, str]]  # (object id, why)
    notes: list[str]


class ObjectRolls(MantraError):
    """No drop of an object came to rest (it keeps rolling): it has no rest pose."""


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _obj_text(mesh: Any) -> str:
    from trimesh.exchange.obj import export_obj

    return export_obj(mesh, include_normals=False, include_color=False, include_texture=False,
                      header="written by mantra objects import (metres)")


def _write_obj(folder: Path, stem: str, mesh: Any) -> str:
    """Write ``mesh`` as ``<stem>_<hash>.obj`` (a new name for new content: no engine or
    mesh cache ever serves an old file); return the file name."""
    text = _obj_text(mesh)
    name = f"{stem}_{hashlib.sha256(text.encode()).hexdigest()[:10]}.obj"
    (folder / name).write_text(text)
    return name


def _urdf(oid: str, visual: str, parts: list[str], com: np.ndarray, mass: float,
          inertia: np.ndarray, source: str) -> str:
    f = " ".join(f"{x:.9g}" for x in com)
    cols = "".join(f'    <collision><geometry><mesh filename="{p}" scale="1 1 1"/></geometry>'
                   "</collision>\n" for p in parts)
    return (
        '<?xml version="1.0"?>\n'
        f"<!-- written by 'mantra objects import' from {source.replace('--', '-')}: metres, "
        "the source mesh's frame; one convex collision part per element -->\n"
        f'<robot name="{oid}">\n  <link name="{oid}">\n'
        f'    <inertial><origin xyz="{f}" rpy="0 0 0"/><mass value="{mass:.6g}"/>'
        f'<inertia ixx="{inertia[0]:.6g}" ixy="0" ixz="0" iyy="{inertia[1]:.6g}" iyz="0" '
        f'izz="{inertia[2]:.6g}"/></inertial>\n'
        f'    <visual><geometry><mesh filename="{visual}" scale="1 1 1"/></geometry></visual>\n'
        f"{cols}  </link>\n</robot>\n"
    )


#: the fraction of an object's visual surface inside its given collision geometry above
#: which the import warns (:func:`mantra.object_import.geometry.filled_fraction`); pybullet_data's
#: mug_col.obj fills 36% of its mug (the inside of the cup), the duck's V-HACD hulls 0.1%
FILLED_WARN = 0.1


def _read_geometry(src: ObjectSource) -> tuple[Any, list[Any] | None, str, bool]:
    """``(visual mesh, given collision parts or None, where they came from, whether the
    visual mesh is one of its own)`` in file units (without one, the collision parts stand
    for it)."""
    given: list[Any] | None = None
    how = ""
    visual = None
    if src.description is not None:
        reader = read_urdf if src.description_kind == "urdf" else read_mjcf
        vis, col = reader(src.description)
        if vis:
            visual = geo.merge(vis)
        if col:
            given, how = col, src.description_kind
    if visual is None and src.visual is not None:
        visual = geo.load_mesh(src.visual)
    if given is None and src.collision:
        given = [p for f in src.collision for p in geo.load_mesh(f, parts=True)]
        how = "provided"
    if visual is None:
        if given is None:
            raise ValidationError(f"{src.main_file}: no visual or collision geometry")
        return geo.merge(given), given, how, False
    return visual, given, how, True


def _choose_units(src: ObjectSource, visual: Any, opts: ImportOptions) -> geo.UnitChoice:
    longest = float(np.max(visual.extents))
    if "units" in src.sidecar:
        u = src.sidecar["units"]
        return geo.UnitChoice(u, geo.UNITS[u], "sidecar", f"{u} from {src.sidecar_path.name}")
    if opts.units != "auto":
        u = opts.units
        return geo.UnitChoice(u, geo.UNITS[u], "option", f"{u} (--units)")
    return geo.detect_units(longest)


def _collision(visual: Any, given: list[Any] | None, how: str, opts: ImportOptions,
               tol: float, warnings: list[str],
               progress: Callable[[str], None] | None = None) -> geo.Collision:
    if given is not None:
        notes = []
        for k, p in enumerate(given):
            if len(p.vertices) >= 4 and geo.concavity(p, n=800) > tol:
                notes.append(f"collision part {k} is not convex; the engines collide its "
                             "convex hull")
        return geo.Collision([geo.convex_hull(p) for p in given], how, notes)
    method = opts.collision
    if method == "hull":
        return geo.Collision([geo.convex_hull(visual)], "hull")
    if method == "auto":
        bodies = geo.convex_bodies(visual, tol)
        if bodies is not None:
            return geo.Collision(bodies, "bodies", [f"the mesh is {len(bodies)} closed convex "
                                                    "bodies: used as the collision parts"])
        depth = geo.concavity(visual)
        if depth <= tol:
            return geo.Collision([geo.convex_hull(visual)], "hull",
                                 [f"convex (no concavity deeper than {max(1000 * depth, 0.0) + 0.0:.1f} mm)"])
        try:
            import coacd  # noqa: F401
            method = "coacd"
        except ImportError:
            method = "vhacd"
            warnings.append("coacd is not installed: decomposed with V-HACD (install "
                            "mantra[sim] for CoACD)")
    mesh = visual
    if method == "coacd" and len(visual.faces) > 30_000:
        warnings.append(f"{len(visual.faces)} triangles: CoACD may take minutes (about 1 min "
                        "per 60 000 here); --collision vhacd is faster, or decimate the mesh")
    if not visual.is_watertight:
        warnings.append(f"open mesh decomposed with {method}: check the collision parts")
    if progress is not None:
        progress(f"decomposing {len(visual.faces)} triangles with {method} ...")
    return geo.Collision(geo.decompose(mesh, method, opts.concavity, opts.max_parts,
                                       opts.seed), method)


def _canonical_yaw(pose: np.ndarray, V: np.ndarray) -> np.ndarray:
    """``pose`` turned about the vertical so the footprint's smallest enclosing rectangle
    has its long side along x, and shifted so it is centred over the origin."""
    from scipy.spatial import ConvexHull as Hull2
    from scipy.spatial.transform import Rotation

    xy = transform_points(pose, V)[:, :2]
    ring = xy[Hull2(xy).vertices]
    best = (np.inf, 0.0)
    for a, b in zip(ring, np.roll(ring, -1, axis=0), strict=True):  # rotating calipers
        t = -np.arctan2(b[1] - a[1], b[0] - a[0])
        c, s = np.cos(t), np.sin(t)
        r = ring @ np.array([[c, s], [-s, c]])
        ext = r.max(0) - r.min(0)
        area = ext[0] * ext[1]
        if area < best[0] - 1e-12:
            best = (area, t if ext[0] >= ext[1] else t + np.pi / 2)
    Rz = Rotation.from_euler("z", best[1])
    out = pose.copy()
    out[3:] = (Rz * Rotation.from_quat(pose[3:])).as_quat()
    out[:3] = Rz.apply(pose[:3])
    W = transform_points(out, V)
    out[:2] -= (W[:, :2].min(0) + W[:, :2].max(0)) / 2
    return out


def _upright_frame(pose: np.ndarray, V: np.ndarray) -> np.ndarray:
    """The pose ``(7,)``, in the source frame, of a frame whose axes are the world's when
    the object lies in ``pose`` and whose origin is the centre of its bounding box then."""
    W = transform_points(pose, V)
    centre = (W.min(0) + W.max(0)) / 2
    world_in_source = inverse(pose)
    return compose(world_in_source, np.r_[centre, 0.0, 0.0, 0.0, 1.0])


def _moved(mesh: Any, T: np.ndarray) -> Any:
    m = mesh.copy()
    m.apply_transform(T)
    return m


def _write_object(folder: Path, oid: str, visual: Any, parts: list[Any], com: np.ndarray,
                  mass: float, source: str) -> Path:
    """Write the visual mesh, the collision parts and the URDF joining them into
    ``folder``; return the URDF's path."""
    vis_name = _write_obj(folder, "visual", visual)
    part_names = [_write_obj(folder, f"collision_{k:02d}", p) for k, p in enumerate(parts)]
    urdf = folder / f"{oid}.urdf"
    urdf.write_text(_urdf(oid, vis_name, part_names, com, mass,
                          geo.inertia_diagonal(parts, mass), source))
    return urdf


def _r(x: Any, d: int = 6) -> Any:
    return [round(float(v), d) + 0.0 for v in x]  # + 0.0: no "-0.0" in the manifest


def build_object(src: ObjectSource, opts: ImportOptions, out_folder: Path, rel: str,
                 root: Path, progress: Callable[[str], None] | None = None
                 ) -> ImportedObject:
    """Make one object: read, scale, collide, weigh, write its files into
    ``out_folder/<id>/`` and settle its rest poses (see the module docstring). ``rel`` is
    the manifest-relative name of ``out_folder``, ``root`` the input folder; ``progress``
    hears of the slow steps as they start."""
    warnings: list[str] = []
    visual, given, how, own_visual = _read_geometry(src)
    units = _choose_units(src, visual, opts)
    s = units.scale
    if given is not None:
        ratio = float(np.max(geo.merge(given).extents) / max(np.max(visual.extents), 1e-12))
        if not 1 / 3 < ratio < 3:
            raise ValidationError(
                f"{src.main_file}: its collision geometry is {ratio:.3g} times the size of its "
                "visual mesh (other units?); export both in the same units and frame")
    visual = visual.copy()
    visual.apply_scale(s)
    given = [g.copy() for g in given] if given is not None else None
    for g in given or []:
        g.apply_scale(s)
    longest = float(np.max(visual.extents))
    if not geo.GRASPABLE[0] <= longest <= geo.GRASPABLE[1] and units.how != "auto":
        warnings.append(f"{100 * longest:.1f} cm long in {units.unit}: outside 1-40 cm, "
                        "check --units")
    diag = float(np.linalg.norm(visual.extents))
    tol = max(opts.concavity * diag, 0.001)
    replaced = ""
    if given is not None and opts.replace_collision and own_visual:
        replaced = (f"the given collision geometry ({how}) replaced by one made from the "
                    "visual mesh (--replace-collision)")
        given, how = None, ""
    elif given is not None and own_visual:
        depth = max(0.003, 0.03 * longest)
        filled = geo.filled_fraction(visual, [geo.convex_hull(g) for g in given], depth,
                                     seed=opts.seed)
        if filled > FILLED_WARN:
            warnings.append(
                f"{100 * filled:.0f}% of the visual surface lies more than "
                f"{1000 * depth:.0f} mm inside the given collision geometry: it fills a "
                "cavity the visual mesh shows open (the inside of a cup?), so a simulated "
                "camera sees surface the physics has not; --replace-collision makes the "
                "collision geometry from the visual mesh instead")
    col = _collision(visual, given, how, opts, tol, warnings, progress)
    parts = col.parts
    notes = list(col.notes) + ([replaced] if replaced else [])
    # volume and centre of mass: of the closed mesh when there is one, else of the parts
    if visual.is_watertight and visual.body_count == 1 and abs(visual.volume) > 1e-12:
        mesh = visual.copy()
        if mesh.volume < 0:
            mesh.invert()
        volume, com, volume_from = float(mesh.volume), np.asarray(mesh.center_mass), \
            "watertight mesh"
    else:
        volume, com = geo.union_volume(parts, seed=opts.seed)
        volume_from = f"collision parts ({len(parts)})"
        hull_v = float(geo.merge(parts).convex_hull.volume)
        if not visual.is_watertight:
            warnings.append(f"open mesh (not watertight): volume {1e6 * volume:.1f} cm^3 from "
                            f"its {col.method} collision ({len(parts)} parts; convex hull "
                            f"{1e6 * hull_v:.1f} cm^3); check the mass, or give it in a "
                            "sidecar")
        else:
            notes.append(f"{visual.body_count} bodies: volume of the union of the collision parts")
    density = float(src.sidecar.get("density", opts.density))
    if "mass" in src.sidecar:
        mass, mass_from = float(src.sidecar["mass"]), f"sidecar {src.sidecar_path.name}"
    else:
        mass, mass_from = density * volume, f"volume x {density:g} kg/m^3"
    if not 0.005 <= mass <= 2.0:
        warnings.append(f"mass {mass:.3g} kg is outside 5 g - 2 kg: check --density and --units")
    friction = float(src.sidecar.get("friction", opts.friction))
    gap = geo.surface_gap(visual, parts, seed=opts.seed)
    if given is not None and gap[1] > max(0.005, 0.1 * longest):
        warnings.append(f"the visual mesh is up to {1000 * gap[1]:.1f} mm from the collision "
                        "geometry: are they in the same frame?")
    obj_dir = out_folder / src.id
    scratch = obj_dir / ".settling"  # the source frame, for the drops
    scratch.mkdir(parents=True)
    urdf = _write_object(scratch, src.id, visual, parts, com, mass,
                         str(src.main_file.relative_to(root)))
    rest = find_rest_poses(str(urdf), parts, com, mass, friction, surface=visual,
                           backend=opts.backend, max_drops=opts.max_drops,
                           settle_s=opts.settle_s, seed=opts.seed)
    notes += rest.notes
    if not rest.rest_poses:
        raise ObjectRolls(f"no drop of {src.id!r} came to rest in {opts.backend} within "
                          f"{opts.settle_s:g} s ({rest.n_drops} drops): it keeps rolling")
    V = np.concatenate([np.asarray(p.vertices) for p in parts])
    poses = [_canonical_yaw(r.pose, V) for r in rest.rest_poses]
    # the object frame becomes the most frequent rest pose's, upright with its origin at
    # the centre of its bounding box (as the built-in primitives): that pose is a pure
    # height, and the extents are the object's size as it lies (what pushing reads). Every
    # pose is checked again in that frame (the engines take the inertia along its axes);
    # if the first one moves, the next one that stays gives the frame
    shutil.rmtree(scratch)
    src_geometry = (visual, parts, com)
    order = list(range(len(poses)))
    moved = 0
    while True:
        frame = _upright_frame(poses[order[0]], V)  # the new frame in the source frame
        to_new = to_matrix(inverse(frame))
        visual, parts = (_moved(src_geometry[0], to_new),
                         [_moved(p, to_new) for p in src_geometry[1]])
        com = transform_points(inverse(frame), src_geometry[2][None])[0]
        for f in obj_dir.iterdir():
            f.unlink()
        urdf = _write_object(obj_dir, src.id, visual, parts, com, mass,
                             str(src.main_file.relative_to(root)))
        framed = [compose(poses[k], frame) for k in order]
        kept = stays(str(urdf), mass, friction, framed, backend=opts.backend)
        moved += len(kept) - sum(kept)
        first_ok = kept[0]
        order = [k for k, ok in zip(order, kept, strict=True) if ok]
        if not order:
            raise ObjectRolls(f"no rest pose of {src.id!r} stays put in {opts.backend}")
        if first_ok:
            framed = [p for p, ok in zip(framed, kept, strict=True) if ok]
            break
    if moved:
        notes.append(f"{moved} rest pose(s) moved when checked in the object's own frame; "
                     "left out")
        gone = sum(r.frequency for k, r in enumerate(rest.rest_poses) if k not in order)
        rest.rolling += gone
    rest.rest_poses = [rest.rest_poses[k] for k in order]
    if rest.rolling > 0.01:
        warnings.append(f"{100 * rest.rolling:.0f}% of the drops kept rolling (or did not "
                        "stay when settled again)")
    found = list(zip(framed, rest.rest_poses, strict=True))
    V = np.concatenate([np.asarray(p.vertices) for p in parts])
    W = transform_points(found[0][0], V)
    licence = opts.licence or src.sidecar.get("licence") or src.licence
    if not licence:
        warnings.append("no licence found (LICENSE, README or sidecar): check the terms "
                        "before sharing the set, or pass --licence")
    prov: dict[str, Any] = {
        "file": str(src.main_file.relative_to(root)),
        "sha256": _sha256(src.main_file),
        "folder": str(root),
    }
    others = [p for p in src.files() if p != src.main_file]
    if others:
        prov["other_files"] = {str(p.relative_to(root)): _sha256(p) for p in others}
    prov.update({
        "units": units.unit, "units_from": f"{units.how}: {units.reason}",
        "collision": f"{col.method}, {len(parts)} part{'s' * (len(parts) != 1)}",
        "volume_m3": float(f"{volume:.6g}"), "volume_from": volume_from,
        "mass_from": mass_from, "watertight": bool(visual.is_watertight),
        "visual_collision_gap_mm": [round(1000 * gap[0], 2), round(1000 * gap[1], 2)],
        "rest_pose_drops": rest.n_drops, "rolling": round(rest.rolling, 4),
        "frame": _r(frame),
    })
    if opts.licence:
        prov["licence_from"] = "--licence"
    elif src.sidecar.get("licence"):
        prov["licence_from"] = str(src.sidecar_path.relative_to(root)) if src.sidecar_path \
            else "sidecar"
    elif src.licence_file is not None:
        prov["licence_from"] = str(src.licence_file.relative_to(root))
    if src.readme is not None:
        prov["readme"] = str(src.readme.relative_to(root))
        if src.readme_title:
            prov["readme_title"] = src.readme_title
    for k in ("author", "source", "url", "notes", "description"):
        if k in src.sidecar:
            prov[k] = src.sidecar[k]
    entry: dict[str, Any] = {
        "id": src.id, "path": f"objects:{rel}/{src.id}/{urdf.name}", "source": "import",
        "shape": src.sidecar.get("shape", "convex" if len(parts) == 1 else "nonconvex"),
        "scale": 1.0, "mass": round(mass, 6), "friction": friction, "pose": _r(found[0][0]),
        "extents": _r(W.max(0) - W.min(0), 4),
        "rest_poses": [{"pose": _r(p), "frequency": round(r.frequency, 4)} for p, r in found],
        "licence": licence, "provenance": prov,
    }
    return ImportedObject(src.id, src, entry, units, col.method, len(parts), volume,
                          volume_from, mass, (1000 * gap[0], 1000 * gap[1]), rest, warnings,
                          notes)


def objects_folder_of(manifest: str | Path) -> Path:
    """The folder of an imported set's meshes and URDFs: ``<stem>_objects`` beside the
    manifest."""
    m = Path(manifest)
    return m.with_name(f"{m.stem}_objects")


def check_output(folder: Path, manifest: Path, force: bool) -> None:
    """Refuse an output that would change the input folder or replace what exists
    (without ``force``, or a folder not written by an import)."""
    root = folder.expanduser().resolve()
    out = manifest.expanduser().resolve()
    objs = objects_folder_of(out)
    for p in (out, objs):
        if p == root or root in p.parents:
            raise ValidationError(f"the output {str(p)!r} is inside the input folder "
                                  f"{str(folder)!r}, which is only read; write the set "
                                  "elsewhere (-o OTHER/set.yaml)")
    if out.is_dir():
        raise ValidationError(f"the output {str(manifest)!r} is a folder; give the manifest "
                              "file to write (-o set.yaml)")
    existing = [p for p in (out, objs) if p.exists()]
    if existing and not force:
        raise ValidationError(f"{', '.join(repr(str(p)) for p in existing)} already "
                              f"exist{'s' * (len(existing) == 1)}; pass --force to replace the "
                              "set, or choose another -o")
    if objs.exists() and not (objs / MARKER).is_file():
        raise ValidationError(f"{str(objs)!r} exists and was not written by 'mantra objects "
                              "import'; it is never replaced: move it, or choose another -o")


Event = Callable[[str, int, int, Any], None]


def import_folder(folder: str | Path, manifest: str | Path,
                  options: ImportOptions | None = None, *, force: bool = False,
                  on_event: Event | None = None, header: dict[str, Any] | None = None
                  ) -> ImportResult:
    """Import every object of ``folder`` into the object set ``manifest`` (YAML).

    Parameters
    ----------
    folder : path
        Meshes, and optionally collision meshes, URDF/MJCF descriptions, sidecars and
        licence files (:mod:`mantra.object_import.folder`). Only read.
    manifest : path
        Manifest to write; the objects' files go to ``<stem>_objects/`` beside it.
    options : ImportOptions, optional
    force : bool, default False
        Replace an existing manifest and objects folder (an objects folder only if an
        import wrote it), once the new set is complete.
    on_event : callable, optional
        ``on_event(kind, i, n, payload)`` per object: ``"start"`` (an
        :class:`~mantra.object_import.folder.ObjectSource`), ``"note"`` (a slow step
        starting, text), ``"done"`` (:class:`ImportedObject`), ``"skipped"``
        (``(source, reason)``).
    header : dict, optional
        Written as the manifest's ``imported:`` record besides the folder and options
        (e.g. the code version).

    Raises
    ------
    ValidationError
        Bad input: missing folder, no meshes, an unreadable file (unless ``skip_bad``),
        an output that exists (without ``force``) or lies inside the input folder, no
        object left. Nothing is written then.
    """
    opts = options or ImportOptions()
    folder_p = Path(folder).expanduser()
    out = Path(manifest).expanduser()
    if out.suffix.lower() not in (".yaml", ".yml"):
        raise ValidationError(f"the output {str(manifest)!r} must be a .yaml manifest")
    check_output(folder_p, out, force)
    sources, notes = scan_folder(folder_p)
    root = folder_p.resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    objs_final = objects_folder_of(out)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.stem}.import-", dir=out.parent))
    try:
        staged_objs = stage / objs_final.name
        staged_objs.mkdir()
        (staged_objs / MARKER).write_text(f"written by mantra objects import with {out.name}\n")
        done: list[ImportedObject] = []
        skipped: list[tuple[str, str]] = []
        for i, src in enumerate(sources):
            if on_event:
                on_event("start", i, len(sources), src)
            try:
                say = (lambda text, i=i: on_event("note", i, len(sources), text)) \
                    if on_event else None
                obj = build_object(src, opts, staged_objs, objs_final.name, root, say)
            except ObjectRolls as exc:
                shutil.rmtree(staged_objs / src.id, ignore_errors=True)
                skipped.append((src.id, str(exc)))
                if on_event:
                    on_event("skipped", i, len(sources), (src, str(exc)))
                continue
            except MantraError as exc:
                msg = " ".join(str(exc).split())
                if not opts.skip_bad:
                    raise ValidationError(
                        f"object {src.id!r} ({src.main_file}): {msg}; nothing was written "
                        "(fix or remove the file, or pass --skip-bad to leave it out)") from None
                shutil.rmtree(staged_objs / src.id, ignore_errors=True)
                skipped.append((src.id, msg))
                if on_event:
                    on_event("skipped", i, len(sources), (src, msg))
                continue
            done.append(obj)
            if on_event:
                on_event("done", i, len(sources), obj)
        if not done:
            raise ValidationError(f"no object of {str(folder)!r} could be imported ("
                                  + "; ".join(f"{k}: {v}" for k, v in skipped) + ")")
        imported = {"folder": str(root), "options": opts.model_dump(), **(header or {})}
        text = (f"# mantra object set, written by 'mantra objects import' from {root}\n"
                "# pose = most frequent settled rest pose on the table (top at z = 0); "
                "rest_poses = all found,\n# with the share of drops that ended in each; "
                "paths 'objects:' are relative to this file.\n")
        text += yaml.safe_dump({"version": MANIFEST_VERSION, "imported": imported,
                                "objects": [o.entry for o in done]}, sort_keys=False,
                               default_flow_style=None, width=100, allow_unicode=True)
        (stage / out.name).write_text(text, encoding="utf-8")
        _move_into_place(stage, out, objs_final)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    clear_manifest_cache()
    return ImportResult(out, objs_final, done, skipped, notes)


def _move_into_place(stage: Path, out: Path, objs: Path) -> None:
    """Move the staged manifest and objects folder to ``out`` and ``objs``; what was there
    is moved aside first (and deleted with the stage) and put back if a move fails."""
    old = stage / ".replaced"
    old.mkdir()
    moved: list[tuple[Path, Path]] = []
    placed: list[Path] = []
    try:
        for final in (objs, out):
            if final.exists():
                os.replace(final, old / final.name)
                moved.append((old / final.name, final))
        for final in (objs, out):
            os.replace(stage / final.name, final)
            placed.append(final)
    except OSError as exc:
        for p in placed:
            shutil.rmtree(p, ignore_errors=True) if p.is_dir() else p.unlink(missing_ok=True)
        for src, final in moved:
            os.replace(src, final)
        raise ValidationError(f"could not move the new set into place ({exc}); nothing "
                              "was replaced") from None
