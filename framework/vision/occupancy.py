"""3-D occupancy map Lambda with OctoMap semantics (thesis section 6.1.1; Hornung et al. 2013).

Every voxel holds the log-odds ``L`` of being occupied, or is *unknown* (never observed).
A scan is integrated by casting a ray from the sensor origin to every end point: the
voxels it passes are observed free (``L += L_miss``), the end voxel occupied
(``L += L_hit``), then ``L`` is clamped to ``[L_min, L_max]`` (eq. 6.8-6.9). The numbers
are OctoMap's defaults: ``p_hit = 0.7`` (log-odds 0.847, "0.85"), ``p_miss = 0.4``
(log-odds -0.405, "-0.4"), clamping at ``p = 0.1192`` and ``0.971`` ("0.12 / 0.97");
a voxel is occupied when ``p >= 0.5``.

Counting within one scan follows OctoMap's ``insertPointCloud`` (discretize=False):
the scan's free and occupied voxels are collected as *sets*, so a voxel crossed by many
rays of the same scan is updated once, and a voxel that is both an end point and on
another ray's free path is updated as occupied only. The ray traversal is OctoMap's own
DDA (origin voxel free, end voxel excluded from the free set), coordinates are rounded
to float32 as OctoMap stores them, so the two maps label the same voxels. A ray longer
than ``max_range`` marks free space up to ``max_range`` and no hit.

Storage is sparse: dense 8^3 blocks (2 KB of float32 each) created only where something
was observed, found through a hash table of packed block keys, so memory grows with the
observed volume, not with a bounding box. The voxel grid is aligned with the origin
(voxel ``i`` spans ``[i s, (i + 1) s)``), as OctoMap's keys are.

Files: ``save`` writes ``.npz`` (arrays) with JSON metadata and a format version, no
pickle; ``write_octomap`` exports ``.bt``/``.ot`` for OctoMap tools (needs
octomap-python).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import BackendError, ModelFileError, NotFittedError, ValidationError
from mantra.npz_file import read_npz, write_npz

FORMAT = "mantra.occupancy_map"
FORMAT_VERSION = 1
DEFAULT_VOXEL_SIZE = 0.0025  # thesis section 6.2.1: "0.0025 m, for relatively fine precision"

UNKNOWN, FREE, OCCUPIED = -1, 0, 1

_KERNELS: dict[str, Any] = {}


def _kernels() -> Any:
    """The numba kernel module (compiled on first use, cached on disk)."""
    if "mod" not in _KERNELS:
        try:
            import numba  # noqa: F401
        except ImportError:  # pragma: no cover - depends on the environment
            raise BackendError(
                "the occupancy map needs numba; install it with: pip install 'mantra[vision]'"
            ) from None
        from mantra.vision import _occupancy_kernels

        _KERNELS["mod"] = _occupancy_kernels
    return _KERNELS["mod"]


def logodds(p: float) -> float:
    """Log-odds ``ln(p / (1 - p))`` of a probability, rounded to float32 as OctoMap does."""
    return float(np.float32(math.log(p / (1.0 - p))))


def probability(L: np.ndarray) -> np.ndarray:
    """Probability of log-odds ``L`` (eq. 6.10): ``1 - 1 / (1 + exp(L))``."""
    return 1.0 - 1.0 / (1.0 + np.exp(np.asarray(L, dtype=float)))


def as_points(points: Any, what: str = "points") -> np.ndarray:
    """``points`` as a finite float array ``(N, 3)``; one point ``(3,)`` is promoted."""
    P = np.asarray(points, dtype=float)
    if P.ndim == 1 and P.shape == (3,):
        P = P[None]
    if P.ndim != 2 or P.shape[1] != 3:
        raise ValidationError(f"{what} must have shape (N, 3); got {P.shape}")
    if len(P) == 0:
        raise ValidationError(f"{what} is empty (0 points); pass at least one point")
    bad = ~np.isfinite(P).all(axis=1)
    if bad.any():
        raise ValidationError(
            f"{what} has {int(bad.sum())} of {len(P)} points with NaN or inf coordinates "
            f"(first at row {int(np.argmax(bad))}); drop invalid returns first, e.g. "
            f"P[np.isfinite(P).all(axis=1)]"
        )
    return P


@dataclass(frozen=True)
class CollisionEstimate:
    """Collision probability of a swept volume (eq. 6.15-6.16) and what it was made of.

    Attributes
    ----------
    probability : float
        ``p_collision = 1 - exp(kappa)`` (eq. 6.15).
    kappa : float
        ``sum ln(1 - p_s)`` over Lambda_c (eq. 6.16).
    n_voxels, n_free, n_occupied, n_unknown : int
        |Lambda_c| and its voxels by label.
    probability_as_printed, kappa_as_printed : float
        Eq. 6.15-6.16 with every known voxel at its map probability, the free ones too
        (at least the clamp, 0.12): the equation as printed, beside ours (see
        :meth:`OccupancyMap.collision_estimate`).
    """

    probability: float
    kappa: float
    n_voxels: int
    n_free: int
    n_occupied: int
    n_unknown: int
    probability_as_printed: float = float("nan")
    kappa_as_printed: float = float("nan")


class OccupancyMap:
    """Sparse probabilistic occupancy map (OctoMap semantics, numba ray casting).

    Parameters
    ----------
    voxel_size : float, default 0.0025
        Edge of a voxel (m); thesis section 6.2.1 uses 2.5 mm.
    prob_hit, prob_miss : float, default 0.7, 0.4
        Inverse sensor model (eq. 6.9): ``L_occ = logit(prob_hit)``,
        ``L_miss = logit(prob_miss)``.
    clamp_min, clamp_max : float, default 0.1192, 0.971
        Clamping thresholds in probability (OctoMap's defaults).
    occupancy_threshold : float, default 0.5
        A known voxel with ``p >= occupancy_threshold`` is occupied, else free.

    Examples
    --------
    >>> m = OccupancyMap(0.01)
    >>> m.insert_cloud([[0.5, 0.0, 0.0]], origin=[0.0, 0.0, 0.0]).labels([[0.25, 0, 0]])
    array([0], dtype=int8)
    """

    def __init__(self, voxel_size: float = DEFAULT_VOXEL_SIZE, *, prob_hit: float = 0.7,
                 prob_miss: float = 0.4, clamp_min: float = 0.1192, clamp_max: float = 0.971,
                 occupancy_threshold: float = 0.5) -> None:
        try:
            vs = float(voxel_size)
        except (TypeError, ValueError):
            vs = float("nan")
        if not (math.isfinite(vs) and vs > 0):
            raise ValidationError(
                f"the occupancy map's voxel_size must be a finite number > 0 (m); got "
                f"{voxel_size!r}. The thesis uses 0.0025 (section 6.2.1)"
            )
        for nm, p in (("prob_hit", prob_hit), ("prob_miss", prob_miss), ("clamp_min", clamp_min),
                      ("clamp_max", clamp_max), ("occupancy_threshold", occupancy_threshold)):
            if not 0.0 < float(p) < 1.0:
                raise ValidationError(f"the occupancy map's {nm} must be in (0, 1); got {p!r}")
        if not (prob_miss < 0.5 < prob_hit and clamp_min < clamp_max):
            raise ValidationError(
                f"need prob_miss < 0.5 < prob_hit and clamp_min < clamp_max; got prob_hit="
                f"{prob_hit}, prob_miss={prob_miss}, clamp_min={clamp_min}, clamp_max={clamp_max}"
            )
        self.voxel_size = vs
        self.prob_hit, self.prob_miss = float(prob_hit), float(prob_miss)
        self.clamp_min, self.clamp_max = float(clamp_min), float(clamp_max)
        self.occupancy_threshold = float(occupancy_threshold)
        self.l_hit, self.l_miss = logodds(prob_hit), logodds(prob_miss)
        self.l_min, self.l_max = logodds(clamp_min), logodds(clamp_max)
        self.l_occ = logodds(occupancy_threshold)
        self._blk_keys = np.zeros(0, np.int64)
        self._logodds = np.zeros((0, 512), np.float32)
        self._n = 0
        self._tab_keys = np.full(64, -1, np.int64)
        self._tab_vals = np.full(64, -1, np.int32)
        self.n_scans = 0

    # -- state ---------------------------------------------------------------------

    @property
    def n_blocks(self) -> int:
        """Number of allocated 8^3 blocks."""
        return self._n

    @property
    def n_known(self) -> int:
        """Number of observed (free or occupied) voxels."""
        return int(np.count_nonzero(~np.isnan(self._logodds[: self._n])))

    @property
    def nbytes(self) -> int:
        """Bytes held by the map's arrays (blocks, keys and hash table)."""
        return int(self._blk_keys.nbytes + self._logodds.nbytes + self._tab_keys.nbytes
                   + self._tab_vals.nbytes)

    def is_empty(self) -> bool:
        return self._n == 0

    def _require_data(self, what: str) -> None:
        if self._n == 0:
            raise NotFittedError(
                f"cannot {what}: the occupancy map is empty (nothing observed yet); insert a "
                f"scan first with insert_cloud(points, origin)"
            )

    def __repr__(self) -> str:
        return (f"OccupancyMap(voxel_size={self.voxel_size}, blocks={self._n}, "
                f"known_voxels={self.n_known}, scans={self.n_scans})")

    # -- insertion -----------------------------------------------------------------

    def insert_cloud(self, points: Any, origin: Any, max_range: float | None = None
                     ) -> OccupancyMap:
        """Integrate one scan seen from ``origin`` (OctoMap ``insertPointCloud``).

        Parameters
        ----------
        points : array-like of shape (N, 3)
            End points of the rays (world frame, m); finite.
        origin : array-like of shape (3,)
            Sensor origin the rays start from (the camera's optical centre).
        max_range : float, optional
            Rays longer than this (m) mark free space up to ``max_range`` and no hit;
            ``None``: no limit.

        Returns
        -------
        self
        """
        if origin is None:
            raise ValidationError(
                "a cloud inserted into the occupancy map needs its sensor origin (the camera "
                "position the rays start from); pass origin=(x, y, z), e.g. the camera pose's "
                "first three numbers"
            )
        P = as_points(points, "the cloud")
        o = np.asarray(origin, dtype=float)
        if o.shape != (3,) or not np.isfinite(o).all():
            raise ValidationError(f"the sensor origin must be 3 finite numbers; got {origin!r}")
        mr = -1.0 if max_range is None else float(max_range)
        if max_range is not None and not (math.isfinite(mr) and mr > 0):
            raise ValidationError(f"max_range must be > 0 (m) or None; got {max_range!r}")
        self._check_range(np.vstack([P, o[None]]), "the cloud")
        k = _kernels()
        P32 = np.ascontiguousarray(P, dtype=np.float32)
        o32 = o.astype(np.float32)
        # room for about one new block per 16 rays (a 640x480 scan at 0.5-1 m creates
        # ~1 per 20); the kernel asks for more when needed, the spare is given back below
        need = self._n + max(1024, len(P32) // 16)
        if len(self._blk_keys) < need:
            self._grow(need)
        scratch = np.zeros((len(self._logodds), 64), np.uint8)
        stage, ray = 0, 0
        while True:
            done, stage, ray, self._n = k.insert_scan(
                self._tab_keys, self._tab_vals, self._blk_keys, self._logodds, scratch,
                self._n, P32, o32, mr, self.voxel_size, self.l_hit, self.l_miss, self.l_min,
                self.l_max, stage, ray)
            if done:
                break
            scratch = self._grow(2 * len(self._blk_keys), scratch)
        if len(self._blk_keys) > 1.05 * self._n + 16:  # give back the spare capacity
            self._blk_keys = self._blk_keys[: self._n].copy()
            self._logodds = self._logodds[: self._n].copy()
        self.n_scans += 1
        return self

    def _grow(self, capacity: int, scratch: np.ndarray | None = None) -> np.ndarray:
        """Room for ``capacity`` blocks (a hash table at most half full); returns the
        per-scan scratch grown alike."""
        n = self._n
        keys = np.zeros(capacity, np.int64)
        keys[:n] = self._blk_keys[:n]
        L = np.empty((capacity, 512), np.float32)
        L[:n] = self._logodds[:n]
        self._blk_keys, self._logodds = keys, L
        size = len(self._tab_keys)
        if size < 2 * capacity:
            while size < 2 * capacity:
                size *= 2
            self._tab_keys, self._tab_vals = _kernels().build_table(keys, n, size)
        out = np.zeros((capacity, 64), np.uint8)
        if scratch is not None:
            out[:n] = scratch[:n]
        return out

    def insert_point_cloud(self, cloud: Any, max_range: float | None = None) -> OccupancyMap:
        """Integrate a :class:`~mantra.interfaces.sensor.PointCloud` view by view, each
        from its own camera position (``cloud.camera_positions[cloud.view_index]``)."""
        cams = getattr(cloud, "camera_positions", None)
        idx = getattr(cloud, "view_index", None)
        if cams is None or idx is None or len(np.asarray(cams)) == 0:
            raise ValidationError(
                "this point cloud has no sensor origin (camera_positions is missing or empty); "
                "the occupancy map casts rays from the sensor: pass a PointCloud from a depth "
                "camera, or call insert_cloud(points, origin)"
            )
        P = np.asarray(cloud.points, dtype=float)
        idx = np.asarray(idx)
        cams = np.asarray(cams, dtype=float).reshape(-1, 3)
        if len(P) == 0:
            as_points(P, "the cloud")
        for v in np.unique(idx):
            if not 0 <= v < len(cams):
                raise ValidationError(f"view_index {v} has no camera position "
                                      f"({len(cams)} given)")
            self.insert_cloud(P[idx == v], cams[v], max_range)
        return self

    def _check_range(self, P: np.ndarray, what: str) -> None:
        lim = _kernels().MAX_VOXEL_INDEX * self.voxel_size
        if np.abs(P).max() >= lim:
            raise ValidationError(
                f"{what} reaches {np.abs(P).max():.1f} m from the world origin; a map of "
                f"{self.voxel_size} m voxels spans +-{lim:.0f} m"
            )

    # -- queries -------------------------------------------------------------------

    def log_odds(self, points: Any) -> np.ndarray:
        """Log-odds ``(N,)`` of the voxels containing ``points`` ``(N, 3)``; NaN = unknown."""
        self._require_data("query log-odds")
        P = as_points(points, "the query points")
        self._check_range(P, "the query points")
        # coordinates rounded to float32 as at insertion (and in OctoMap's point3d)
        P = np.ascontiguousarray(P.astype(np.float32).astype(np.float64))
        return _kernels().query_logodds(self._tab_keys, self._tab_vals, self._logodds, P,
                                        self.voxel_size).astype(float)

    def probability(self, points: Any, unknown: float = 0.5) -> np.ndarray:
        """Occupancy probability ``(N,)`` (eq. 6.10); ``unknown`` where never observed."""
        L = self.log_odds(points)
        return np.where(np.isnan(L), unknown, probability(np.nan_to_num(L)))

    def known(self, points: Any) -> np.ndarray:
        """Boolean ``(N,)``: the voxel was observed (free or occupied)."""
        return ~np.isnan(self.log_odds(points))

    def labels(self, points: Any) -> np.ndarray:
        """int8 ``(N,)``: -1 unknown, 0 free, 1 occupied (OctoMap's ``getLabels``)."""
        L = self.log_odds(points)
        out = np.full(len(L), UNKNOWN, np.int8)
        k = ~np.isnan(L)
        out[k] = np.where(L[k] >= self.l_occ, OCCUPIED, FREE)
        return out

    def voxel_key(self, points: Any) -> np.ndarray:
        """Integer voxel coordinates ``(N, 3)`` of ``points`` (``floor(x / voxel_size)``)."""
        P = as_points(points, "the points")
        return np.floor(P.astype(np.float32).astype(float) / self.voxel_size).astype(np.int64)

    def voxel_centers(self, which: str = "occupied") -> np.ndarray:
        """Centres ``(M, 3)`` of the ``"occupied"``, ``"free"`` or ``"known"`` voxels."""
        if which not in ("occupied", "free", "known"):
            raise ValidationError(f"which must be 'occupied', 'free' or 'known'; got {which!r}")
        L = self._logodds[: self._n]
        sel = ~np.isnan(L)
        if which == "occupied":
            sel &= np.nan_to_num(L, nan=-np.inf) >= self.l_occ
        elif which == "free":
            sel &= np.nan_to_num(L, nan=np.inf) < self.l_occ
        s, li = np.nonzero(sel)
        blk = _kernels().unpack_blocks(self._blk_keys[: self._n])[s]
        loc = np.stack([li >> 6, (li >> 3) & 7, li & 7], axis=1)
        return (blk * 8 + loc + 0.5) * self.voxel_size

    def bounds(self) -> np.ndarray:
        """``[min, max]`` ``(2, 3)`` corners of the known voxels."""
        self._require_data("compute the map's bounds")
        key = (self.n_scans, self._n)  # every insertion counts a scan
        cached = getattr(self, "_bounds_cache", None)
        if cached is not None and cached[0] == key:  # the planner asks once per view scored
            return cached[1].copy()
        known = ~np.isnan(self._logodds[: self._n])  # (n_blocks, 512)
        has = known.any(axis=1)
        blk = _kernels().unpack_blocks(self._blk_keys[: self._n])[has]
        known = known[has]
        li = np.arange(512)
        loc = np.stack([li >> 6, (li >> 3) & 7, li & 7], axis=1)  # (512, 3)
        lo, hi = np.zeros(3), np.zeros(3)
        for a in range(3):  # only the blocks at the extreme block coordinates matter
            for out, ext, red in ((lo, blk[:, a].min(), np.min), (hi, blk[:, a].max(), np.max)):
                m = known[blk[:, a] == ext].any(axis=0)
                out[a] = ext * 8 + red(loc[m, a])
        B = np.stack([lo * self.voxel_size, (hi + 1.0) * self.voxel_size])
        self._bounds_cache = (key, B)
        return B.copy()

    # -- view planning -------------------------------------------------------------

    def visible_information(self, origins: Any, directions: Any, region: Any,
                            max_range: float = 3.0, interest: Any = None,
                            free_gain: bool = True, opaque: Any = None
                            ) -> tuple[np.ndarray, np.ndarray]:
        """Information gain of the voxels each view sees (eq. 6.7-6.13, section 6.1.3).

        Rays from each view travel through the box ``region``: free voxels are
        transparent, unknown and occupied voxels are seen and stop the ray (the thesis'
        modified frustum culling, Fig. 6.5); outside the box nothing occludes. Each
        visible voxel counts once per view.

        Parameters
        ----------
        origins : array-like of shape (V, 3)
            Camera centres.
        directions : array-like of shape (V, R, 3)
            Unit ray directions in the world frame, R per view.
        region : array-like of shape (2, 3)
            ``[min, max]`` corners of Lambda_object.
        max_range : float
            Rays stop this far (m) from the camera.
        interest : array-like of shape (K, 3), optional
            Only the visible voxels containing these points are counted (Lambda_c of
            eq. 6.17); occlusion is unchanged.
        free_gain : bool, default True
            False: visible known-free voxels count in D but add no gain (the safety
            utility, for which a cleared voxel carries no information about eq. 6.15).
        opaque : array-like of shape (2, 3), optional
            Box in which unknown voxels occlude (and are counted); outside it only the
            unknown voxels of ``interest`` do, the others are transparent. Default: all
            of ``region``; an empty sequence: nowhere. Occupied voxels always occlude.

        Returns
        -------
        gain : array of shape (V,)
            Sum of I(xi, s) (eq. 6.12) over the visible voxels.
        n_visible : array of shape (V,)
            D, the number of visible voxels.
        """
        self._require_data("compute the information gain of views")
        orig = as_points(origins, "the view origins")
        D = np.asarray(directions, dtype=float)
        if D.ndim != 3 or D.shape[0] != len(orig) or D.shape[2] != 3:
            raise ValidationError(f"directions must have shape (V={len(orig)}, R, 3); got "
                                  f"{D.shape}")
        if not np.isfinite(D).all():
            raise ValidationError("ray directions contain NaN or inf")
        B = np.asarray(region, dtype=float)
        if B.shape != (2, 3) or not np.isfinite(B).all() or np.any(B[1] <= B[0]):
            raise ValidationError(f"region must be [min, max] corners (2, 3) with min < max; "
                                  f"got {B.tolist() if B.size <= 6 else B.shape}")
        n_vox = np.prod(np.floor(B[1] / self.voxel_size) - np.floor(B[0] / self.voxel_size) + 1)
        if n_vox > 64e6:
            raise ValidationError(f"region spans {n_vox:.3g} voxels (> 64 million); shrink it to "
                                  f"the object's bounding box")
        if not max_range > 0:
            raise ValidationError(f"max_range must be > 0; got {max_range}")
        if opaque is None:
            box_o = B
        elif np.size(opaque) == 0:
            box_o = np.array([[1.0, 1.0, 1.0], [0.0, 0.0, 0.0]]) * 4 * self.voxel_size  # empty
        else:
            box_o = np.asarray(opaque, dtype=float)
            if box_o.shape != (2, 3) or not np.isfinite(box_o).all():
                raise ValidationError(f"opaque must be [min, max] corners (2, 3); got "
                                      f"{np.asarray(opaque).tolist()}")
        k = _kernels()
        if interest is None:
            keys = np.zeros(0, np.int64)
        else:
            ijk = self.voxel_key(interest)
            keys = np.unique(k.pack_voxels(ijk))
        return k.information_gain_views(
            self._tab_keys, self._tab_vals, self._logodds, self.voxel_size,
            np.ascontiguousarray(orig), np.ascontiguousarray(D), B[0].copy(), B[1].copy(),
            float(max_range), keys, self.l_hit, self.l_miss, self.l_min, self.l_max, self.l_occ,
            bool(free_gain), box_o[0].copy(), box_o[1].copy())

    def collision_estimate(self, points: Any, workspace: Any = None,
                           unknown: float = 0.5) -> CollisionEstimate:
        """Probability that the hand collides along a trajectory (eq. 6.15-6.16).

        ``p = 1 - prod_{s in Lambda_c} (1 - p_s)`` (eq. 6.15), evaluated as
        ``kappa = sum ln(1 - p_s)`` (eq. 6.16), over the voxels Lambda_c containing
        ``points``, each voxel counted once. What p_s is, where the thesis is silent:

        - an **occupied** voxel: its occupancy probability (eq. 6.10, 0.7 after one hit,
          up to 0.971);
        - an **unknown** voxel (never observed, also outside the observed extent): the
          prior ``unknown`` (0.5, OctoMap's), independently per voxel as eq. 6.15 is
          written. Unobserved space on the reach path is the risk safety exploration
          exists to resolve ("the robot hand collides with an unknown part of the object",
          section 6.1.4); counting it as free would make unexplored paths look safe;
        - a **known free** voxel: 0, not its probability. The map clamps a free voxel at
          ``p >= clamp_min`` (0.12) and a hand sweeps thousands of voxels, so eq. 6.15
          over the clamped probabilities would be 1 for every trajectory however well it
          was observed, while the thesis reports collision probabilities of 5e-5 to 7e-2
          after safety exploration (Table 6.1). The clamp exists to keep the map
          updatable, not as a belief that observed free space is 12 % occupied.

        The estimate carries eq. 6.15 as printed beside it (``probability_as_printed``:
        free voxels at their map probability); an episode decides with either
        (:attr:`mantra.vision.episode.ActiveVisionConfig.free_voxels`).

        The product (independent voxels) is what eq. 6.15-6.16 write; the maximum over
        voxels (perfectly correlated ones) would read 0.5 for a path with one unknown
        voxel or a thousand, and could not fall as views clear part of it.

        With these, p falls to 0 as views clear the path (unknown -> free) and is at
        least 0.5 for a path through one observed obstacle voxel (0.7 after one hit). It is 1 - 2^-n for n
        unknown voxels: ~1 until few unobserved voxels are left (the thesis calls its
        own estimate "over-sensitive"). The caller decides which points the hand sweeps
        and leaves out the planned contact region
        (:func:`mantra.vision.grasp_geometry.swept_points`).

        Parameters
        ----------
        points : array-like of shape (K, 3)
            Points the hand sweeps (its link surface samples at every step of the reach).
        workspace : array-like of shape (2, 3), optional
            ``[min, max]`` box the trajectory must stay in; default the observed extent
            of the map (:meth:`bounds`).
        unknown : float, default 0.5
            p_s of an unknown voxel.

        Raises
        ------
        ValidationError
            If a point lies outside ``workspace`` (the trajectory leaves the map).
        """
        P = as_points(points, "the trajectory points")
        if not 0.0 <= float(unknown) < 1.0:
            raise ValidationError(f"unknown (p_s of an unobserved voxel) must be in [0, 1); "
                                  f"got {unknown!r}")
        B = self.bounds() if workspace is None else np.asarray(workspace, dtype=float)
        if B.shape != (2, 3) or not np.isfinite(B).all() or np.any(B[1] <= B[0]):
            raise ValidationError(f"workspace must be [min, max] corners (2, 3) with min < "
                                  f"max; got {np.asarray(workspace).tolist()}")
        out = np.any((P < B[0]) | (P > B[1]), axis=1)
        if out.any():
            raise ValidationError(
                f"the trajectory leaves the occupancy map: {int(out.sum())} of {len(P)} points "
                f"(first {np.round(P[np.argmax(out)], 4).tolist()}) are outside "
                f"{'the observed extent' if workspace is None else 'the workspace'} "
                f"{np.round(B, 4).tolist()}; observe the reach path first or shorten it"
            )
        ijk = np.unique(self.voxel_key(P), axis=0)
        L = self.log_odds((ijk + 0.5) * self.voxel_size)
        unk = np.isnan(L)
        occ = ~unk & (np.nan_to_num(L, nan=-np.inf) >= self.l_occ)
        p = np.zeros(len(L))
        p[unk] = float(unknown)
        p[occ] = probability(L[occ])
        kappa = float(np.sum(np.log1p(-p)))  # eq. 6.16
        # as printed: the known free voxels at their (clamped) probability too
        free = ~unk & ~occ
        p_printed = p.copy()
        p_printed[free] = probability(L[free])
        kappa_printed = float(np.sum(np.log1p(-p_printed)))
        return CollisionEstimate(max(0.0, float(-np.expm1(kappa))), kappa, len(L),
                                 int(free.sum()), int(occ.sum()), int(unk.sum()),
                                 max(0.0, float(-np.expm1(kappa_printed))), kappa_printed)

    def collision_probability(self, points: Any, workspace: Any = None,
                              unknown: float = 0.5) -> tuple[float, float]:
        """``(p_collision, kappa)`` of :meth:`collision_estimate` (eq. 6.15, 6.16)."""
        e = self.collision_estimate(points, workspace, unknown)
        return e.probability, e.kappa

    # -- files ---------------------------------------------------------------------

    def _meta(self) -> dict[str, Any]:
        return {"format": FORMAT, "format_version": FORMAT_VERSION,
                "voxel_size": self.voxel_size, "prob_hit": self.prob_hit,
                "prob_miss": self.prob_miss, "clamp_min": self.clamp_min,
                "clamp_max": self.clamp_max, "occupancy_threshold": self.occupancy_threshold,
                "n_scans": self.n_scans, "block_edge": 8}

    def save(self, path: Any) -> Path:
        """Write the map to ``path`` (``.npz`` with JSON metadata; no pickle)."""
        p = Path(path)
        if p.suffix != ".npz":
            p = p.with_name(p.name + ".npz")
        return write_npz(p, {"block_keys": self._blk_keys[: self._n],
                             "logodds": self._logodds[: self._n]}, self._meta(), compressed=True)

    @classmethod
    def load(cls, path: Any) -> OccupancyMap:
        """Read a map written by :meth:`save`; :class:`ModelFileError` if unusable."""
        p = Path(path)
        arrays, meta = read_npz(p, "occupancy map", "write maps with OccupancyMap.save(path)")
        if meta.get("format") != FORMAT or not {"block_keys", "logodds"} <= set(arrays):
            raise ModelFileError(f"{str(p)!r} is not a mantra occupancy map file "
                                 f"(format {meta.get('format')!r}, arrays {sorted(arrays)})")
        keys, L = arrays["block_keys"], arrays["logodds"]
        if meta.get("format_version") != FORMAT_VERSION:
            raise ModelFileError(
                f"occupancy map file {str(p)!r} has format version "
                f"{meta.get('format_version')!r}; this mantra reads version {FORMAT_VERSION}. "
                f"Rebuild the map from its scans, or load it with the mantra that wrote it"
            )
        if (keys.dtype != np.int64 or L.dtype != np.float32 or L.ndim != 2
                or L.shape != (len(keys), 512)):
            raise ModelFileError(f"occupancy map file {str(p)!r} is corrupt: blocks "
                                 f"{keys.dtype}{keys.shape}, log-odds {L.dtype}{L.shape}")
        m = cls(meta["voxel_size"], prob_hit=meta["prob_hit"], prob_miss=meta["prob_miss"],
                clamp_min=meta["clamp_min"], clamp_max=meta["clamp_max"],
                occupancy_threshold=meta["occupancy_threshold"])
        m._blk_keys, m._logodds, m._n = keys.copy(), L.copy(), len(keys)
        size = 64
        while size < 2 * max(m._n, 1):
            size *= 2
        m._tab_keys, m._tab_vals = _kernels().build_table(m._blk_keys, m._n, size)
        m.n_scans = int(meta.get("n_scans", 0))
        return m

    def to_octomap(self) -> Any:
        """The map as an ``octomap.OcTree`` with the same log-odds (needs octomap-python)."""
        self._require_data("export to OctoMap")
        try:
            import octomap
        except ImportError:
            raise BackendError(
                "exporting to OctoMap needs octomap-python; install it with: "
                "pip install 'mantra[vision]'"
            ) from None
        tree = octomap.OcTree(self.voxel_size)
        tree.setProbHit(self.prob_hit)
        tree.setProbMiss(self.prob_miss)
        tree.setClampingThresMin(self.clamp_min)
        tree.setClampingThresMax(self.clamp_max)
        tree.setOccupancyThres(self.occupancy_threshold)
        c = self.voxel_centers("known")
        if np.abs(c).max() >= 32768 * self.voxel_size:
            raise ValidationError("the map exceeds OctoMap's key range (+-32768 voxels)")
        L = self.log_odds(c)
        # a new OctoMap node starts at log-odds 0, so one update of L sets it to L
        for val in np.unique(L):
            sel = c[L == val]
            tree.updateNodes(list(sel), float(val), True)
        tree.updateInnerOccupancy()
        return tree

    def write_octomap(self, path: Any) -> Path:
        """Export to ``.bt`` (OctoMap binary: occupied/free only) or ``.ot`` (full
        log-odds), readable by octovis and the OctoMap libraries."""
        p = Path(path)
        if p.suffix not in (".bt", ".ot"):
            raise ValidationError(f"OctoMap files end in .bt or .ot; got {str(p)!r}")
        tree = self.to_octomap()
        ok = tree.writeBinary(str(p).encode()) if p.suffix == ".bt" else tree.write(
            str(p).encode())
        if not ok:
            raise BackendError(f"octomap could not write {str(p)!r}")
        return p
