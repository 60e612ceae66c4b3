"""Online grasp synthesis on a moving object (thesis section 5.8, Alg. 8).

Every depth frame is processed as in section 5.8: cropped to the workspace, the table
removed, down-sampled to 1 mm voxels (:mod:`mantra.geometry.pointcloud`). The object
model O(v, r) (curvature features, :mod:`mantra.geometry.features`) and the query
densities Q_i (Alg. 6) are rebuilt only when the cloud changed significantly: by at least
``refresh_points`` points (50, the thesis' trigger). Every update (one frame) adds
``samples_per_link`` fresh grasps per link to a fixed-size priority queue ranked by
eq. 5.21 (Alg. 8 lines 10-17); a grasp is returned once it stayed on top of the queue for
``stable_rounds`` (10) successive updates (line 20).

Beyond the thesis, two things make the queue usable on a *moving* object:

* the kept candidates move with the object: at a refresh, the rigid planar motion of the
  cloud since the last refresh (centroid shift and a yaw by point-to-point ICP on the
  table plane, from the clouds alone, no external pose estimator) is applied to the
  queued grasps before they are re-scored on the new model. Without it, every refresh
  of a moving object would leave the queue full of grasps in empty space, and the 10-update
  rule could only fire once the object stops;
* a second, optional trigger (``refresh_shift``): the thesis' point-count trigger misses a
  translation that keeps the visible area (the same number of voxels, elsewhere), so a
  centroid shift of ``refresh_shift`` metres also refreshes (``None``: thesis only).

Usage::

    syn = OnlineGraspSynthesizer(model, "wsg50", processing={"table_height": 0.0}, rng=0)
    for raw in clouds:                      # (N, 3) world-frame clouds, one per frame
        grasp = syn.update(raw)
        if grasp is not None:               # converged: execute it
            break
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from pydantic import Field
from scipy.spatial import cKDTree

from mantra.component import Params
from mantra.errors import ValidationError
from mantra.geometry import se3
from mantra.geometry.features import ObjectModel
from mantra.geometry.pointcloud import crop_box, remove_plane, validate_cloud, voxel_downsample
from mantra.grasp.query_density import QueryModel, fit_query_densities
from mantra.grasp.sampling import sample_grasps
from mantra.grasp.synthesis import (
    Grasp,
    ProductOfExperts,
    ScoredGrasps,
    SynthesisConfig,
    _close,
    _concat,
    _prepare,
    to_grasps,
)
from mantra.interfaces.expert import ExpertContext, GraspBatch

#: profile stages of one update (seconds), see :attr:`OnlineGraspSynthesizer.timings`
STAGES = ("crop", "table", "voxel", "features", "query", "rerank", "sample_score")


class CloudProcessing(Params):
    """Per-frame cloud processing of section 5.8 and the refresh rule.

    Parameters
    ----------
    workspace_lower, workspace_upper : list of 3 floats
        Axis-aligned workspace box (world frame, m); points outside are cropped.
    table_removal : {"height", "ransac"}, default "height"
        ``height``: drop points below ``table_height + table_margin`` (the table plane is
        known, as in a calibrated cell); ``ransac``: fit and drop the dominant plane
        (:func:`mantra.geometry.pointcloud.remove_plane`) in every frame.
    table_height, table_margin : float, default 0.0 and 0.005
    voxel : float, default 0.001
        Voxel size (m) of the down-sampling (1 mm in the thesis).
    min_points : int, default 50
        Fewer object points than this after processing is an error (nothing to grasp).
    refresh_shift : float or None, default 0.005
        Also refresh when the cloud's centroid moved this far (m) since the last refresh
        (``None``: only the thesis' point-count trigger).
    track_motion : bool, default True
        Move the queued grasps with the cloud's estimated planar motion at a refresh.
    """

    workspace_lower: list[float] = Field(default_factory=lambda: [-0.3, -0.3, -0.05])
    workspace_upper: list[float] = Field(default_factory=lambda: [0.3, 0.3, 0.4])
    table_removal: Literal["height", "ransac"] = "height"
    table_height: float = 0.0
    table_margin: float = Field(0.005, ge=0)
    voxel: float = Field(0.001, gt=0)
    min_points: int = Field(50, ge=3)
    refresh_shift: float | None = Field(0.005, gt=0)
    track_motion: bool = True


def process_cloud(points: Any, params: CloudProcessing,
                  timings: dict[str, float] | None = None) -> np.ndarray:
    """Crop, table removal and 1 mm voxel down-sampling of one raw frame (section 5.8).

    Parameters
    ----------
    points : array of shape (N, 3)
        World-frame cloud of one depth frame.
    params : CloudProcessing
    timings : dict, optional
        ``crop``, ``table`` and ``voxel`` seconds are added to it.

    Returns
    -------
    array of shape (M, 3)
        The object's points; fewer than ``params.min_points`` raises ValidationError.
    """
    t0 = time.perf_counter()
    P = validate_cloud(points, what="depth frame")
    P = P[crop_box(P, params.workspace_lower, params.workspace_upper)]
    t1 = time.perf_counter()
    if params.table_removal == "height":
        P = P[P[:, 2] >= params.table_height + params.table_margin]
    elif len(P) >= 3:
        P = P[remove_plane(P, threshold=params.table_margin, rng=0)]
    t2 = time.perf_counter()
    if len(P) < params.min_points:
        raise ValidationError(
            f"the depth frame has {len(P)} object points after cropping to the workspace "
            f"{params.workspace_lower}..{params.workspace_upper} and removing the table "
            f"(need >= {params.min_points}); is the object in view and the workspace right?")
    P = voxel_downsample(P, params.voxel)[0]
    if timings is not None:
        for k, v in (("crop", t1 - t0), ("table", t2 - t1), ("voxel", time.perf_counter() - t2)):
            timings[k] = timings.get(k, 0.0) + v
    return P


def estimate_planar_motion(source: np.ndarray, target: np.ndarray, n_iter: int = 15,
                           max_points: int = 600) -> np.ndarray:
    """Rigid motion on the table plane taking cloud ``source`` onto ``target``.

    Centroid alignment, then point-to-point ICP restricted to a yaw about z and an
    xy-translation (the object slides on the table), on at most ``max_points`` points.

    Parameters
    ----------
    source, target : arrays of shape (N, 3) and (M, 3)

    Returns
    -------
    array of shape (7,)
        World-frame pose ``T`` with ``target ~ T * source``.
    """
    g = np.random.default_rng(0)
    S = source if len(source) <= max_points else source[g.choice(len(source), max_points, False)]
    D = target if len(target) <= max_points else target[g.choice(len(target), max_points, False)]
    tree = cKDTree(D[:, :2])
    cs, cd = S[:, :2].mean(axis=0), D[:, :2].mean(axis=0)
    yaw, t = 0.0, cd - cs
    for _ in range(n_iter):
        c, s = np.cos(yaw), np.sin(yaw)
        R = np.array([[c, -s], [s, c]])
        X = (S[:, :2] - cs) @ R.T + cs + t
        d, j = tree.query(X)
        keep = d <= max(np.median(d) * 3.0, 1e-4)  # reject the parts only one view sees
        A, B = S[keep, :2], D[j[keep], :2]
        ca, cb = A.mean(axis=0), B.mean(axis=0)
        H = (A - ca).T @ (B - cb)  # 2-D Kabsch
        yaw = float(np.arctan2(H[0, 1] - H[1, 0], H[0, 0] + H[1, 1]))
        c, s = np.cos(yaw), np.sin(yaw)
        R = np.array([[c, -s], [s, c]])
        t = cb - (ca - cs) @ R.T - cs
    # x -> R (x - cs) + cs + t, as a pose
    p = np.zeros(3)
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s], [s, c]])
    p[:2] = cs + t - R @ cs
    return np.array([p[0], p[1], 0.0, 0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])


@dataclass
class UpdateRecord:
    """What one update did: cloud size, refresh, the queue's top and its ids (best first)."""

    update: int
    n_points: int
    refreshed: bool
    top_id: int
    top_count: int
    top_log_value: float
    centroid: np.ndarray
    queue_ids: np.ndarray
    seconds: float


@dataclass
class _Queue:
    scored: ScoredGrasps
    ids: np.ndarray
    model: np.ndarray


class OnlineGraspSynthesizer:
    """Alg. 8 on a stream of raw depth frames, with the queue following the object.

    Parameters
    ----------
    models : GraspModel or sequence of GraspModel
    hand : BaseHand or str, optional
    experts : sequence, optional
        Experts of eq. 5.19 (default: contact_query, hand_configuration, collision).
    config : SynthesisConfig or dict, optional
        Uses ``queue_size`` (S), ``samples_per_link`` (K_Q), ``stable_rounds`` (10),
        ``refresh_points`` (50), ``feature_radius`` and the query-density fields.
    processing : CloudProcessing or dict, optional
    rng : Generator or int, optional

    Attributes
    ----------
    history : list of UpdateRecord
    n_refreshes : int
    timings : dict of str to float
        Seconds spent per stage (:data:`STAGES`) over all updates.
    """

    def __init__(self, models: Any, hand: Any = None, experts: Any = None,
                 config: SynthesisConfig | dict[str, Any] | None = None,
                 processing: CloudProcessing | dict[str, Any] | None = None,
                 rng: Any = None) -> None:
        self.config = config if isinstance(config, SynthesisConfig) else SynthesisConfig(
            **(config or {}))
        self.processing = processing if isinstance(processing, CloudProcessing) else \
            CloudProcessing(**(processing or {}))
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.models, self.hand = _prepare(models, hand)
        self.poe = ProductOfExperts(experts)
        self.object_model: ObjectModel | None = None
        self.queries: list[QueryModel] = []
        self.queue: _Queue | None = None
        self.history: list[UpdateRecord] = []
        self.n_refreshes = 0
        self.timings = dict.fromkeys(STAGES, 0.0)
        self._next_id = 0
        self._top_id = -1
        self.top_count = 0

    # -- Alg. 8 line 11: the object model, rebuilt on a significant change ----------------

    def needs_refresh(self, points: np.ndarray) -> bool:
        """Whether the processed cloud ``(M, 3)`` changed enough to rebuild O(v, r)."""
        om = self.object_model
        if om is None:
            return True
        # section 5.8: "differ by at least 50 points" -- compared with the cloud the
        # model was built from (not the previous frame: a slow change of a few points
        # per frame would otherwise never trigger)
        if abs(len(points) - len(om.points)) >= self.config.refresh_points:
            return True
        shift = self.processing.refresh_shift
        return shift is not None and bool(
            np.linalg.norm(points.mean(axis=0) - om.points.mean(axis=0)) >= shift)

    def refresh(self, points: np.ndarray) -> None:
        """Rebuild O(v, r) and the Q_i from the processed cloud ``(M, 3)``; move the queue
        with the object's motion since the last refresh and re-score it."""
        cfg = self.config
        t0 = time.perf_counter()
        om = ObjectModel.from_points(points, radius=cfg.feature_radius)
        t1 = time.perf_counter()
        queries = [fit_query_densities(m, om, cfg.n_query_samples, self.rng,
                                       cfg.query_density_params, cfg.feature_resolution,
                                       cfg.query_density) for m in self.models]
        t2 = time.perf_counter()
        prev, self.object_model, self.queries = self.object_model, om, queries
        self.n_refreshes += 1
        if self.queue is not None and len(self.queue.ids):
            g = self.queue.scored.grasps
            W = g.wrist_poses
            if self.processing.track_motion and prev is not None:
                T = estimate_planar_motion(prev.points, om.points)
                W = se3.compose(np.broadcast_to(T, W.shape), W)
            moved = GraspBatch(W, g.joints)
            vals = np.empty(len(self.queue.ids))
            per: dict[str, np.ndarray] = {}
            for mi in range(len(self.models)):
                sel = np.flatnonzero(self.queue.model == mi)
                if len(sel):
                    v, p = self.poe.evaluate(moved.subset(sel), self._context(mi))
                    vals[sel] = v
                    for k, x in p.items():
                        per.setdefault(k, np.full(len(vals), -np.inf))[sel] = x
            self.queue.scored = ScoredGrasps(moved, vals, per)
        self.timings["features"] += t1 - t0
        self.timings["query"] += t2 - t1
        self.timings["rerank"] += time.perf_counter() - t2

    def _context(self, mi: int) -> ExpertContext:
        return ExpertContext(hand=self.hand, object_model=self.object_model,
                             query=self.queries[mi])

    # -- one update (one frame) ----------------------------------------------------------

    def update(self, cloud: Any) -> Grasp | None:
        """Process one raw frame ``(N, 3)`` and run one round of Alg. 8 (lines 10-19).

        Returns the top grasp once it stayed on top for ``stable_rounds`` successive
        updates (line 20), else ``None``.
        """
        # Alg. 8 acquires a cloud inside the loop over the links (line 11); we take one
        # frame per update and sample every link against it, so one update is one camera
        # frame and one full round over the links: the top is checked once per round, as
        # line 19 does, and a frame is never shared by only some of the links
        t0 = time.perf_counter()
        P = process_cloud(cloud, self.processing, self.timings)
        refreshed = self.needs_refresh(P)
        if refreshed:
            self.refresh(P)
        t1 = time.perf_counter()
        cfg = self.config
        batches, ids, models = [], [], []
        if self.queue is not None:
            batches.append(self.queue.scored)
            ids.append(self.queue.ids)
            models.append(self.queue.model)
        for mi, q in enumerate(self.queries):
            ctx = self._context(mi)
            for ln in q.links:  # lines 10-17: K_Q samples anchored on each link
                H = sample_grasps(q, self.hand, cfg.samples_per_link, self.rng, link=ln)
                v, per = self.poe.evaluate(H, ctx)
                batches.append(ScoredGrasps(GraspBatch(H.wrist_poses, H.joints), v, per))
                ids.append(self._next_id + np.arange(len(v)))
                self._next_id += len(v)
                models.append(np.full(len(v), mi))
        allb = _concat(batches)
        all_ids, all_m = np.concatenate(ids), np.concatenate(models)
        # fixed-size priority queue (line 16): the S best; stable sort keeps the older
        # grasp on top among equals, so ties do not reset the stability count
        order = np.argsort(-allb.values, kind="stable")[: cfg.queue_size]
        self.queue = _Queue(allb.subset(order), all_ids[order], all_m[order])
        top, top_v = int(self.queue.ids[0]), float(self.queue.scored.values[0])
        # line 20: Mode(h*) >= 10. The text (5.3.2, 5.8) says *successive* rounds on top,
        # so the count restarts whenever another grasp takes the top; a rejected
        # (-inf) top never counts
        if np.isfinite(top_v):
            self.top_count = self.top_count + 1 if top == self._top_id else 1
        else:
            self.top_count = 0
        self._top_id = top
        self.timings["sample_score"] += time.perf_counter() - t1
        self.history.append(UpdateRecord(len(self.history), len(P), refreshed, top,
                                         self.top_count, top_v, P.mean(axis=0),
                                         self.queue.ids.copy(), time.perf_counter() - t0))
        if self.top_count >= cfg.stable_rounds:
            return self.best()
        return None

    def best(self) -> Grasp:
        """The grasp on top of the queue, closed onto the object (as offline synthesis)."""
        if self.queue is None:
            raise ValidationError("no update has run yet; call update(cloud) first")
        mi = int(self.queue.model[0])
        top = self.queue.scored.subset(np.arange(1))
        if self.config.close_to_contact and np.isfinite(top.values[0]):
            top = _close(top, self.poe, self._context(mi), self.config)
        return to_grasps(top, self.queries[mi], self.hand, self.config, mi)[0]

    @property
    def top_id(self) -> int:
        """Id of the grasp on top of the queue (-1 before the first update)."""
        return self._top_id

    def pose_of(self, grasp_id: int) -> np.ndarray | None:
        """Current wrist pose ``(7,)`` of a queued grasp, or ``None`` if it left the queue."""
        if self.queue is None:
            return None
        k = np.flatnonzero(self.queue.ids == grasp_id)
        return self.queue.scored.grasps.wrist_poses[k[0]].copy() if len(k) else None

    def rank_history(self, grasp_id: int) -> np.ndarray:
        """Rank (0 = top) of ``grasp_id`` at every update; -1 where it was not queued."""
        out = np.full(len(self.history), -1)
        for i, h in enumerate(self.history):
            k = np.flatnonzero(h.queue_ids == grasp_id)
            if len(k):
                out[i] = int(k[0])
        return out

    def run(self, clouds: Iterable[Any], max_updates: int | None = None) -> Grasp | None:
        """Feed frames until a grasp converges or the stream (or ``max_updates``) ends."""
        n = 0
        for cloud in clouds:
            g = self.update(cloud)
            n += 1
            if g is not None:
                return g
            if max_updates is not None and n >= max_updates:
                break
        if n == 0:
            raise ValidationError("the cloud stream is empty: no depth frame to synthesise "
                                  "grasps from; pass an iterable of (N, 3) clouds")
        return None


@dataclass
class OnlineProfile:
    """Throughput of the online synthesiser on a recorded stream (see ``bench grasp``)."""

    n_frames: int
    seconds: float
    n_refreshes: int
    stages: dict[str, float] = field(default_factory=dict)

    @property
    def hz(self) -> float:
        return self.n_frames / self.seconds if self.seconds > 0 else float("inf")
