"""Occupancy benchmark: our map against octomap-python, side by side in one process.

The scan: one 640x480 depth image (eq. 5.26 noise, seed 0) of the manifest mug on the
table of the ``pybullet`` backend, from the first of the thesis' fixed views (0.5 m
away, 0.35 m up), back-projected without table removal (the raw sensor scan, ~240k
points). Both maps get the same points, origin and ``max_range`` (1 m) at 2.5 mm.

Metrics:

- ``insert_s``, ``octomap_insert_s``, ``insert_speedup``: integrating the scan into an
  empty map (wall time, best of k for both; numba compiled before timing), and
  ``insert_cpu_speedup`` the same ratio in process CPU time (best of the same runs),
  which a machine shared with other jobs disturbs less;
- ``label_agreement``: fraction of voxels of the workspace box (30 x 30 x 25 cm around
  the object) with the same free / occupied / unknown label in both maps, and
  ``label_agreement_known`` over the voxels known to either map (the stricter figure);
- ``map_bytes`` (our arrays' nbytes) and ``octomap_map_bytes`` (``memoryUsage()``);
- ``score_100_views_s``: the ``information_gain`` utility of 100 candidate views on two
  hemispheres (stride 32 px: 20 x 15 rays per view) with Lambda_object the bounding box
  of the object points; ``py_octree_search_score_100_views_s`` the same computation as
  a Python loop over an octomap-python tree: each ray clipped to the box the same way,
  ``OcTree.castRay`` (unknown cells stop it) for the first unknown or occupied voxel,
  the voxels up to it walked in Python and read one by one with ``OcTree.search``, the
  same entropy sums (eq. 6.7-6.13) in Python. It is not octomap's own information gain
  (octomap has none) and most of its time is the Python loop, so the figure is named for
  what it times; ``ig_vs_py_octree_search_speedup`` is the ratio, both timed best of the
  same repeats, and ``ig_max_abs_diff`` the largest difference of the 100 utilities.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

MAX_RANGE = 1.0
VOXEL = 0.0025


def _scan() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(points (n, 3), camera pose (7,), object centre (3,))`` of the mug scan."""
    import mantra
    from mantra.objects import get_object
    from mantra.vision.camera import thesis_views

    backend = mantra.registry.create("backend", "pybullet", {})
    try:
        backend.reset()
        oid = backend.load_object(get_object("mug"))
        center = np.asarray(backend.get_object_pose(oid), dtype=float)[:3]
        cam = mantra.registry.create("sensor", "depth_camera", {"noise": True})
        pose = thesis_views(center)[0]
        img = cam.capture_depth(backend, pose, rng=0)
        P = cam.back_project(img.depth, pose)
    finally:
        backend.close()
    return P, pose, center


def _entropy(L: float) -> float:
    p = 1.0 - 1.0 / (1.0 + math.exp(L))
    return -p * math.log(p) - (1.0 - p) * math.log(1.0 - p)


def _octomap_scores(tree: Any, origins: np.ndarray, dirs: np.ndarray, box: np.ndarray,
                    max_range: float, consts: tuple[float, ...]) -> np.ndarray:
    """eq. 6.13 of every view through octomap-python (see the module docstring)."""
    l_hit, l_miss, l_min, l_max, l_occ = consts
    res = tree.getResolution()
    lo, hi = box
    klo = np.floor(lo / res).astype(int)
    khi = np.floor(hi / res).astype(int)

    # P(hit | occupied), P(hit | free) of the map's sensor model (as in our kernel)
    eh, em = math.exp(l_hit), math.exp(l_miss)
    p_hit_free = (1.0 - em) / (eh - em)
    p_hit_occ = p_hit_free * eh

    def gain_of(L: float) -> float:
        a = min(max(L + l_hit, l_min), l_max)
        b = min(max(L + l_miss, l_min), l_max)
        p = 1.0 - 1.0 / (1.0 + math.exp(L))
        p_hit = p * p_hit_occ + (1.0 - p) * p_hit_free
        return _entropy(L) - (p_hit * _entropy(a) + (1.0 - p_hit) * _entropy(b))

    out = np.zeros(len(origins))
    end = np.zeros(3)
    for v in range(len(origins)):
        o = origins[v]
        seen: set[tuple[int, int, int]] = set()
        total = 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            ta, tb = (lo - o) / dirs[v], (hi - o) / dirs[v]
        t0 = np.maximum(np.nanmax(np.minimum(ta, tb), axis=1), 0.0)
        t1 = np.minimum(np.nanmin(np.maximum(ta, tb), axis=1), max_range)
        for r in np.nonzero(t0 < t1)[0]:
            d = dirs[v, r]
            start = o + d * (t0[r] + 1e-9)
            hit = tree.castRay(start, d, end, False, float(t1[r] - t0[r]))
            stop = tuple(np.floor(end / res).astype(int))
            stop_known = hit or (tree.getLabels(end[None])[0] >= 0)
            # walk the voxels from the entry to castRay's end (same DDA as ours)
            cur = np.floor(start / res).astype(int)
            step = np.where(d > 0, 1, np.where(d < 0, -1, 0))
            with np.errstate(divide="ignore", invalid="ignore"):
                tmax = np.where(d > 0, ((cur + 1) * res - o) / d,
                                np.where(d < 0, (cur * res - o) / d, np.inf))
                tdel = np.where(d != 0, res / np.abs(d), np.inf)
            tmax, tdel, cur = tmax.tolist(), tdel.tolist(), cur.tolist()
            t = t0[r] + 1e-9
            while t < t1[r]:
                key = (cur[0], cur[1], cur[2])
                if any(key[a] < klo[a] or key[a] > khi[a] for a in range(3)):
                    break
                try:
                    L = tree.search(np.array([(key[0] + 0.5) * res, (key[1] + 0.5) * res,
                                              (key[2] + 0.5) * res])).getLogOdds()
                    known = True
                except Exception:  # octomap.NullPointerException: unknown voxel
                    L, known = 0.0, False
                if key not in seen:
                    seen.add(key)
                    total += gain_of(L)
                if not known or L >= l_occ or (key == stop and (hit or not stop_known)):
                    break
                if tmax[0] < tmax[1]:
                    dim = 0 if tmax[0] < tmax[2] else 2
                else:
                    dim = 1 if tmax[1] < tmax[2] else 2
                t = tmax[dim]
                cur[dim] += int(step[dim])
                tmax[dim] += tdel[dim]
        out[v] = total / len(seen) if seen else 0.0
    return out


def _best(fn: Any, repeat: int) -> tuple[float, float]:
    """Best-of-``repeat`` wall and CPU time of ``fn()`` (seconds)."""
    wall, cpu = float("inf"), float("inf")
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - w)
        cpu = min(cpu, time.process_time() - c)
    return wall, cpu


def run(quick: bool = False) -> dict[str, float]:
    import octomap
    from scipy.spatial.transform import Rotation

    import mantra
    from mantra.bench import best_time
    from mantra.interfaces.view_utility import CameraIntrinsics, ViewContext
    from mantra.vision.camera import look_at
    from mantra.vision.occupancy import OccupancyMap
    from mantra.vision.views import hemisphere_positions

    P, pose, center = _scan()
    o = pose[:3].copy()
    repeat = 1 if quick else 3
    OccupancyMap(VOXEL).insert_cloud(P[:100], o, MAX_RANGE)  # numba compile / cache load
    out: dict[str, float] = {"scan_points": float(len(P))}

    def ours() -> OccupancyMap:
        return OccupancyMap(VOXEL).insert_cloud(P, o, MAX_RANGE)

    def peer() -> Any:
        t = octomap.OcTree(VOXEL)
        t.insertPointCloud(P, o, maxrange=MAX_RANGE)
        return t

    out["insert_s"], cpu_ours = _best(ours, repeat)
    out["octomap_insert_s"], cpu_peer = _best(peer, repeat)
    out["insert_speedup"] = out["octomap_insert_s"] / out["insert_s"]
    out["insert_cpu_speedup"] = cpu_peer / cpu_ours
    m, tree = ours(), peer()
    out["map_bytes"] = float(m.nbytes)
    out["octomap_map_bytes"] = float(tree.memoryUsage())

    # labels over the workspace box, at voxel centres
    lo = center - [0.15, 0.15, center[2] + 0.025]
    hi = center + [0.15, 0.15, 0.25 - center[2]]
    k0, k1 = np.floor(lo / VOXEL).astype(int), np.floor(hi / VOXEL).astype(int)
    axes = [(np.arange(k0[a], k1[a]) + 0.5) * VOXEL for a in range(3)]
    if quick:
        axes = [ax[::3] for ax in axes]
    Q = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    a, b = m.labels(Q), tree.getLabels(Q)
    out["label_agreement"] = float(np.mean(a == b))
    known = (a >= 0) | (b >= 0)
    out["label_agreement_known"] = float(np.mean(a[known] == b[known]))
    out["workspace_voxels_compared"] = float(len(Q))

    # information gain of 100 views
    obj = P[(P[:, 2] > 0.005) & (np.linalg.norm(P[:, :2] - center[:2], axis=1) < 0.15)]
    region = np.stack([obj.min(axis=0), obj.max(axis=0)])
    n_views = 20 if quick else 100
    eyes = np.concatenate([hemisphere_positions(n_views // 2, r, center, phase=0.3 * i)
                           for i, r in enumerate((0.45, 0.6))])
    views = np.stack([look_at(e, center) for e in eyes])
    intr = CameraIntrinsics()
    stride = 32
    ig = mantra.registry.create("view_utility", "information_gain",
                                {"stride": stride, "max_range": MAX_RANGE})
    ctx = ViewContext(occupancy=m, intrinsics=intr, region=region)
    ig.score(views[:2], ctx)  # compile
    out["score_100_views_s"] = best_time(lambda: ig.score(views, ctx), repeat=repeat)
    ours_u = ig.score(views, ctx)
    d_cam = intr.ray_directions(stride)
    consts = (m.l_hit, m.l_miss, m.l_min, m.l_max, m.l_occ)

    def peer_scores() -> np.ndarray:
        dirs = np.einsum("vij,rj->vri", Rotation.from_quat(views[:, 3:]).as_matrix(), d_cam)
        return _octomap_scores(tree, views[:, :3], dirs, region, MAX_RANGE, consts)

    out["py_octree_search_score_100_views_s"] = best_time(peer_scores, repeat=repeat)
    out["ig_vs_py_octree_search_speedup"] = (out["py_octree_search_score_100_views_s"]
                                             / out["score_100_views_s"])
    out["ig_max_abs_diff"] = float(np.max(np.abs(peer_scores() - ours_u)))
    out["ig_mean_utility"] = float(ours_u.mean())
    return out
