"""The active-vision grasping trial of chapter 6 (Alg. 13, Table 6.1) and its pictures.

Methods are view-selection strategies (``strategy: nbv | random | full``); the campaign's
``settings`` are :class:`mantra.vision.episode.ActiveVisionConfig` fields (hand,
thresholds, camera...). ``random`` takes as many views per phase as the ``nbv`` episode
of the same object and seed (section 6.2.1): that episode's plan is run first (without
executing its grasp) unless ``views_per_phase`` is given, and cached per process;
``nbv_plan`` sets what that plan runs with over the episode's settings (an ungated
baseline, ``min_link_contacts: 0``, copying the views of the gated nbv:
``nbv_plan: {min_link_contacts: 20}``).

Metrics (Table 6.1 plus timings): ``views_phase1``, ``views_phase2``, ``grasp_views``
(views fused when the executed grasp was planned), ``collision_probability``, ``safe``,
``cycles``, ``wall_phase1_s``, ``wall_phase2_s``, ``wall_execution_s`` (wall time per phase)
and the stage times ``time_<phase>_<stage>_s`` of the runtime breakdown. With an arm
(setting ``arm``), also ``swept_arm`` (voxels of Lambda_c the arm sweeps),
``swept_outside`` (swept voxels left out of eq. 6.15, ``arm_clip``), ``arm_waypoints``,
``arm_unreachable_plans``, the executed joint trajectory (``arm_q``, ``arm_q_lift``) and
what the arm hit on the way (``arm_contacts_object``, ``arm_contacts_table``,
``object_moved_reach``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError as PydanticValidationError

from mantra.component import format_pydantic_errors
from mantra.errors import ValidationError
from mantra.grasp.execution import execution_metrics
from mantra.vision.episode import ActiveVisionConfig, Episode, run_episode

_COUNTS: dict[str, list[tuple[int, int]]] = {}

#: Table 6.1's columns and the wall time per phase
TABLE_METRICS = ("views_phase1", "views_phase2", "grasp_views", "collision_probability",
                 "wall_phase1_s", "wall_phase2_s", "wall_execution_s")
#: what the campaign report's "Trial metrics" table shows (mean per method and condition)
REPORT_METRICS = ("views_phase1", "views_phase2", "grasp_views", "collision_probability",
                  "safe", "cycles", "wall_phase1_s", "wall_phase2_s", "wall_execution_s")


def episode_config(settings: dict[str, Any], **override: Any) -> ActiveVisionConfig:
    """The episode config of a trial: ``settings`` with ``override`` on top."""
    try:
        return ActiveVisionConfig(**{**settings, **override})
    except PydanticValidationError as exc:
        raise ValidationError("invalid active_grasp settings: "
                              + "; ".join(format_pydantic_errors(exc))) from None


def nbv_view_counts(object_id: str, cfg: ActiveVisionConfig, seed: int,
                    manifest: str | None = None) -> list[tuple[int, int]]:
    """Views per phase and cycle of the ``nbv`` plan of this object and seed (cached)."""
    nbv = cfg.model_copy(update={"strategy": "nbv", "views_per_phase": None})
    key = json.dumps([object_id, seed, manifest, nbv.model_dump(mode="json")], sort_keys=True)
    if key not in _COUNTS:
        ep = run_episode(object_id, nbv, seed=seed, manifest=manifest, execute=False)
        _COUNTS[key] = ep.plan.views_per_phase()
    return _COUNTS[key]


def run_active_episode(object_id: str, cfg: ActiveVisionConfig, *, seed: int = 0,
                       manifest: str | None = None, on_event: Any = None) -> Episode:
    """One episode; ``random`` without view counts first plans the ``nbv`` episode."""
    if cfg.strategy == "random" and cfg.views_per_phase is None:
        plan = episode_config(cfg.model_dump(), **cfg.nbv_plan) if cfg.nbv_plan else cfg
        counts = nbv_view_counts(object_id, plan, seed, manifest)
        if not counts or all(a == 0 for a, _ in counts):
            raise ValidationError(f"the nbv plan of {object_id!r} took no views to copy")
        cfg = cfg.model_copy(update={"views_per_phase": counts})
    return run_episode(object_id, cfg, seed=seed, manifest=manifest, on_event=on_event)


def active_grasp_trial(task: Any) -> dict[str, Any]:
    """Campaign trial function (``trial: active_grasp``): method params ``strategy`` (and
    any episode setting), the campaign's settings: :class:`ActiveVisionConfig` fields."""
    cfg = episode_config(task.settings, **task.method, **task.condition)
    ep = run_active_episode(task.key.object, cfg, seed=task.seed,
                            manifest=getattr(task, "manifest", None))
    m = ep.metrics()
    metrics: dict[str, Any] = {k: v for k, v in m.items()
                               if k.startswith(("time_", "wall_")) or k in TABLE_METRICS
                               or k in ("views_total", "cycles", "views", "views_per_phase",
                                        "cycle_collision_probabilities", "safe",
                                        "grasps_without_contacts", "swept_voxels",
                                        "swept_free", "swept_occupied", "swept_unknown",
                                        "collision_probability_cleared",
                                        "collision_probability_as_printed", "swept_arm",
                                        "swept_outside", "arm_waypoints",
                                        "arm_unreachable_plans")}
    metrics.update({k: float(v) for k, v in m.items()
                    if k in TABLE_METRICS and isinstance(v, (int, float))})
    metrics.update(execution_metrics(ep.execution))
    if ep.plan.chosen is not None:
        metrics["wrist_pose"] = [float(x) for x in ep.plan.chosen.grasp.wrist_pose]
    metrics.update({k: v for k, v in ep.executed.items()})
    metrics["reason"] = ep.reason
    return {"success": ep.success, "metrics": metrics}


def validate_active_task(task: Any) -> None:
    """The campaign's check before anything runs (:func:`mantra.eval.campaign.validate_tasks`):
    the episode settings of ``task``'s method and condition over the campaign's
    (:func:`episode_config`: unknown settings, bad values, unknown experts)."""
    episode_config(task.settings, **task.method, **task.condition)


active_grasp_trial.validate = validate_active_task  # type: ignore[attr-defined]


# -- pictures and the viewer page -------------------------------------------------------

def write_figures(ep: Episode, out: str | Path) -> dict[str, Path]:
    """The view sphere with the chosen views in order (Fig. 6.3), an occupancy
    cross-section through the object (Fig. 6.5), the planned contact regions per link
    (Fig. 6.4), the executed grasp's swept volume Lambda_c by map label (eq. 6.15; with an
    arm, the swept points it leaves out in grey) and the per-link contact likelihood with
    the executed grasp."""
    from mantra.vision.grasp_geometry import contact_regions
    from mantra.vision.plots import (
        plot_contact_regions,
        plot_occupancy_slice,
        plot_view_sphere,
    )

    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    P = ep.cloud
    paths["views"] = d / "view_sphere.png"
    plot_view_sphere(ep.view_poses, ep.center, chosen=ep.plan.views,
                     points=P if len(P) else None, path=paths["views"],
                     title=f"{ep.strategy}: {len(ep.plan.views)} views "
                           f"({ep.plan.n_phase1} grasp planning, {ep.plan.n_phase2} safety)")
    z = float(np.median(P[:, 2])) if len(P) else float(ep.center[2])
    c = ep.center[:2]
    paths["occupancy"] = d / "occupancy_slice.png"
    plot_occupancy_slice(ep.occupancy, z, c - 0.12, c + 0.12, path=paths["occupancy"],
                         camera=ep.view_poses[ep.plan.views[-1], :3] if ep.plan.views else None)
    if ep.plan.chosen is not None and len(P):
        g = ep.plan.chosen.grasp
        regions = contact_regions(ep.hand, g, P)
        paths["contact_regions"] = d / "contact_regions.png"
        plot_contact_regions(P, regions, path=paths["contact_regions"],
                             title=f"planned contact regions per link ({ep.hand.name})")
        chosen = ep.plan.chosen
        if chosen.swept is not None and len(chosen.swept):
            from mantra.vision.plots import plot_swept_volume

            est = getattr(chosen, "collision", None)
            reach = chosen.reach
            left_out = None
            if chosen.motion is not None and reach is not None:  # the arm's clipped voxels
                kept = {tuple(k) for k in ep.occupancy.voxel_key(chosen.swept)}
                keys = ep.occupancy.voxel_key(reach)
                left_out = reach[[tuple(k) not in kept for k in keys]]
            paths["swept_volume"] = d / "swept_volume.png"
            plot_swept_volume(ep.occupancy, chosen.swept, outside=left_out, points=P,
                              probability=None if est is None else est.probability,
                              path=paths["swept_volume"],
                              title=None if chosen.motion is None else
                              f"arm + hand swept volume Lambda_c (eq. 6.15): "
                              f"{len(chosen.swept)} points"
                              + ("" if est is None else f", p = {est.probability:.3g}"))
        if ep.object_model is not None and ep.model is not None:
            from mantra.grasp import plot_grasps

            paths["contact_likelihood"] = d / "contact_likelihood.png"
            plot_grasps(paths["contact_likelihood"], ep.object_model, ep.model, [g], ep.hand,
                        n_top=1)
    return paths


def write_page(ep: Episode, path: str | Path) -> Path:
    """A viewer page (:mod:`mantra.viz`) with layers: the occupancy map (occupied and
    unknown voxels around the object), the view sphere with the chosen views in order,
    the fused cloud and the executed grasp."""
    from mantra.viz import Scene, scenes

    scene = Scene(port=0, title=f"active vision: {ep.object} ({ep.strategy})")
    try:
        occ_map = ep.occupancy
        P = ep.cloud
        lo = (P.min(axis=0) if len(P) else ep.center - 0.05) - 0.02
        hi = (P.max(axis=0) if len(P) else ep.center + 0.05) + 0.02
        lo[2] = max(lo[2], 0.0)
        s = occ_map.voxel_size
        axes = [np.arange(a + s / 2, b, s) for a, b in zip(lo, hi, strict=True)]
        G = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
        lab = occ_map.labels(G)
        scenes.add_occupancy(scene, G[lab == 1], G[lab == -1][::4], voxel_size=s)
        scene.set_visible("occupancy", True)
        scenes.add_views(scene, ep.view_poses[ep.plan.views], ep.view_poses)
        if ep.object_model is not None:
            scenes.add_object(scene, ep.object_model, "cloud", label="fused cloud Gamma")
        if ep.executed:
            ex = {**ep.execution, "success": ep.success, "reason": ep.reason}
            note = (f"p(collision) {ep.plan.collision_probability:.3g}"
                    if ep.plan.collision_probability is not None else "")
            scenes.add_trial(scene, ep.hand, ex, wrist_pose=ep.executed["wrist_pose"],
                             grasp_joints=ep.executed["grasp_joints"],
                             pregrasp_pose=ep.executed["pregrasp_pose"],
                             pregrasp_joints=ep.executed["pregrasp_joints"], note=note)
        scene.fit_camera()
        return scene.export_html(path)
    finally:
        scene.close()
