"""Benchmark ``grasp``: the runtime protocol of thesis Fig. 5.11, GMM vs KDE side by side.

The WSG 50 box demonstration is learnt with each density; on one novel object (a
cylinder, not seen in the demonstration) each method estimates its query densities
(Alg. 6, eq. 5.15), samples and ranks 200 grasps, and optimises the top 10 with 100
iterations of simulated annealing (Alg. 7, section 5.6), with the experts of eq. 5.19
(contact query, hand configuration, collision). Both run in the same process on the same
object model; the object model itself (curvature features) and the collision expert's
penetration-depth grid of the cloud are built once per object, outside the timings (as
the thesis' breakdown leaves out point-cloud processing); ``depth_grid_s`` reports the
grid's build time.

Two configurations, each timed per stage for both densities with the same repeats
(best-of-3 by total, after one warm-up): ``gmm_*`` / ``kde_*`` are the thesis protocol of
Fig. 5.11 (K_Q = 5 GMM query kernels, no contact closure), the configuration of
``configs/campaign_thesis_fig5_9.yaml``; ``default_gmm_*`` / ``default_kde_*`` are
mantra's :class:`SynthesisConfig` defaults (K_Q = 15, contact closure of the final grasps,
timed as its own stage ``contact_closure_s``). ``*_total_s`` is the whole
:func:`synthesize` call; ``*_vs_kde_speedup`` is KDE time / GMM time.

``candidates_per_s`` is the GMM pipeline's scoring throughput: product-of-experts
evaluations (200 candidates + 10 x 100 annealing proposals) per second of sampling,
ranking and optimisation. ``batch_candidates_per_s`` scores one batch of 2000 candidates;
``gmm_vs_kde_contact_query_speedup`` times the query densities alone (the contact-query
expert of eq. 5.17 on that batch), where the number of kernels makes the difference.

``online_update_hz``: depth frames processed per second by the online synthesiser (Alg. 8,
section 5.8; :mod:`mantra.grasp.online`) as the online campaign runs it
(``configs/campaign_online_20x3.yaml``, :data:`CAMPAIGN_STREAM`: 320x240 noisy depth
images, the thesis' 50-point rebuild trigger plus the 1 cm centroid-shift trigger, which
rebuilds), on a recorded stream of the mug carried across the table at 5 cm/s under one
30 Hz camera. The camera's rendering is recorded first, outside the timings (a real
camera delivers the depth image); each timed frame is back-projected to world points,
then cropped, the table removed, voxelised at 1 mm, the object model refreshed when a
trigger fires, the queue re-ranked and K_Q samples per link drawn (WSG 50).
``online_vs_30hz`` is the ratio against a 30 Hz depth camera (> 1: keeps up);
``online_<stage>_ms`` split the time per frame (``online_back_project_ms`` included).
The peer, timed identically on the same depth images, rebuilds the object model and the
query densities at every frame (``online_every_frame_hz``); ``online_trigger_speedup`` is
what the triggers buy. ``online_softhand_update_hz`` is the same pass with the Pisa/IIT
SoftHand and its box demonstration (6 links with a query density);
``online_640x480_update_hz`` the WSG 50 pass on 640x480 depth images (the episodes'
default camera, :data:`mantra.eval.online_trial.DEFAULTS`).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from mantra import registry
from mantra.bench import best_time
from mantra.eval.online_trial import ONLINE_SYNTHESIS, record_depth_stream
from mantra.geometry.object_sdf import depth_grid
from mantra.geometry.primitives import cylinder_cloud
from mantra.grasp.contact_model import as_object_model, learn
from mantra.grasp.demonstration import bundled_demo
from mantra.grasp.online import STAGES, OnlineGraspSynthesizer
from mantra.grasp.pipeline import GraspRunner
from mantra.grasp.query_density import fit_query_densities
from mantra.grasp.sampling import sample_grasps
from mantra.grasp.synthesis import ProductOfExperts, SynthesisConfig
from mantra.interfaces.expert import ExpertContext, GraspBatch


def _run_once(model, om, runner, seed):
    t: dict[str, float] = {}
    t0 = time.perf_counter()
    runner.synthesize(model, om, np.random.default_rng(seed), timings=t)
    t["total_s"] = time.perf_counter() - t0
    return t


def run(quick: bool = False) -> dict[str, float]:
    demo = bundled_demo("wsg50_box")
    hand = registry.create("hand", "wsg50", {})
    P, N = cylinder_cloud(0.03, 0.15, n=3000, rng=7)
    om = as_object_model(P, normals=N)
    n, iters = (50, 10) if quick else (200, 100)
    base = {"n_candidates": n, "keep_fraction": 10 / 200, "n_iterations": iters}
    configs = {
        "": {"gmm": SynthesisConfig(**base, query_density_params={"n_components": 5},
                                    close_to_contact=False),
             "kde": SynthesisConfig(**base, close_to_contact=False)},
        "default_": {"gmm": SynthesisConfig(**base), "kde": SynthesisConfig(**base)},
    }
    repeat = 1 if quick else 3
    out: dict[str, float] = {}
    models = {name: learn(demo, name) for name in ("gmm", "kde")}
    stages = ("query_density_s", "sampling_ranking_s", "optimisation_s", "contact_closure_s")
    for prefix, cfgs in configs.items():
        for name, model in models.items():
            # Fig. 5.11 times synthesis on the object alone: no table plane
            runner = GraspRunner(hand, density=name, synthesis=cfgs[name], table_height=None)
            _run_once(model, om, runner, 0)  # warm-up (caches, first-call costs)
            runs = [_run_once(model, om, runner, k) for k in range(repeat)]
            best = min(runs, key=lambda r: r["total_s"])
            out[f"{prefix}{name}_total_s"] = best["total_s"]
            for st in stages:
                out[f"{prefix}{name}_{st}"] = best[st]
            if name == "gmm" and prefix == "":
                out["candidates_per_s"] = best["n_evaluated"] / (
                    best["sampling_ranking_s"] + best["optimisation_s"])
        out[f"{prefix}gmm_vs_kde_speedup"] = out[f"{prefix}kde_total_s"] / out[f"{prefix}gmm_total_s"]
        for st in stages[:3]:
            out[f"{prefix}gmm_vs_kde_{st[:-2]}_speedup"] = (
                out[f"{prefix}kde_{st}"] / max(out[f"{prefix}gmm_{st}"], 1e-9))

    out["depth_grid_s"] = best_time(lambda: depth_grid(om.points, om.normals), repeat=repeat)
    # raw batched scoring throughput of the GMM product of experts (one batch of 2000)

    model = models["gmm"]
    q = fit_query_densities(model, om, 300, 0, {"n_components": 5})
    ctx = ExpertContext(hand=hand, object_model=om, query=q)
    H = sample_grasps(q, hand, 500 if quick else 2000, 0)
    poe = ProductOfExperts()
    t = best_time(lambda: poe.evaluate(GraspBatch(H.wrist_poses, H.joints), ctx),
                  repeat=repeat)
    out["batch_candidates_per_s"] = len(H) / t
    # the densities alone: contact-query expert (eq. 5.17) on the same batch, GMM vs KDE
    cq = registry.create("expert", "contact_query", {})
    batch = GraspBatch(H.wrist_poses, H.joints, H.link_poses)
    t_gmm = best_time(lambda: cq.log_value(batch, ctx), repeat=repeat)
    qk = fit_query_densities(models["kde"], om, 300, 0)
    ctx_k = ExpertContext(hand=hand, object_model=om, query=qk)
    t_kde = best_time(lambda: cq.log_value(batch, ctx_k), repeat=repeat)
    out["gmm_vs_kde_contact_query_speedup"] = t_kde / t_gmm
    out.update(online(quick))
    return out


#: the online campaign's stream and triggers (configs/campaign_online_20x3.yaml's
#: settings; tests/bench/test_online_bench.py keeps the two equal)
CAMPAIGN_STREAM: dict[str, Any] = {"image_size": [320, 240], "refresh_shift": 0.01,
                                   "shift_refresh": "rebuild", "refine_top": 0}


def online(quick: bool = False) -> dict[str, float]:
    """``online_*`` metrics (see the module doc): best of ``repeat`` passes over the stream,
    against the peer that rebuilds the object model at every frame (no trigger)."""

    class EveryFrame(OnlineGraspSynthesizer):
        def needs_rebuild(self, points: np.ndarray) -> bool:
            return True  # needs_refresh too: a rebuild at every frame

    n_frames, repeat = (4, 1) if quick else (30, 2)
    stream = {k: v for k, v in CAMPAIGN_STREAM.items() if k != "refine_top"}
    cam, frames = record_depth_stream("mug", n_frames, seed=0, direction_deg=30.0, **stream)
    cam_hd, frames_hd = record_depth_stream("mug", n_frames, seed=0, direction_deg=30.0,
                                            **{**stream, "image_size": [640, 480]})
    model = learn(bundled_demo("wsg50_box"), "gmm")
    hand = registry.create("hand", "wsg50", {})
    experts = GraspRunner(hand, table_height=0.0).expert_set()
    # never converge: every frame of the stream is processed
    cfg = SynthesisConfig(**ONLINE_SYNTHESIS, refine_top=int(CAMPAIGN_STREAM["refine_top"]),
                          stable_rounds=10 ** 6)
    proc = {"workspace_lower": [-0.2, -0.2, -0.05], "workspace_upper": [0.2, 0.2, 0.4],
            "refresh_shift": CAMPAIGN_STREAM["refresh_shift"],
            "shift_refresh": CAMPAIGN_STREAM["shift_refresh"]}

    def best_pass(cls: type, model: object = model, hand: object = hand, cam: object = cam,
                  frames: list = frames) -> tuple[float, float, OnlineGraspSynthesizer]:
        best: tuple[float, float, OnlineGraspSynthesizer] | None = None
        for k in range(repeat):
            syn = cls(model, hand, experts, cfg, proc, rng=k)
            t_bp = 0.0
            t0 = time.perf_counter()
            for f in frames:  # as an episode: the depth image to points, then the update
                t1 = time.perf_counter()
                pts = cam.back_project(f.depth, f.pose)  # type: ignore[attr-defined]
                t_bp += time.perf_counter() - t1
                syn.update(pts)
            t = time.perf_counter() - t0
            if best is None or t < best[0]:
                best = (t, t_bp, syn)
        assert best is not None
        return best

    t, t_bp, syn = best_pass(OnlineGraspSynthesizer)
    t_every, _, _ = best_pass(EveryFrame)
    # the same stream and settings with the 19-joint SoftHand (6 links with a query
    # density: 3x the samples per update of the WSG 50's 2)
    t_soft, _, _ = best_pass(OnlineGraspSynthesizer,
                             learn(bundled_demo("softhand_box"), "gmm"),
                             registry.create("hand", "softhand", {}))
    t_hd, _, _ = best_pass(OnlineGraspSynthesizer, cam=cam_hd, frames=frames_hd)
    out = {"online_update_hz": n_frames / t, "online_vs_30hz": n_frames / t / 30.0,
           "online_refreshes": float(syn.n_refreshes),
           "online_every_frame_hz": n_frames / t_every,
           "online_trigger_speedup": t_every / t,
           "online_softhand_update_hz": n_frames / t_soft,
           "online_640x480_update_hz": n_frames / t_hd,
           "online_frame_points": float(np.mean([np.isfinite(f.depth).sum() for f in frames])),
           "online_back_project_ms": 1e3 * t_bp / n_frames}
    for st in STAGES:
        out[f"online_{st}_ms"] = 1e3 * syn.timings[st] / n_frames
    return out
