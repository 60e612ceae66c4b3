"""Simultaneous grasp generation and optimisation (thesis section 5.3.2, Alg. 8): the core.

One priority queue of fixed size ``S`` (``queue_size``) ranked by ``log L(h)`` of
eq. 5.21. Every round adds ``K_Q`` (``samples_per_link``) fresh grasps anchored on each
link with a query density Q_i (lines 10-17); the grasp that stayed on top for
``stable_rounds`` (10) successive rounds is returned (lines 19-20). The object model
O(v, r) and the Q_i are rebuilt only when the cloud changed by at least
``refresh_points`` (50) points (line 11, "for reducing the computational load"); the
queued grasps are then re-scored on the new model (their old scores are stale), after
being moved with the object's motion when the caller knows it. Beyond the thesis, a
rigid motion of the object alone can also just move the model and the queue
(:meth:`OnlineSynthesizer.move_object`): the queue is kept in the model's frame and its
scores stay valid, where a rebuilt model would re-rank it by the Monte Carlo noise of a
new Alg. 6 fit as much as by the change of the object.

Beyond the thesis, optionally (``refine_top`` > 0): ``refine_iterations`` steps of the
simulated annealing of Alg. 7 (:func:`mantra.grasp.synthesis.simulated_annealing`) on the
``refine_top`` best queued grasps between rounds. A refined grasp keeps its id (the same
hypothesis, improved), so the Mode rule of line 20 still counts the rounds a hypothesis
has stayed on top. Alg. 8 only samples; for the 19-joint SoftHand on a static mug (one
view) 30 rounds of 60 samples reach log L ~ -1280 (mean of 3 seeds), 5 x 3 annealing steps
per round ~ -840, offline Alg. 7 on the same cloud -670. It is off by default: in
simulated episodes (6 objects x 3 seeds, carried 6 cm) it did not raise how often the
SoftHand lifts the object (6/18 with, 7/18 without). Mind that a refined top improves
every round, so new samples rarely dethrone it and the Mode rule tends to fire on an
early hypothesis (10 rounds after it first topped the queue).

This module is the one implementation of Alg. 8; two entry points use it:

* :class:`OnlineSynthesizer` / :func:`synthesize_online` on object clouds (arrays,
  ``(points, normals)`` or object models), refreshing on the thesis' point-count rule;
* :class:`mantra.grasp.online.OnlineGraspSynthesizer` on raw depth frames: cropping,
  table removal, 1 mm voxels, a centroid-shift refresh trigger and the queue moved with
  the object's estimated planar motion, over :meth:`OnlineSynthesizer.set_object` and
  :meth:`OnlineSynthesizer.round`.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from mantra.errors import ValidationError
from mantra.geometry import se3
from mantra.grasp.contact_model import as_object_model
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
    pregrasps,
    simulated_annealing,
    to_grasps,
)
from mantra.interfaces.expert import ExpertContext, GraspBatch

#: seconds per stage of the core, see :attr:`OnlineSynthesizer.timings`
CORE_STAGES = ("query", "rerank", "sample_score", "refine")


@dataclass
class GraspQueue:
    """The priority queue P of Alg. 8, best first.

    Attributes
    ----------
    scored : ScoredGrasps
        ``B <= S`` grasps with their total and per-expert log-values.
    ids : array of shape (B,)
        Unique grasp ids (line 7: Mode counts rounds on top per id).
    model : array of shape (B,)
        Index of the grasp model (demonstration) each grasp was sampled from.
    """

    scored: ScoredGrasps
    ids: np.ndarray
    model: np.ndarray


def _cloud_points(cloud: Any) -> np.ndarray:
    """The ``(N, 3)`` points of anything :func:`as_object_model` takes (not files)."""
    if hasattr(cloud, "points"):
        return np.asarray(cloud.points)
    return np.asarray(cloud[0] if isinstance(cloud, tuple) else cloud)


class OnlineSynthesizer:
    """Alg. 8 over a stream of object clouds; the core of every online synthesiser.

    Call :meth:`step` with each new object cloud (or :meth:`run` with an iterable of
    them). Subclasses feeding other data (raw depth frames) call :meth:`set_object` when
    their object model changes and :meth:`round` once per update.

    Parameters
    ----------
    models : GraspModel or sequence of GraspModel
    hand : BaseHand or str, optional
        Default: the models' hand from the registry.
    experts : sequence, optional
        Experts of eq. 5.19 (default: contact_query, hand_configuration, collision, support_plane).
    config : SynthesisConfig or dict, optional
        Uses ``queue_size`` (S), ``samples_per_link`` (K_Q), ``stable_rounds`` (10),
        ``refresh_points`` (50), ``refine_top`` / ``refine_iterations`` (the annealing
        between rounds, beyond the thesis), ``max_rounds``, ``feature_radius``, the
        annealing steps and the query-density fields.
    rng : Generator or int, optional
        Same seed and clouds, same grasps.

    Attributes
    ----------
    object_model : ObjectModel or None
    queries : list of QueryModel, one per grasp model
    queue : GraspQueue or None
    rounds, n_refreshes, top_count : int
    timings : dict of str to float
        Seconds spent per stage (:data:`CORE_STAGES`, plus ``features`` in :meth:`step`).
    """

    def __init__(self, models: Any, hand: Any = None, experts: Any = None,
                 config: SynthesisConfig | dict[str, Any] | None = None,
                 rng: Any = None) -> None:
        self.config = config if isinstance(config, SynthesisConfig) else SynthesisConfig(
            **(config or {}))
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.models, self.hand = _prepare(models, hand)
        self.poe = ProductOfExperts(experts)
        self.object_model: Any = None
        self.queries: list[QueryModel] = []
        self.queue: GraspQueue | None = None
        self.rounds = 0
        self.n_refreshes = 0
        self.top_count = 0
        self.timings = dict.fromkeys(("features", *CORE_STAGES), 0.0)
        self._next_id = 0
        self._top_id = -1
        # world pose of the object relative to where its current model was built
        # (move_object): the queue is kept in the model's frame
        self.model_pose = se3.identity()

    # -- line 11: the object model, rebuilt on a significant change ---------------------

    def needs_refresh(self, points: np.ndarray) -> bool:
        """Whether a cloud ``(M, 3)`` changed enough to rebuild O(v, r): by at least
        ``refresh_points`` points against the cloud the current model was built from
        (not the previous cloud: a slow change of a few points per frame would
        otherwise never trigger)."""
        om = self.object_model
        return om is None or abs(len(points) - len(om.points)) >= self.config.refresh_points

    def set_object(self, object_model: Any, motion: np.ndarray | None = None) -> None:
        """Use a new object model (built in the world frame): rebuild the query
        densities, move the queued grasps by ``motion`` and re-score them on it.

        ``motion`` is the world-frame pose ``(7,)`` taking the previous model's cloud onto
        the new one; ``None``: the grasps stay where they are in the world (at the pose
        :meth:`move_object` last gave the previous model).
        """
        cfg = self.config
        t0 = time.perf_counter()
        self.object_model = object_model
        self.queries = [fit_query_densities(m, object_model, cfg.n_query_samples, self.rng,
                                            cfg.query_density_params, cfg.feature_resolution,
                                            cfg.query_density, cfg.query_frame)
                        for m in self.models]
        self.n_refreshes += 1
        t1 = time.perf_counter()
        q = self.queue
        T = self.model_pose if motion is None else np.asarray(motion, dtype=float)
        self.model_pose = se3.identity()
        if q is not None and len(q.ids):
            g = q.scored.grasps
            q.scored = self._score_by_model(GraspBatch(self._moved(T, g.wrist_poses),
                                                       g.joints), q.model)
            self._sort_queue()
        self.timings["query"] += t1 - t0
        self.timings["rerank"] += time.perf_counter() - t1

    def move_object(self, pose: np.ndarray) -> None:
        """The object moved rigidly: it now stands at world pose ``pose`` ``(7,)`` relative
        to where its current model was built. The model and the queued grasps move with
        it; their scores stay valid (the experts are invariant to a rigid motion of
        object and hand together, a yaw about z and a slide keeping the table), so
        nothing is re-scored and no query density is refitted (beyond the thesis)."""
        if self.object_model is None:
            raise ValidationError("no object model to move: call step(cloud) or "
                                  "set_object(object_model) first")
        self.model_pose = np.asarray(pose, dtype=float).reshape(7).copy()

    @staticmethod
    def _moved(T: np.ndarray, W: np.ndarray) -> np.ndarray:
        return W if np.allclose(T, se3.identity()) else se3.compose(
            np.broadcast_to(T, W.shape), W)

    def _context(self, mi: int) -> ExpertContext:
        return ExpertContext(hand=self.hand, object_model=self.object_model,
                             query=self.queries[mi])

    def _score_by_model(self, grasps: GraspBatch, model: np.ndarray) -> ScoredGrasps:
        """Eq. 5.21 for grasps of several grasp models (each on its own query)."""
        vals = np.full(len(grasps), -np.inf)
        per: dict[str, np.ndarray] = {}
        for mi in range(len(self.models)):
            sel = np.flatnonzero(model == mi)
            if len(sel):
                v, p = self.poe.evaluate(grasps.subset(sel), self._context(mi))
                vals[sel] = v
                for k, x in p.items():
                    per.setdefault(k, np.full(len(vals), -np.inf))[sel] = x
        return ScoredGrasps(GraspBatch(grasps.wrist_poses, grasps.joints), vals, per)

    def _sort_queue(self) -> None:
        # stable sort: the older grasp stays on top among equals, so ties do not reset
        # the Mode count; the queue keeps the S best (line 16)
        q = self.queue
        assert q is not None
        order = np.argsort(-q.scored.values, kind="stable")[: self.config.queue_size]
        self.queue = GraspQueue(q.scored.subset(order), q.ids[order], q.model[order])

    # -- lines 10-19: one round ----------------------------------------------------------

    def round(self) -> Grasp | None:
        """One round of Alg. 8 on the current object model (lines 10-19).

        Returns the top grasp once it stayed on top for ``stable_rounds`` successive
        rounds (line 20), else ``None``.
        """
        if self.object_model is None:
            raise ValidationError("no object model yet: call step(cloud) or "
                                  "set_object(object_model) before round()")
        cfg = self.config
        t0 = time.perf_counter()
        batches, ids, models = [], [], []
        if self.queue is not None:
            batches.append(self.queue.scored)
            ids.append(self.queue.ids)
            models.append(self.queue.model)
        for mi, q in enumerate(self.queries):
            # lines 10-17: K_Q samples anchored on each link, scored in one batch
            H = sample_grasps(q, self.hand, cfg.samples_per_link, self.rng, per_link=True)
            ctx = self._context(mi)
            # repairable samples moved, as offline, only when asked: it measured worse here
            G = self.poe.project(H, ctx) if cfg.online_project_samples else H
            v, per = self.poe.evaluate(G, ctx)
            batches.append(ScoredGrasps(GraspBatch(G.wrist_poses, G.joints), v, per))
            ids.append(self._next_id + np.arange(len(v)))
            self._next_id += len(v)
            models.append(np.full(len(v), mi))
        self.queue = GraspQueue(_concat(batches), np.concatenate(ids), np.concatenate(models))
        self._sort_queue()
        t1 = time.perf_counter()
        if cfg.refine_top > 0 and cfg.refine_iterations > 0:
            self._refine()
        self.timings["sample_score"] += t1 - t0
        self.timings["refine"] += time.perf_counter() - t1
        self.rounds += 1
        assert self.queue is not None
        top, top_v = int(self.queue.ids[0]), float(self.queue.scored.values[0])
        # line 20: Mode(h*) >= 10. The text (5.3.2, 5.8) says *successive* rounds on top,
        # so the count restarts whenever another grasp takes the top; a rejected (-inf)
        # top never counts
        if np.isfinite(top_v):
            self.top_count = self.top_count + 1 if top == self._top_id else 1
        else:
            self.top_count = 0
        self._top_id = top
        return self.best() if self.top_count >= cfg.stable_rounds else None

    def _refine(self) -> None:
        """Anneal the ``refine_top`` best finite grasps for ``refine_iterations`` steps
        (beyond the thesis, see the module doc); each keeps the best state it visited,
        so no score decreases."""
        cfg = self.config
        q = self.queue
        assert q is not None
        top = np.arange(min(cfg.refine_top, len(q.ids)))
        top = top[np.isfinite(q.scored.values[top])]
        if not len(top):
            return
        for mi in np.unique(q.model[top]):
            sel = top[q.model[top] == mi]
            out = simulated_annealing(q.scored.subset(sel), self.poe, self._context(int(mi)),
                                      cfg, self.rng, n_iterations=cfg.refine_iterations)
            q.scored.grasps.wrist_poses[sel] = out.grasps.wrist_poses
            q.scored.grasps.joints[sel] = out.grasps.joints
            q.scored.values[sel] = out.values
            for k, v in out.per_expert.items():
                q.scored.per_expert[k][sel] = v
        self._sort_queue()

    def best(self) -> Grasp:
        """The grasp on top of the queue, closed onto the object (as offline synthesis)."""
        if self.queue is None:
            raise ValidationError("no round has run yet (no update, no step): call "
                                  "update(frame) or step(cloud) first")
        return self.grasp(int(self.queue.ids[0]))

    def grasp(self, grasp_id: int) -> Grasp:
        """Queued grasp ``grasp_id`` as it is now (moved and re-scored with the object
        model), closed onto the object (as offline synthesis)."""
        if self.queue is None:
            raise ValidationError("no round has run yet (no update, no step): call "
                                  "update(frame) or step(cloud) first")
        k = np.flatnonzero(self.queue.ids == grasp_id)
        if not len(k):
            raise ValidationError(f"grasp #{grasp_id} is not in the queue (it holds "
                                  f"{len(self.queue.ids)} grasps); top_id names the top one")
        mi = int(self.queue.model[k[0]])
        g = self.queue.scored.subset(k[:1])
        if self.config.close_to_contact and np.isfinite(g.values[0]):
            g = _close(g, self.poe, self._context(mi), self.config)
        # the pre-grasp hand chosen where the experts scored the grasp (the model's frame)
        pre = pregrasps(self.poe, g.grasps, self._context(mi))
        # from the model's frame to where the object is now
        g = ScoredGrasps(GraspBatch(self._moved(self.model_pose, g.grasps.wrist_poses),
                                    g.grasps.joints), g.values, g.per_expert)
        return to_grasps(g, self.queries[mi], self.hand, self.config, mi, pre)[0]

    @property
    def top_id(self) -> int:
        """Id of the grasp on top of the queue (-1 before the first round)."""
        return self._top_id

    def pose_of(self, grasp_id: int) -> np.ndarray | None:
        """Current wrist pose ``(7,)`` of a queued grasp, or ``None`` if it left the queue."""
        if self.queue is None:
            return None
        k = np.flatnonzero(self.queue.ids == grasp_id)
        if not len(k):
            return None
        return self._moved(self.model_pose, self.queue.scored.grasps.wrist_poses[k[:1]])[0].copy()

    # -- the object-cloud entry point ----------------------------------------------------

    def step(self, cloud: Any) -> Grasp | None:
        """One round on an object cloud (array ``(N, 3)``, ``(points, normals)`` or an
        object model): rebuild the object model if :meth:`needs_refresh`, then
        :meth:`round`."""
        if self.object_model is None or self.needs_refresh(_cloud_points(cloud)):
            t0 = time.perf_counter()
            om = as_object_model(cloud, radius=self.config.feature_radius)
            self.timings["features"] += time.perf_counter() - t0
            self.set_object(om)
        return self.round()

    def run(self, clouds: Iterable[Any]) -> Grasp | None:
        """Feed clouds until a grasp converges (line 20) or ``max_rounds``; the last
        cloud is re-used when the stream ends early (a static scene: pass ``[cloud]``)."""
        last = None
        it = iter(clouds)
        for _ in range(self.config.max_rounds):
            try:
                last = next(it)
            except StopIteration:
                if last is None:
                    raise ValidationError("the cloud stream is empty: pass an iterable of "
                                          "object clouds") from None
            out = self.step(last)
            if out is not None:
                return out
        return None


def synthesize_online(models: Any, clouds: Iterable[Any], hand: Any = None, experts: Any = None,
                      config: SynthesisConfig | dict[str, Any] | None = None,
                      rng: Any = None) -> Grasp | None:
    """Alg. 8 on a stream of object clouds: the converged grasp, or ``None`` after
    ``max_rounds`` (see :class:`OnlineSynthesizer`)."""
    return OnlineSynthesizer(models, hand, experts, config, rng).run(clouds)
