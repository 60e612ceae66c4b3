"""Stable rest poses of an object on the table, settled in a physics backend.

A rigid object on a flat table rests on a face of its convex hull. For each face it can
rest on (its centre of mass above the face), :func:`trimesh.poses.compute_stable_poses`
gives the quasi-static probability that a randomly oriented object topples onto it. The
object is put on each of those faces (the most likely first, ``max_drops`` of them) 2 mm
above the table, let go and settled for ``settle_s`` seconds in the backend (PyBullet by
default, the engine the built-in set was settled in); a drop still moving in the last
half second is *rolling*. Settled drops are grouped into rest poses that look the same
up to a turn about the vertical and a shift on the table (same heights of the surface
and of the centre of mass, same spread around the vertical through it), so the 32 side
faces of a cylinder's hull are one pose, "on its side", and the six faces of a cube are
one. Each rest pose is settled once more from where it came to rest and kept only if it
stays there; its frequency is the probability of the drops that ended in it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mantra.errors import BackendError, MantraError
from mantra.geometry.se3 import from_matrix, quat_angle, transform_points
from mantra.interfaces.backend import ObjectSpec
from mantra.object_import.geometry import merge, surface_samples

#: the quantiles of the height and spread descriptors of a pose
_Q = np.linspace(0.02, 0.98, 25)


@dataclass
class FoundRestPose:
    """A rest pose: ``pose (7,)`` settled with its bounding box centred over the table's
    origin, the share of the drops that ended in it, how many did, and the height (m) of
    the centre of mass above the table."""

    pose: np.ndarray
    frequency: float
    n_drops: int
    com_height: float


@dataclass
class RestPoseSearch:
    """What :func:`find_rest_poses` found: rest poses, most frequent first; the share of
    the drops that kept moving (``rolling``); how many drops there were and how much of
    the quasi-static probability they covered."""

    rest_poses: list[FoundRestPose]
    rolling: float
    n_drops: int
    covered: float
    notes: list[str] = field(default_factory=list)


def drop_orientations(parts: list[Any], com: np.ndarray, max_drops: int
                      ) -> tuple[list[np.ndarray], np.ndarray, float]:
    """Rotations ``(3, 3)`` putting each face the object can rest on down, with their
    quasi-static probabilities (summing to 1) and the share of the total they cover."""
    import trimesh

    hull = merge(parts).convex_hull
    try:
        T, p = trimesh.poses.compute_stable_poses(hull, center_mass=np.asarray(com))
    except Exception:  # a degenerate topple graph: fall back to the six axis directions
        T, p = np.empty((0, 4, 4)), np.empty(0)
    if len(p) == 0 or not np.all(np.isfinite(p)) or p.sum() <= 0:
        from scipy.spatial.transform import Rotation

        rots = Rotation.from_rotvec(np.array([[0, 0, 0], [np.pi, 0, 0], [np.pi / 2, 0, 0],
                                              [-np.pi / 2, 0, 0], [0, np.pi / 2, 0],
                                              [0, -np.pi / 2, 0]])).as_matrix()
        return list(rots), np.full(6, 1 / 6), 1.0
    order = np.argsort(-p)[:max_drops]
    total = float(p.sum())
    kept = p[order]
    return [T[i][:3, :3] for i in order], kept / kept.sum(), float(kept.sum() / total)


def _placed(R: np.ndarray, V: np.ndarray, lift: float) -> np.ndarray:
    """The pose ``(7,)`` with rotation ``R`` that puts vertices ``V`` ``lift`` above the
    table with their bounding box centred over the origin."""
    T = np.eye(4)
    T[:3, :3] = R
    W = V @ R.T
    lo, hi = W.min(0), W.max(0)
    T[:3, 3] = [-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2] + lift]
    return from_matrix(T)


def _recentred(pose: np.ndarray, V: np.ndarray) -> np.ndarray:
    """``pose`` shifted on the table so the bounding box of ``V`` is centred over the
    origin (height and rotation unchanged)."""
    W = transform_points(pose, V)
    out = pose.copy()
    out[:2] -= (W[:, :2].min(0) + W[:, :2].max(0)) / 2
    return out


def _descriptor(pose: np.ndarray, S: np.ndarray, com: np.ndarray) -> np.ndarray:
    """What a rest pose looks like up to a turn about the vertical and a shift on the
    table: quantiles of the surface heights and of the distances from the vertical
    through the centre of mass, and its height."""
    W = transform_points(pose, S)
    c = transform_points(pose, com[None])[0]
    r = np.hypot(W[:, 0] - c[0], W[:, 1] - c[1])
    return np.concatenate([np.quantile(W[:, 2], _Q), np.quantile(r, _Q), [c[2]]])


def _settle(backend: Any, spec: ObjectSpec, seconds: float) -> tuple[np.ndarray, float, float]:
    """Settle ``spec`` from its pose; its final pose and its drift over the last half
    second (metres, degrees)."""
    backend.reset()
    oid = backend.load_object(spec)
    n = max(2, int(round(seconds / backend.timestep)))
    half = min(n - 1, int(round(0.5 / backend.timestep)))
    backend.step(n - half)
    p_mid = backend.get_object_pose(oid)
    backend.step(half)
    p = backend.get_object_pose(oid)
    drift = float(np.linalg.norm(p[:3] - p_mid[:3]))
    turn = float(np.degrees(quat_angle(p[3:], p_mid[3:])))
    return p, drift, turn


def find_rest_poses(urdf: str, parts: list[Any], com: np.ndarray, mass: float,
                    friction: float, *, surface: Any = None, backend: str = "pybullet",
                    max_drops: int = 24,
                    settle_s: float = 1.5, drift_tol: float = 0.002, turn_tol: float = 2.0,
                    seed: int = 0) -> RestPoseSearch:
    """Drop the object onto the table from every face it can rest on, settle, and group
    the outcomes (see the module docstring).

    Parameters
    ----------
    urdf : str
        The object's URDF (one link; its inertial origin at ``com``).
    parts : list of trimesh.Trimesh
        Collision parts in the object frame (m).
    com : array of shape (3,)
        Centre of mass in the object frame (m).
    surface : trimesh.Trimesh, optional
        The object's visual surface (m): what two rest poses are compared on (default:
        the parts', whose inner faces depend on where the decomposition cut).
    mass, friction : float
        As in :class:`~mantra.interfaces.backend.ObjectSpec`.
    backend : str, default "pybullet"
        Simulation backend plugin to settle in.
    max_drops : int, default 24
        Drops from the most likely faces (a scanned object's hull can have hundreds).
    settle_s : float, default 1.5
        Simulated seconds of each drop.
    drift_tol, turn_tol : float, default 2 mm, 2 degrees
        A drop moving more than this over its last half second is rolling.
    """
    from mantra.registry import registry

    V = np.concatenate([np.asarray(p.vertices) for p in parts])
    com = np.asarray(com, dtype=float)
    # many samples: a pose and its mirror image (a box's top and bottom face down) must
    # look the same, and the quantiles of a few thousand random samples differ by ~1 mm
    S = surface_samples([surface] if surface is not None else parts, 20000, seed)
    size = float(np.linalg.norm(V.max(0) - V.min(0)))
    tol = max(0.002, 0.015 * size)
    rots, weights, covered = drop_orientations(parts, com, max_drops)
    sim = registry.create("backend", backend, {})
    spec0 = ObjectSpec(id="settling", path=urdf, mass=mass, friction=friction)
    clusters: list[dict[str, Any]] = []
    rolling = 0.0
    notes: list[str] = []
    try:
        for R, w in zip(rots, weights, strict=True):
            spec = spec0.model_copy(update={"pose": _placed(R, V, 0.002).tolist()})
            p, drift, turn = _settle(sim, spec, settle_s)
            if drift > drift_tol or turn > turn_tol or p[2] < -0.05:
                rolling += float(w)
                continue
            d = _descriptor(p, S, com)
            for c in clusters:
                if np.max(np.abs(c["descriptor"] - d)) < tol:
                    c["weight"] += float(w)
                    c["n"] += 1
                    break
            else:
                clusters.append({"descriptor": d, "pose": p, "weight": float(w), "n": 1})
        found = []
        for c in clusters:  # each pose once more from where it came to rest: does it stay?
            start = _recentred(c["pose"], V)
            p, drift, turn = _settle(sim, spec0.model_copy(update={"pose": start.tolist()}),
                                     1.0)
            if drift > drift_tol or turn > turn_tol:
                rolling += c["weight"]
                notes.append(f"a rest pose ({100 * c['weight']:.0f}% of the drops) did not "
                             "stay when settled again; left out")
                continue
            pose = _recentred(p, V)
            found.append(FoundRestPose(pose, c["weight"], c["n"],
                                       float(transform_points(pose, com[None])[0, 2])))
    except MantraError as exc:
        raise BackendError(f"settling {urdf} in {backend}: {exc}") from None
    finally:
        sim.close()
    found.sort(key=lambda r: -r.frequency)
    return RestPoseSearch(found, rolling, len(rots), covered, notes)


def stays(urdf: str, mass: float, friction: float, poses: list[np.ndarray], *,
          backend: str = "pybullet", seconds: float = 1.0, drift_tol: float = 0.002,
          turn_tol: float = 2.0) -> list[bool]:
    """Whether the object, put at each of ``poses``, stays there for ``seconds`` (moves
    less than ``drift_tol`` m and ``turn_tol`` degrees in total)."""
    from mantra.registry import registry

    sim = registry.create("backend", backend, {})
    spec0 = ObjectSpec(id="checking", path=urdf, mass=mass, friction=friction)
    out = []
    try:
        for pose in poses:
            sim.reset()
            oid = sim.load_object(spec0.model_copy(update={"pose": np.asarray(pose).tolist()}))
            sim.step(max(1, int(round(seconds / sim.timestep))))
            p = sim.get_object_pose(oid)
            out.append(bool(np.linalg.norm(p[:3] - pose[:3]) <= drift_tol
                            and np.degrees(quat_angle(p[3:], pose[3:])) <= turn_tol))
    except MantraError as exc:
        raise BackendError(f"checking {urdf} in {backend}: {exc}") from None
    finally:
        sim.close()
    return out
