"""Online grasp synthesis on a moving object (thesis section 5.8, Alg. 8).

Every depth frame is processed as in section 5.8: cropped to the workspace, the table
removed, down-sampled to 1 mm voxels (:mod:`mantra.geometry.pointcloud`). The object
model O(v, r) (curvature features, :mod:`mantra.geometry.features`) and the query
densities Q_i (Alg. 6) are rebuilt only when the cloud changed significantly: by at least
``refresh_points`` points (50, the thesis' trigger). Every update (one frame) adds
``samples_per_link`` fresh grasps per link to a fixed-size priority queue ranked by
eq. 5.21 (Alg. 8 lines 10-17); a grasp is returned once it stayed on top of the queue for
``stable_rounds`` (10) successive updates (line 20). The queue, the sampling, the scoring
and the Mode rule are the Alg. 8 core, :mod:`mantra.grasp.online_queue` (also behind
:func:`mantra.grasp.synthesize_online` on object clouds); this module feeds it frames.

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
from mantra.grasp.online_queue import OnlineSynthesizer
from mantra.grasp.synthesis import Grasp, SynthesisConfig

#: profile stages of one update (seconds), see :attr:`OnlineGraspSynthesizer.timings`
STAGES = ("crop", "table", "voxel", "features", "query", "rerank", "sample_score", "refine")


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
    shift_refresh : {"rebuild", "move"}, default "rebuild"
        What a refresh triggered by the centroid shift alone does: ``rebuild`` the model
        and the query densities and re-score the queue, as the point-count trigger
        always does; or (with ``track_motion``) ``move`` the object model and the queue
        by the planar motion estimated against the model's cloud, keeping the queue's
        scores (a new Alg. 6 fit re-ranks the queue by its Monte Carlo noise too: on the
        SoftHand a queued grasp's log L changes 2-8x on a refit of the same object).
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
    shift_refresh: Literal["rebuild", "move"] = "rebuild"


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


class OnlineGraspSynthesizer(OnlineSynthesizer):
    """Alg. 8 on a stream of raw depth frames, with the queue following the object.

    The Alg. 8 core (queue, sampling, scoring, the Mode rule, the optional annealing
    between rounds) is :class:`mantra.grasp.online_queue.OnlineSynthesizer`; this class
    adds the per-frame cloud processing, the centroid-shift refresh trigger and the
    planar motion of the queue at a refresh.

    Parameters
    ----------
    models : GraspModel or sequence of GraspModel
    hand : BaseHand or str, optional
    experts : sequence, optional
        Experts of eq. 5.19 (default: contact_query, hand_configuration, collision, support_plane).
    config : SynthesisConfig or dict, optional
        Uses ``queue_size`` (S), ``samples_per_link`` (K_Q), ``stable_rounds`` (10),
        ``refresh_points`` (50), ``refine_top`` / ``refine_iterations``,
        ``feature_radius`` and the query-density fields.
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
        super().__init__(models, hand, experts, config, rng)
        self.processing = processing if isinstance(processing, CloudProcessing) else \
            CloudProcessing(**(processing or {}))
        self.history: list[UpdateRecord] = []
        self.timings = dict.fromkeys(STAGES, 0.0)

    # -- Alg. 8 line 11: the object model, rebuilt on a significant change ----------------

    def needs_refresh(self, points: np.ndarray) -> bool:
        """Whether the processed cloud ``(M, 3)`` changed enough to refresh O(v, r): the
        thesis' 50-point rule (:meth:`needs_rebuild`), or a centroid shift of
        ``refresh_shift``."""
        return self.needs_rebuild(points) or self._shifted(points)

    def needs_rebuild(self, points: np.ndarray) -> bool:
        """Whether the refresh rebuilds O(v, r) and the Q_i (else it only moves them): the
        point-count rule, or any refresh when not moving (``shift_refresh="rebuild"`` or
        no ``track_motion``)."""
        if super().needs_refresh(points):
            return True
        p = self.processing
        return (p.shift_refresh == "rebuild" or not p.track_motion) and self._shifted(points)

    def _shifted(self, points: np.ndarray) -> bool:
        om, shift = self.object_model, self.processing.refresh_shift
        if om is None or shift is None:
            return False
        # the model's cloud where it is now (moved by move_object)
        c = se3.transform_points(self.model_pose, om.points.mean(axis=0)[None])[0]
        return bool(np.linalg.norm(points.mean(axis=0) - c) >= shift)

    def refresh(self, points: np.ndarray, rebuild: bool = True) -> None:
        """Refresh the object from the processed cloud ``(M, 3)``: rebuild O(v, r) and the
        Q_i, moving the queue with the object's motion since the last model and
        re-scoring it; or (``rebuild=False``, with ``track_motion``) only move the model
        and the queue to where the cloud is (:meth:`move_object`)."""
        prev = self.object_model
        track = self.processing.track_motion and prev is not None
        if not rebuild and track:
            t0 = time.perf_counter()
            self.move_object(estimate_planar_motion(prev.points, points))
            self.n_refreshes += 1
            self.timings["rerank"] += time.perf_counter() - t0
            return
        t0 = time.perf_counter()
        om = ObjectModel.from_points(points, radius=self.config.feature_radius)
        self.timings["features"] += time.perf_counter() - t0
        motion = None
        if track and self.queue is not None:
            t1 = time.perf_counter()
            motion = estimate_planar_motion(prev.points, om.points)
            self.timings["rerank"] += time.perf_counter() - t1
        self.set_object(om, motion)

    def align(self, points: np.ndarray) -> None:
        """Refresh on the processed cloud ``(M, 3)`` whatever the triggers say (a final
        alignment before executing), rebuilding only if :meth:`needs_rebuild`."""
        self.refresh(points, rebuild=self.needs_rebuild(points))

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
            self.refresh(P, rebuild=self.needs_rebuild(P))
        out = self.round()
        assert self.queue is not None
        self.history.append(UpdateRecord(len(self.history), len(P), refreshed, self.top_id,
                                         self.top_count, float(self.queue.scored.values[0]),
                                         P.mean(axis=0), self.queue.ids.copy(),
                                         time.perf_counter() - t0))
        return out

    def step(self, cloud: Any) -> Grasp | None:
        """A raw frame: the same as :meth:`update`."""
        return self.update(cloud)

    def rank_history(self, grasp_id: int) -> np.ndarray:
        """Rank (0 = top) of ``grasp_id`` at every update; -1 where it was not queued."""
        out = np.full(len(self.history), -1)
        for i, h in enumerate(self.history):
            k = np.flatnonzero(h.queue_ids == grasp_id)
            if len(k):
                out[i] = int(k[0])
        return out

    def run(self, clouds: Iterable[Any], max_updates: int | None = None) -> Grasp | None:
        """Feed frames until a grasp converges or the stream (or ``max_updates``) ends
        (a camera stream: the last frame is not re-used)."""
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
