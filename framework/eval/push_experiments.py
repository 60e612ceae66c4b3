"""Experiments 3 and 4 (thesis section 7.3.3-7.3.4) as a campaign on the friction-patch world.

:func:`push_experiment_trial` is the campaign trial ``push_experiment``
(``mantra.eval.campaign.TRIALS``). Method params:

* ``experiment``: 3 (Alg. 14 with eq. 7.11's uncertainty cost) or 4 (Alg. 15 way-points,
  tracked by Alg. 14 with gamma = 0);
* ``model_file`` (a model from ``mantra push train``) or ``model: synthetic``;
* ``profile``: ``thesis`` (:func:`~mantra.control.patch_experiments.thesis_mppi`) or
  ``ours`` (:func:`~mantra.control.patch_experiments.our_mppi`);
* ``gamma`` (default 0) and ``gamma_pushes`` (default 150): Experiment 3's penalty and
  for how many pushes it holds.

The campaign's ``settings`` hold ``world`` (fields of
:class:`~mantra.control.friction_patch.FrictionPatchParams`; the box's half extents come
from the campaign's object) and ``task`` (``max_pushes``, ``tol`` in m, ``tol_angle`` in
rad). The trial seed seeds the world's noise and MPPI, so methods pair by trial.
:func:`experiments_table` summarises a store.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field

from mantra.config import StrictModel
from mantra.control.closed_loop import ClosedLoopResult
from mantra.control.friction_patch import FrictionPatchParams, FrictionPatchWorld
from mantra.control.patch_experiments import GOAL as GOAL3
from mantra.control.patch_experiments import (
    controller_dynamics,
    our_mppi,
    path_metrics,
    run_experiment3,
    run_experiment4,
    thesis_mppi,
)
from mantra.control.push_pipeline import load_model, result_json
from mantra.errors import ValidationError
from mantra.eval.push_campaign import _parse, mean_ci, run_result
from mantra.eval.store import ResultStore
from mantra.objects import get_object
from mantra.provenance import code_provenance

#: trial 0 keeps the sampled rollouts of every ROLLOUTS_EVERY-th decision
ROLLOUTS_EVERY = 10


class ExperimentTask(StrictModel):
    max_pushes: int = Field(300, ge=1)
    tol: float = Field(0.02, gt=0, description="position tolerance (m)")
    tol_angle: float = Field(math.radians(10.0), gt=0, description="orientation tolerance "
                             "(rad) of 'reached (pose)'")


class ExperimentMethod(StrictModel):
    experiment: int = Field(3, ge=3, le=4)
    model_file: str | None = None
    model: str | None = Field(None, description="'synthetic' instead of a model file")
    profile: str = Field("thesis", pattern="^(thesis|ours)$")
    gamma: float = Field(0.0, ge=0.0)
    gamma_pushes: int = Field(150, ge=0)
    beta: float = Field(0.0, ge=0.0, description="Experiment 4: Alg. 15's smoothness weight "
                        "(0: eq. 7.13 as printed)")


def _world(task: Any) -> tuple[FrictionPatchWorld, ExperimentTask]:
    s = dict(task.settings)
    ext = get_object(task.key.object, task.manifest).extents
    half = {} if ext is None else {"half_extents": (ext[0] / 2, ext[1] / 2)}
    wp = _parse(FrictionPatchParams, {**half, **s.get("world", {}), "seed": task.seed}, "world")
    return FrictionPatchWorld(**wp.model_dump()), _parse(ExperimentTask, s.get("task", {}),
                                                          "task")


def push_experiment_trial(task: Any) -> dict[str, Any]:
    """One Experiment 3 or 4 run (a campaign trial; see the module docstring)."""
    m = _parse(ExperimentMethod, dict(task.method), "method")
    if (m.model_file is None) == (m.model is None):
        raise ValidationError(f"push_experiment method {task.key.method!r} needs exactly one "
                              "of params.model_file (from `mantra push train`) or "
                              "params.model: synthetic")
    world, t = _world(task)
    model: Any = m.model if m.model is not None else load_model(str(m.model_file))
    dyn = controller_dynamics(model, world)
    mppi = (thesis_mppi if m.profile == "thesis" else our_mppi)(m.gamma, task.seed)
    extra: dict[str, Any] = {}
    record = task.key.trial == 0  # the sampled rollouts of trial 0, for Fig. 7.5-7.6
    if m.experiment == 3:
        r = run_experiment3(dyn, world, mppi, gamma_pushes=m.gamma_pushes,
                            max_pushes=t.max_pushes, tol=t.tol, record_rollouts=record)
    else:
        r, opt, _ = run_experiment4(dyn, world, mppi, max_pushes=t.max_pushes, tol=t.tol,
                                    seed=task.seed, beta=m.beta, record_rollouts=record)
        extra = {"waypoints": opt.states.tolist(),
                 "waypoint_fraction_in_lesion": float(world.on_patch(opt.states).mean())}
    if record:
        extra["rollouts_every"] = ROLLOUTS_EVERY
        extra["rollouts"] = [np.asarray(x).tolist() for x in r.rollouts[::ROLLOUTS_EVERY]]
    prov = code_provenance().record()
    metrics = {**result_json(r), **path_metrics(r, world, t.tol, t.tol_angle), **extra,
               "experiment": m.experiment, "profile": m.profile, "gamma": m.gamma,
               "gamma_pushes": m.gamma_pushes, "beta": m.beta,
               "model": m.model or getattr(model, "name", "model"),
               "commit": prov["commit"], "dirty": prov["dirty"]}
    return {"success": bool(metrics["reached_pose"]), "metrics": metrics}


METRICS = ("n_pushes", "position_error", "orientation_error", "reached_pose", "path_length",
           "fraction_in_lesion", "fraction_touching_patch", "max_abs_y", "mean_sigma")


def sign_test(wins: int, losses: int) -> float:
    """Two-sided exact sign test p-value (ties dropped)."""
    from scipy import stats

    n = wins + losses
    return 1.0 if n == 0 else float(stats.binomtest(wins, n, 0.5).pvalue)


#: the paired comparisons' metrics and whether higher is better
PAIRED = (("reached_pose", True), ("orientation_error", False), ("position_error", False),
          ("fraction_in_lesion", False))


def paired(recs_a: list[Any], recs_b: list[Any], key: str,
           higher_wins: bool = False) -> dict[str, Any]:
    """Trials of method a against method b, paired by trial index: how often a's ``key``
    is better (won: lower, or higher with ``higher_wins``), worse (lost), equal, and the
    sign test."""
    sign = -1.0 if higher_wins else 1.0
    a = {r.trial: sign * float(r.metrics[key]) for r in recs_a}
    b = {r.trial: sign * float(r.metrics[key]) for r in recs_b}
    common = sorted(set(a) & set(b))
    won = sum(a[i] < b[i] for i in common)
    lost = sum(a[i] > b[i] for i in common)
    return {"metric": key, "higher_wins": higher_wins, "pairs": len(common), "won": won,
            "lost": lost,
            "ties": len(common) - won - lost, "p": sign_test(won, lost)}


def experiments_table(store_path: str | Path, out_dir: str | Path,
                      comparisons: list[tuple[str, str]] | None = None) -> dict[str, Any]:
    """Summarise a ``push_experiment`` store into ``out_dir``: ``experiments3_4.json`` and
    ``.md`` (mean and 95 % t-interval per method of every metric in :data:`METRICS`),
    paired sign tests of ``comparisons`` (method a against b, on each of :data:`PAIRED`),
    and
    ``fig7_5_<method>.png`` / ``fig7_6_<method>.png``: trial 0 of each method."""
    store = ResultStore(store_path)
    try:
        recs = [r for r in store.records() if r.status == "ok"]
        failed = [r.key for r in store.records() if r.status != "ok"]
        spec = store.get_meta("spec") or {}
    finally:
        store.close()
    if not recs or any("fraction_in_lesion" not in r.metrics for r in recs):
        raise ValidationError(f"result store {store_path} holds no push_experiment trials; "
                              "give the store of configs/campaign_push_experiments3_4.yaml")
    methods = [m["name"] for m in spec.get("methods", [])] or sorted({r.method for r in recs})
    rows = []
    by: dict[str, list[Any]] = {m: sorted((r for r in recs if r.method == m),
                                          key=lambda r: r.trial) for m in methods}
    for m in methods:
        if not by[m]:
            continue
        row: dict[str, Any] = {"method": m, "trials": len(by[m]),
                               "experiment": by[m][0].metrics["experiment"]}
        for k in METRICS:
            row[k] = mean_ci([float(r.metrics[k]) for r in by[m]])
        rows.append(row)
    comps = []
    for a, b in comparisons or []:
        if by.get(a) and by.get(b):
            for key, hi in PAIRED:
                comps.append({"a": a, "b": b, **paired(by[a], by[b], key, hi)})
    commits = sorted({(str(r.metrics.get("commit")), bool(r.metrics.get("dirty"))) for r in recs})
    task = ExperimentTask(**spec.get("settings", {}).get("task", {}))
    data = {"campaign": spec.get("campaign"), "spec": spec, "rows": rows,
            "comparisons": comps, "failed": failed, "tol": task.tol,
            "tol_angle": task.tol_angle,
            "code": [{"commit": c, "dirty": d} for c, d in commits],
            "report_code": code_provenance().record()}
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "experiments3_4.json").write_text(json.dumps(data, indent=1))
    (out / "experiments3_4.md").write_text(_markdown(data))
    data["figures"] = _figures(spec, by, comparisons or [], out)
    return data


def spec_world(spec: dict[str, Any]) -> FrictionPatchWorld:
    """The world of a campaign spec (its first object's box, its world settings)."""
    objs = spec.get("objects") or []
    ext = get_object(objs[0], None).extents if isinstance(objs, list) and objs else None
    half = {} if ext is None else {"half_extents": (ext[0] / 2, ext[1] / 2)}
    return FrictionPatchWorld(**{**half, **spec.get("settings", {}).get("world", {})})


def _figures(spec: dict[str, Any], by: dict[str, list[Any]],
             comparisons: list[tuple[str, str]], out: Path) -> list[str]:
    """Fig. 7.5 (trial 0 of b beside a, per comparison) and Fig. 7.6 (trial 0 of every
    Experiment 4 method) over the heat map of the method's controller model."""
    from mantra.control.patch_experiments import heat_map
    from mantra.control.plots import plot_push_paths

    world = spec_world(spec)
    p = world.params
    patch = [(p.patch_centre[0], p.patch_centre[1], p.patch_radius)]
    params = {m["name"]: m.get("params", {}) for m in spec.get("methods", [])}
    heats: dict[str, Any] = {}

    def heat(method: str) -> Any:
        mp = params.get(method, {})
        key = str(mp.get("model_file") or mp.get("model"))
        if key not in heats:
            model = mp.get("model") or load_model(str(mp["model_file"]))
            heats[key] = heat_map(controller_dynamics(model, world))
        return heats[key]

    def first(method: str) -> tuple[str, ClosedLoopResult] | None:
        recs = [r for r in by.get(method, []) if r.trial == 0]
        if not recs:
            return None
        m = recs[0].metrics
        r = run_result(m)
        every = int(m.get("rollouts_every", 1))
        r.rollouts = [np.asarray(x) for x in m.get("rollouts", [])]
        label = f"{method} (trial 0): gamma = {m['gamma']:g}"
        return label, _every(r, every)

    files = []
    for a, b in comparisons:
        if not by.get(a) or by[a][0].metrics["experiment"] != 3:
            continue  # Experiment 4's runs are Fig. 7.6's
        runs = dict(x for x in (first(b), first(a)) if x is not None)
        if len(runs) == 2:
            f = plot_push_paths(out / f"fig7_5_{a}.png", heat(a), runs, goal=np.asarray(GOAL3),
                                half_extents=p.half_extents, rollouts_every=1, box_every=10,
                                regions=patch,
                                title="Experiment 3 (Alg. 14) on the friction-patch world "
                                      "(cyan: the patch = the lesioned region)")
            files.append(str(f))
    for method, recs in by.items():
        if recs and recs[0].metrics["experiment"] == 4:
            x = first(method)
            if x is None:
                continue
            wp = np.asarray([r for r in recs if r.trial == 0][0].metrics["waypoints"])
            f = plot_push_paths(out / f"fig7_6_{method}.png", heat(method), dict([x]),
                                goal=np.asarray(GOAL3), half_extents=p.half_extents,
                                waypoints=wp, rollouts_every=1, box_every=10, regions=patch,
                                title="Experiment 4: Alg. 15 way-points (red) tracked by "
                                      "Alg. 14, gamma = 0")
            files.append(str(f))
    return files


def _every(r: ClosedLoopResult, every: int) -> ClosedLoopResult:
    """Spread stored rollouts (every ``every``-th decision) back over the decisions, the
    others empty, so that ``rollouts_every=1`` draws the stored ones."""
    full: list[np.ndarray] = []
    for i in range(r.n_pushes):
        full.append(r.rollouts[i // every] if i % every == 0 and i // every < len(r.rollouts)
                    else np.zeros((0, 1, 3)))
    r.rollouts = full
    return r


def _fmt(s: dict[str, float], scale: float = 1.0, digits: int = 2) -> str:
    return (f"{s['mean'] * scale:.{digits}f} [{s['lo'] * scale:.{digits}f}, "
            f"{s['hi'] * scale:.{digits}f}]")


def _markdown(data: dict[str, Any]) -> str:
    lines = ["| Method | Exp. | Trials | Reached (pose) | Pushes | Position error (cm) | "
             "Orientation error (deg) | Pushes in lesion | Pushes touching patch | "
             "Path length (m) | Mean predicted sigma |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in data["rows"]:
        lines.append(
            f"| {r['method']} | {r['experiment']} | {r['trials']} | "
            f"{r['reached_pose']['mean'] * r['trials']:.0f}/{r['trials']} | "
            f"{_fmt(r['n_pushes'], digits=1)} | {_fmt(r['position_error'], 100)} | "
            f"{_fmt(r['orientation_error'], 180 / math.pi, 1)} | "
            f"{_fmt(r['fraction_in_lesion'])} | {_fmt(r['fraction_touching_patch'])} | "
            f"{_fmt(r['path_length'])} | {_fmt(r['mean_sigma'], digits=4)} |")
    lines += ["", f"Mean [95 % Student-t interval] over trials. Reached (pose): the final "
              f"state within {100 * data['tol']:g} cm and "
              f"{math.degrees(data['tol_angle']):.3g} degrees of the goal. A run stops when "
              f"the position is within {100 * data['tol']:g} cm, or at the push budget."]
    if data["comparisons"]:
        lines += ["", "| a | b | metric | pairs | a won | a lost | ties | "
                  "sign test p |", "|---|---|---|---|---|---|---|---|"]
        for c in data["comparisons"]:
            better = "higher" if c["higher_wins"] else "lower"
            lines.append(f"| {c['a']} | {c['b']} | {c['metric']} ({better} wins) | "
                         f"{c['pairs']} | {c['won']} "
                         f"| {c['lost']} | {c['ties']} | {c['p']:.3g} |")
    if data["failed"]:
        lines.append(f"Failed trials: {', '.join(data['failed'])}")
    lines.append("Code: " + ", ".join(f"{c['commit']}{' (dirty)' if c['dirty'] else ''}"
                                      for c in data["code"]))
    return "\n".join(lines) + "\n"
