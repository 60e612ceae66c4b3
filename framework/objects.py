"""The test-object set of the simulated experiments (thesis section 5.6.1, Fig. 5.10).

A versioned manifest, ``mantra/plugins/backends/objects/manifest.yaml``, lists at least
60 varied objects (box-like, cylindrical, spherical, convex and non-convex, of several
sizes), each small enough for a parallel gripper with a ~10 cm aperture. Paths are
written with a source prefix so the manifest is portable:

- ``pybullet_data:<relative path>``: a file shipped in the ``pybullet_data`` package;
- ``objects:<relative path>``: a file in the objects folder (generated primitives).

Every object has one rest pose on the table (top at ``z = 0``); the thesis places each
object at the same pose for every trial. :func:`generate_manifest` rebuilds the
manifest: it writes the primitive URDFs, scales each object into the gripper's range,
drops it just above the table, lets it settle for 1 s in PyBullet and records the
settled pose (objects that keep moving are left out).
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any

from mantra.errors import ConfigError, ValidationError
from mantra.interfaces.backend import ObjectSpec

MANIFEST_VERSION = 1


def objects_dir() -> Path:
    """Folder of the built-in object set (holds ``manifest.yaml`` and ``primitives/``)."""
    import mantra.plugins.backends as backends

    return Path(backends.__file__).resolve().parent / "objects"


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
    import yaml
    from pydantic import ValidationError as PydanticValidationError

    from mantra.component import format_pydantic_errors

    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"object manifest {path!r} does not exist")
    data = yaml.safe_load(p.read_text())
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


# -- generating the manifest ----------------------------------------------------------

#: generated primitives: (id, shape, dimensions in m) -- boxes (x, y, z), cylinders
#: (radius, length), spheres (radius)
PRIMITIVES: list[tuple[str, str, tuple[float, ...]]] = [
    ("box_030_030_030", "box", (0.03, 0.03, 0.03)),
    ("box_040_040_040", "box", (0.04, 0.04, 0.04)),
    ("box_050_050_050", "box", (0.05, 0.05, 0.05)),
    ("box_060_060_060", "box", (0.06, 0.06, 0.06)),
    ("box_070_070_070", "box", (0.07, 0.07, 0.07)),
    ("box_030_050_080", "box", (0.03, 0.05, 0.08)),
    ("box_040_060_100", "box", (0.04, 0.06, 0.10)),
    ("box_025_060_120", "box", (0.025, 0.06, 0.12)),
    ("box_070_040_030", "box", (0.07, 0.04, 0.03)),
    ("box_080_050_025", "box", (0.08, 0.05, 0.025)),
    ("box_020_080_060", "box", (0.02, 0.08, 0.06)),
    ("box_050_100_040", "box", (0.05, 0.10, 0.04)),
    ("cylinder_015_080", "cylinder", (0.015, 0.08)),
    ("cylinder_020_060", "cylinder", (0.02, 0.06)),
    ("cylinder_025_100", "cylinder", (0.025, 0.10)),
    ("cylinder_030_040", "cylinder", (0.03, 0.04)),
    ("cylinder_035_070", "cylinder", (0.035, 0.07)),
    ("cylinder_040_030", "cylinder", (0.04, 0.03)),
    ("cylinder_020_120", "cylinder", (0.02, 0.12)),
    ("cylinder_030_090", "cylinder", (0.03, 0.09)),
    ("sphere_015", "sphere", (0.015,)),
    ("sphere_020", "sphere", (0.02,)),
    ("sphere_025", "sphere", (0.025,)),
    ("sphere_030", "sphere", (0.03,)),
    ("sphere_038", "sphere", (0.038,)),
]

#: files from pybullet_data: (id, relative path, shape tag)
PYBULLET_OBJECTS: list[tuple[str, str, str]] = [
    ("mug", "objects/mug.urdf", "nonconvex"),
    ("duck", "duck_vhacd.urdf", "nonconvex"),
    ("teddy", "teddy_vhacd.urdf", "nonconvex"),
    ("lego", "lego/lego.urdf", "box"),
    ("jenga", "jenga/jenga.urdf", "box"),
    ("cube_small", "cube_small.urdf", "box"),
    ("sphere_small", "sphere_small.urdf", "sphere"),
]

#: how many of pybullet_data's random_urdfs to consider (in order 000, 001, ...)
N_RANDOM_CANDIDATES = 40


def _primitive_urdf(name: str, shape: str, dims: tuple[float, ...]) -> str:
    if shape == "box":
        g = f'<box size="{dims[0]} {dims[1]} {dims[2]}"/>'
    elif shape == "cylinder":
        g = f'<cylinder radius="{dims[0]}" length="{dims[1]}"/>'
    else:
        g = f'<sphere radius="{dims[0]}"/>'
    return (
        f'<?xml version="1.0"?>\n<!-- generated by mantra.objects.generate_manifest -->\n'
        f'<robot name="{name}">\n  <link name="{name}">\n'
        '    <inertial><origin xyz="0 0 0"/><mass value="0.1"/>'
        '<inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial>\n'
        f"    <visual><geometry>{g}</geometry></visual>\n"
        f"    <collision><geometry>{g}</geometry></collision>\n  </link>\n</robot>\n"
    )


def _fit_scale(extents: Any, lo: float = 0.02, hi: float = 0.08, longest: float = 0.14) -> float:
    """Scale bringing the narrowest horizontal extent into [lo, hi] and the longest side
    under ``longest`` (what a ~10 cm parallel gripper can grasp)."""
    import numpy as np

    e = np.asarray(extents, dtype=float)
    narrow = float(min(e[0], e[1]))
    s = 1.0
    if narrow * s > hi:
        s = hi / narrow
    if narrow * s < lo:
        s = lo / narrow
    if float(e.max()) * s > longest:
        s = longest / float(e.max())
    return float(s)


def _settle(spec: ObjectSpec, seconds: float) -> tuple[list[float], float]:
    """Drop ``spec`` in PyBullet, settle, return the settled pose and the drift over the
    last half second."""
    import numpy as np

    from mantra.plugins.backends.pybullet_backend import PybulletBackend

    b = PybulletBackend()
    oid = b.load_object(spec)
    n = int(seconds / b.timestep)
    b.step(n // 2)
    p_mid = b.get_object_pose(oid)
    b.step(n - n // 2)
    p = b.get_object_pose(oid)
    b.close()
    drift = float(np.linalg.norm(p[:3] - p_mid[:3]))
    return [round(float(x), 6) for x in p], drift


def generate_manifest(out: str | Path | None = None, drift_tol: float = 0.002) -> Path:
    """Write the primitive URDFs and ``manifest.yaml`` (see the module docstring).

    Needs pybullet and trimesh. Returns the manifest path.
    """
    import numpy as np
    import yaml

    from mantra.geometry.se3 import identity
    from mantra.kinematics.urdf_geometry import link_meshes, obj_part_count, read_urdf_geometry

    odir = objects_dir()
    (odir / "primitives").mkdir(parents=True, exist_ok=True)
    candidates: list[tuple[str, str, str, str]] = []  # id, manifest path, shape, source
    for name, shape, dims in PRIMITIVES:
        (odir / "primitives" / f"{name}.urdf").write_text(_primitive_urdf(name, shape, dims))
        candidates.append((name, f"objects:primitives/{name}.urdf", shape, "primitive"))
    for name, rel, shape in PYBULLET_OBJECTS:
        candidates.append((name, f"pybullet_data:{rel}", shape, "pybullet_data"))
    for i in range(N_RANDOM_CANDIDATES):
        rel = f"random_urdfs/{i:03d}/{i:03d}.urdf"
        candidates.append((f"random_{i:03d}", f"pybullet_data:{rel}", "random", "pybullet_data"))
    entries = []
    for oid, mpath, shape, source in candidates:
        path = resolve_path(mpath, odir)
        geom = read_urdf_geometry(path)
        V = np.concatenate([m[0] for m in link_meshes(geom, collision=True).values()])
        ext = V.max(0) - V.min(0)
        scale = 1.0 if source == "primitive" else round(_fit_scale(ext), 4)
        if shape == "random":  # blobs of several convex parts are non-convex
            parts = sum(obj_part_count(sh.filename) for lk in geom.links.values()
                        for sh in lk.collisions if sh.kind == "mesh")
            shape = "nonconvex" if parts > 1 else "convex"
        V = V * scale
        import trimesh

        volume = float(trimesh.convex.convex_hull(V).volume)
        mass = round(float(np.clip(400.0 * volume, 0.03, 0.4)), 4)
        pose = identity()
        centre = 0.5 * (V.max(0) + V.min(0))
        pose[:2] = -centre[:2]  # the object's bounding box centred over the origin
        pose[2] = -V[:, 2].min() + 0.001
        spec = ObjectSpec(id=oid, path=str(path), scale=scale, mass=mass, friction=0.8,
                          pose=pose.tolist(), shape=shape, source=source)
        rest, _ = _settle(spec, 1.0)
        spec = spec.model_copy(update={"pose": rest})
        _, drift = _settle(spec, 1.0)
        if drift > drift_tol:
            continue
        entries.append({"id": oid, "path": mpath, "source": source, "shape": shape,
                        "scale": scale, "mass": mass, "friction": 0.8, "pose": rest,
                        "extents": [round(float(x), 4) for x in ext * scale]})
    out_path = Path(out) if out is not None else odir / "manifest.yaml"
    header = (
        "# mantra test-object set (thesis 5.6.1): generated by "
        "mantra.objects.generate_manifest();\n# pose = settled rest pose on the table "
        "(top at z = 0); extents = bounding box (m) at scale.\n"
    )
    out_path.write_text(header + yaml.safe_dump(
        {"version": MANIFEST_VERSION, "objects": entries}, sort_keys=False,
        default_flow_style=None, width=100))
    _load_manifest_cached.cache_clear()
    return out_path
