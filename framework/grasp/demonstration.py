"""Grasp demonstrations: file format, loading and validation (thesis section 5.5).

A demonstration is an object point cloud plus at least 3 waypoints of the hand (wrist pose
and joint configuration) ending at the grasp. The first waypoint is the pre-grasp
``h^t``, the last the grasp ``h^f`` (section 5.2.3). On disk it is a YAML or JSON file::

    schema_version: 1
    hand: wsg50
    object_cloud: box_cloud.npz        # relative to the demonstration file
    waypoints:                         # >= 3, the last one is the grasp
      - wrist_pose: [tx, ty, tz, qx, qy, qz, qw]
        joints: {finger_joint: 0.05}   # by joint name, or a list in hand.joint_names order
      - ...

The cloud file is anything :func:`mantra.geometry.pointcloud.load_point_cloud` reads
(``.npz`` with ``points`` and optionally ``normals``; ``.ply``/``.pcd`` through open3d).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mantra import registry
from mantra.errors import ModelFileError, ValidationError
from mantra.geometry import se3
from mantra.geometry.hand_surface import world_link_surfaces
from mantra.geometry.pointcloud import load_point_cloud
from mantra.interfaces.hand import resolve_declared_path

SCHEMA_VERSION = 1
#: how a demonstration resolves its cloud path (said when the file is missing)
CLOUD_PATH_HINT = ("; the demonstration's 'object_cloud' path is resolved relative to the "
                   "demonstration file")
#: fewest waypoints a demonstration may have (section 5.5)
MIN_WAYPOINTS = 3
#: directory of the demonstrations shipped with mantra (package data)
DEMO_DIR = Path(__file__).resolve().parent / "demos"


def plugin_demos() -> dict[str, Path]:
    """Demonstrations shipped by installed plugin packages, ``{name: YAML path}``.

    A plugin module registers each from its ``mantra_register`` hook, like its
    components::

        @hookimpl
        def mantra_register(registry):
            registry.add("hand", PandaLikeHand)
            registry.add_demonstration("panda_like_box", PANDA_LIKE_BOX)

    with ``PANDA_LIKE_BOX = Path(__file__).parent / "demos" / "panda_like_box.yaml"``
    (the YAML and its cloud declared as package data).
    """

    return registry.demonstrations()


def bundled_demos() -> list[str]:
    """Names of the demonstrations shipped with mantra (``wsg50_box``, ``kg3_cylinder``,
    ...) and by installed plugins (:func:`plugin_demos`)."""
    return sorted({p.stem for p in DEMO_DIR.glob("*.yaml")} | set(plugin_demos()))


def bundled_demo(name: str) -> Path:
    """Path of a bundled or plugin-shipped demonstration file by name."""
    p = DEMO_DIR / f"{name}.yaml"
    if p.is_file():
        return p
    shipped = plugin_demos()
    if name in shipped:
        if not shipped[name].is_file():
            raise ModelFileError(
                f"plugin demonstration {name!r} points at {shipped[name]}, which does not "
                f"exist; the plugin package must declare its demonstration YAML and cloud as "
                f"package data")
        return shipped[name]
    raise ModelFileError(f"no bundled demonstration {name!r}; available: {bundled_demos()}")


def demonstration_path(ref: str | Path) -> str:
    """A demonstration file: ``ref`` itself if it is one, else a bundled (or
    plugin-shipped) demonstration's path by name."""
    if Path(ref).suffix in (".yaml", ".yml", ".json") and Path(ref).is_file():
        return str(ref)
    names = bundled_demos()
    if str(ref) not in names:
        raise ValidationError(
            f"demonstration {str(ref)!r} is neither a file nor a bundled demonstration; "
            f"bundled: {', '.join(sorted(names))} (record one with 'mantra grasp record')")
    return str(bundled_demo(str(ref)))


@dataclass
class Demonstration:
    """A demonstrated grasp.

    Attributes
    ----------
    hand : str
        Registered name of the hand (``mantra.registry.get("hand", hand)``).
    cloud_path : Path or None
        Object cloud file (absolute, resolved against the demonstration file).
    points : array of shape (N, 3)
        Object cloud in the world frame.
    normals : array of shape (N, 3) or None
        Outward normals, if the cloud file holds them.
    wrist_poses : array of shape (W, 7)
        Wrist (hand base) pose of every waypoint, world frame.
    joints : array of shape (W, n_joints)
        Joint configuration of every waypoint, ordered like ``hand.joint_names``.
    joint_names : list of str
        Names of the columns of ``joints``.
    """

    hand: str
    points: np.ndarray
    wrist_poses: np.ndarray
    joints: np.ndarray
    joint_names: list[str]
    normals: np.ndarray | None = None
    cloud_path: Path | None = None
    source: str = "<memory>"
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def pregrasp_joints(self) -> np.ndarray:
        """``h^t`` (n_joints,): the first waypoint's configuration."""
        return self.joints[0]

    @property
    def grasp_joints(self) -> np.ndarray:
        """``h^f`` (n_joints,): the last waypoint's configuration (at contact)."""
        return self.joints[-1]

    @property
    def grasp_wrist_pose(self) -> np.ndarray:
        """Wrist pose (7,) at the grasp."""
        return self.wrist_poses[-1]

    def save(self, path: str | Path, cloud_name: str | None = None) -> Path:
        """Write the demonstration (YAML or JSON by suffix) and its cloud (``.npz``).

        The cloud goes next to the file as ``cloud_name`` (default ``<stem>_cloud.npz``).
        """
        import yaml

        p = Path(path)
        cloud_name = cloud_name or f"{p.stem}_cloud.npz"
        arrays = {"points": np.asarray(self.points, dtype=float)}
        if self.normals is not None:
            arrays["normals"] = np.asarray(self.normals, dtype=float)
        np.savez(p.parent / cloud_name, **arrays)  # type: ignore[arg-type]
        doc = {
            "schema_version": SCHEMA_VERSION,
            "hand": self.hand,
            "object_cloud": cloud_name,
            "waypoints": [
                {"wrist_pose": [round(float(x), 9) for x in w],
                 "joints": {n: round(float(v), 9) for n, v in zip(self.joint_names, q, strict=True)}}
                for w, q in zip(self.wrist_poses, self.joints, strict=True)
            ],
        }
        doc.update({k: v for k, v in self.meta.items() if k not in doc})
        text = json.dumps(doc, indent=2) if p.suffix == ".json" else yaml.safe_dump(
            doc, sort_keys=False, default_flow_style=None)
        p.write_text(text)
        return p


def _joint_row(raw: Any, joint_names: list[str] | None, where: str) -> tuple[np.ndarray, list[str]]:
    if isinstance(raw, dict):
        names = [str(k) for k in raw]
        if joint_names is not None:
            missing = [n for n in joint_names if n not in raw]
            extra = [n for n in names if n not in joint_names]
            if missing or extra:
                raise ValidationError(
                    f"{where}: joints {sorted(names)} do not match the hand's joints "
                    f"{joint_names} (missing {missing}, unknown {extra})")
            names = list(joint_names)
        vals = np.array([float(raw[n]) for n in names])
        return vals, names
    vals = np.asarray(raw, dtype=float).reshape(-1)
    if joint_names is not None and len(vals) != len(joint_names):
        raise ValidationError(
            f"{where}: {len(vals)} joint values given but the hand has {len(joint_names)} "
            f"joints {joint_names}; give one value per joint or a mapping by name")
    names = list(joint_names) if joint_names is not None else [f"joint_{i}" for i in range(len(vals))]
    return vals, names


def parse_demonstration(doc: dict[str, Any], base_dir: str | Path = ".",
                        hand: Any = None, source: str = "<memory>") -> Demonstration:
    """Build a :class:`Demonstration` from a parsed YAML/JSON mapping (shape checks only).

    Parameters
    ----------
    doc : dict
        The file's content.
    base_dir : path
        Directory the cloud path is relative to.
    hand : BaseHand, optional
        When given, joints given as a mapping are ordered like ``hand.joint_names``.
    """
    where = f"demonstration {source}"
    if not isinstance(doc, dict):
        raise ValidationError(f"{where} must be a mapping with keys hand, object_cloud, "
                              f"waypoints; got {type(doc).__name__}")
    version = doc.get("schema_version", SCHEMA_VERSION)
    if version != SCHEMA_VERSION:
        raise ModelFileError(f"{where} has schema_version {version!r}; this mantra reads "
                             f"version {SCHEMA_VERSION}")
    missing = [k for k in ("hand", "object_cloud", "waypoints") if k not in doc]
    if missing:
        raise ValidationError(f"{where} is missing the key(s) {missing}; a demonstration needs "
                              "'hand', 'object_cloud' and 'waypoints'")
    wps = doc["waypoints"]
    if not isinstance(wps, list) or len(wps) < MIN_WAYPOINTS:
        n = len(wps) if isinstance(wps, list) else type(wps).__name__
        raise ValidationError(
            f"{where} has {n} waypoints; a demonstration needs at least {MIN_WAYPOINTS} "
            "(pre-grasp ... grasp), each with 'wrist_pose' and 'joints'")
    jn = list(hand.joint_names) if hand is not None else None
    wrists, rows = [], []
    for i, wp in enumerate(wps):
        w_where = f"{where}, waypoint {i}"
        if not isinstance(wp, dict) or "wrist_pose" not in wp or "joints" not in wp:
            raise ValidationError(f"{w_where} must be a mapping with 'wrist_pose' (7 numbers "
                                  "[tx, ty, tz, qx, qy, qz, qw]) and 'joints'")
        wrist = np.asarray(wp["wrist_pose"], dtype=float).reshape(-1)
        if wrist.shape != (7,):
            raise ValidationError(f"{w_where}: wrist_pose must have 7 numbers "
                                  f"[tx, ty, tz, qx, qy, qz, qw]; got {len(wrist)}")
        wrists.append(se3.validate_poses(wrist, f"{w_where} wrist_pose"))
        row, names = _joint_row(wp["joints"], jn, w_where)
        if jn is None:
            jn = names
        if not np.all(np.isfinite(row)):
            raise ValidationError(f"{w_where}: joint values must be finite; got {row.tolist()}")
        rows.append(row)
    cloud_path = (Path(base_dir) / str(doc["object_cloud"])).resolve()
    points, normals = load_point_cloud(cloud_path, hint=CLOUD_PATH_HINT)
    extra = {k: v for k, v in doc.items()
             if k not in ("schema_version", "hand", "object_cloud", "waypoints")}
    return Demonstration(hand=str(doc["hand"]), points=points, normals=normals,
                         wrist_poses=np.stack(wrists), joints=np.stack(rows),
                         joint_names=list(jn or []), cloud_path=cloud_path, source=source,
                         meta=extra)


def _read_document(path: str | Path) -> Any:
    import yaml

    p = Path(path)
    if not p.is_file():
        raise ModelFileError(f"demonstration file {str(p)!r} does not exist")
    try:
        text = p.read_text()
        return json.loads(text) if p.suffix == ".json" else yaml.safe_load(text)
    except (OSError, ValueError, yaml.YAMLError) as exc:
        raise ModelFileError(f"demonstration file {str(p)!r} is not valid "
                             f"{'JSON' if p.suffix == '.json' else 'YAML'}: {exc}") from None


def read_demonstration_hand(path: str | Path) -> str:
    """The ``hand`` name a demonstration file was recorded with."""
    doc = _read_document(path)
    if not isinstance(doc, dict) or "hand" not in doc:
        raise ValidationError(f"demonstration {str(path)!r} has no 'hand' key naming the hand")
    return str(doc["hand"])


def load_demonstration(path: str | Path, hand: Any = None, validate: bool = True,
                       max_cloud_distance: float = 0.02) -> Demonstration:
    """Read a demonstration file (YAML or JSON) and, by default, validate it.

    Parameters
    ----------
    path : path
        ``.yaml``/``.yml``/``.json`` file.
    hand : BaseHand, optional
        The hand; built from the registry by the file's ``hand`` name when not given.
    validate : bool, default True
        Run :func:`validate_demonstration` (needs the hand).
    max_cloud_distance : float, default 0.02
        See :func:`validate_demonstration`.
    """
    p = Path(path)
    doc = _read_document(p)
    if hand is None and validate and isinstance(doc, dict) and "hand" in doc:
        hand = registry.create("hand", str(doc["hand"]), {})
    demo = parse_demonstration(doc, p.parent, hand=hand, source=str(p))
    if validate:
        validate_demonstration(demo, hand, max_cloud_distance=max_cloud_distance)
    return demo


def validate_demonstration(demo: Demonstration, hand: Any,
                           max_cloud_distance: float = 0.02) -> None:
    """Check a demonstration against its hand; raise :class:`ValidationError` on a problem.

    Checks: at least 3 waypoints; the hand's name matches; joint vectors have one value per
    hand joint and lie within the joint limits; at the grasp, some contact link of the hand
    is within ``max_cloud_distance`` (m) of the object cloud (otherwise the cloud and the
    hand are in different frames or the wrong cloud was given).
    """
    where = f"demonstration {demo.source}"
    if len(demo.wrist_poses) < MIN_WAYPOINTS or len(demo.joints) != len(demo.wrist_poses):
        raise ValidationError(f"{where} has {len(demo.wrist_poses)} waypoints; at least "
                              f"{MIN_WAYPOINTS} are needed")
    if getattr(hand, "name", demo.hand) != demo.hand:
        raise ValidationError(f"{where} was recorded with hand {demo.hand!r} but is validated "
                              f"against hand {hand.name!r}")
    names = list(hand.joint_names)
    if demo.joints.shape[1] != len(names):
        raise ValidationError(f"{where}: waypoints have {demo.joints.shape[1]} joint values; "
                              f"hand {demo.hand!r} has {len(names)} joints {names}")
    lim = np.asarray(hand.joint_limits, dtype=float)
    tol = 1e-6
    bad = (demo.joints < lim[:, 0] - tol) | (demo.joints > lim[:, 1] + tol)
    if np.any(bad):
        i, j = (int(a[0]) for a in np.nonzero(bad))
        raise ValidationError(
            f"{where}, waypoint {i}: joint {names[j]!r} = {demo.joints[i, j]:.6g} is outside "
            f"its limits [{lim[j, 0]:.6g}, {lim[j, 1]:.6g}]; fix the joint value or the hand")
    from scipy.spatial import cKDTree

    surf = world_link_surfaces(hand, demo.grasp_wrist_pose, demo.grasp_joints)
    tree = cKDTree(demo.points)
    d = min(float(tree.query(pts, k=1)[0].min()) for pts in surf.values())
    if d > max_cloud_distance:
        raise ValidationError(
            f"{where}: at the grasp the nearest hand contact link is {d * 1000:.1f} mm from "
            f"the object cloud (allowed {max_cloud_distance * 1000:.1f} mm); the cloud and the "
            "wrist poses must be in the same (world) frame, with the hand touching the object")


def default_demonstration(hand: str) -> str:
    """The demonstration hand plugin ``hand`` declares as its default
    (``BaseHand.default_demonstration``): a name of ``mantra grasp demos``, or the file a
    path names (relative ones against the hand's module).

    Raises
    ------
    ValidationError
        The hand declares none.
    """

    cls = registry.get("hand", hand)
    ref = str(getattr(cls, "default_demonstration", "") or "")
    if not ref:
        raise ValidationError(
            f"hand {hand!r} declares no default_demonstration; give a demonstration (a name "
            f"from 'mantra grasp demos' or a file), or record one with 'mantra grasp record "
            f"--hand {hand} --object OBJECT -o demo.yaml'")
    if Path(ref).suffix in (".yaml", ".yml", ".json"):
        return str(resolve_declared_path(cls, "default_demonstration"))
    return ref
