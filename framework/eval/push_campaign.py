"""Table 7.1 as a campaign: MPPI with each forward model from two start poses, on the
backend push world (thesis section 7.3.2).

:func:`push_trial` is the campaign trial ``push`` (``mantra.eval.campaign.TRIALS``):
method params name a trained model file (``model_file``), condition params the task
(``start``, ``goal``...), and the campaign's ``settings`` hold ``world``, ``mppi`` and
``task`` overrides (fields of :class:`~mantra.control.push_world.PushWorldParams`,
:class:`~mantra.control.mppi.MPPIParams` over Experiment 2's values, and
:class:`~mantra.control.push_pipeline.PushTask`). :func:`push_table` summarises a result
store: mean and 95 % t-interval of initial cost, final cost and pushes per (method, pose),
next to the thesis' numbers, as JSON, Markdown and Fig. 7.2-like pictures.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError as PydanticValidationError

from mantra.component import format_pydantic_errors
from mantra.control.closed_loop import ClosedLoopResult
from mantra.control.mppi import MPPIParams
from mantra.control.push_pipeline import (
    PushTask,
    _experiment2_mppi,
    load_model,
    result_json,
    run_task,
)
from mantra.control.push_world import PushWorld, PushWorldParams
from mantra.errors import ValidationError
from mantra.eval.store import ResultStore
from mantra.eval.toy_uncertainty import code_provenance
from mantra.objects import get_object

#: Table 7.1 of the thesis (Baxter for E-MDN/GP, Box2D as the physics model)
THESIS_TABLE_7_1: dict[tuple[str, str], dict[str, float]] = {
    ("physics", "pose1"): {"initial_cost": 0.800, "final_cost": 0.112, "n_pushes": 13},
    ("emdn", "pose1"): {"initial_cost": 0.795, "final_cost": 0.057, "n_pushes": 8},
    ("gp", "pose1"): {"initial_cost": 0.764, "final_cost": 0.255, "n_pushes": 12},
    ("physics", "pose2"): {"initial_cost": 0.766, "final_cost": 0.097, "n_pushes": 12},
    ("emdn", "pose2"): {"initial_cost": 0.768, "final_cost": 0.079, "n_pushes": 8},
    ("gp", "pose2"): {"initial_cost": 0.729, "final_cost": 0.072, "n_pushes": 9},
}
METRICS = ("initial_cost", "final_cost", "n_pushes", "reached")


def _parse(model: type, data: dict[str, Any], what: str) -> Any:
    try:
        return model(**data)
    except PydanticValidationError as exc:
        raise ValidationError(f"push trial {what}: " + "; ".join(format_pydantic_errors(exc))
                              ) from None


def push_trial(task: Any) -> dict[str, Any]:
    """One closed-loop MPPI run (a campaign trial; see the module docstring)."""
    s = dict(task.settings)
    if "model_file" not in task.method:
        raise ValidationError(f"push trial method {task.key.method!r} needs params.model_file "
                              "(a model from `mantra push train`)")
    world_p = _parse(PushWorldParams, {**s.get("world", {}), "seed": task.seed}, "world")
    mppi = _parse(MPPIParams, {**_experiment2_mppi().model_dump(), **s.get("mppi", {}),
                               "seed": task.seed}, "mppi")
    ptask = _parse(PushTask, {**s.get("task", {}), **task.condition}, "task")
    model = load_model(task.method["model_file"])
    world = PushWorld(**world_p.model_dump())
    try:
        r = run_task(model, world, mppi, ptask)
    finally:
        world.close()
    prov = code_provenance()
    return {"success": r.reached,
            "metrics": {**result_json(r), "model": model.name, "backend": world_p.backend,
                        "commit": prov["commit"], "dirty": prov["dirty"]}}


def mean_ci(values: Any, level: float = 0.95) -> dict[str, float]:
    """Mean and ``level`` Student-t interval of ``values`` (n = 1: the interval is the value)."""
    from scipy import stats

    v = np.asarray(values, dtype=float)
    m = float(v.mean())
    if len(v) < 2:
        return {"mean": m, "lo": m, "hi": m, "n": float(len(v))}
    half = float(stats.t.ppf(0.5 + level / 2, len(v) - 1) * v.std(ddof=1) / math.sqrt(len(v)))
    return {"mean": m, "lo": m - half, "hi": m + half, "n": float(len(v))}


def push_table(store_path: str | Path, out_dir: str | Path) -> dict[str, Any]:
    """Summarise a ``push`` campaign store into ``out_dir``: ``table7_1.json``,
    ``table7_1.md`` and ``fig7_2_<condition>.png`` (trial 0 of every method).

    Returns the JSON data.
    """
    from mantra.control.plots import plot_push_paths

    store = ResultStore(store_path)
    try:
        recs = store.records()
        spec = store.get_meta("spec") or {}
    finally:
        store.close()
    if not recs:
        raise ValidationError(f"result store {store_path} has no trials")
    kind = spec.get("trial")
    if kind is not None and kind != "push" or any("final_cost" not in r.metrics
                                                  for r in recs if r.status == "ok"):
        raise ValidationError(
            f"result store {store_path} holds {kind or 'other'!r} trials, not those of a "
            "'trial: push' campaign; give the store of a push campaign "
            "(configs/campaign_push_table7_1.yaml)")
    methods = [m["name"] for m in spec.get("methods", [])] or sorted({r.method for r in recs})
    conds = [c["name"] for c in spec.get("conditions", [])] or sorted({r.condition for r in recs})
    rows, failed = [], [r.key for r in recs if r.status != "ok"]
    for c in conds:
        for m in methods:
            ok = [r for r in recs if r.method == m and r.condition == c and r.status == "ok"]
            if not ok:
                continue
            model = str(ok[0].metrics.get("model", m))
            row: dict[str, Any] = {"method": m, "model": model, "condition": c,
                                   "trials": len(ok)}
            for k in METRICS:
                row[k] = mean_ci([float(r.metrics[k]) for r in ok])
            row["thesis"] = THESIS_TABLE_7_1.get((model, c))
            rows.append(row)
    commits = sorted({(str(r.metrics.get("commit")), bool(r.metrics.get("dirty")))
                      for r in recs if r.status == "ok"})
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = {"campaign": spec.get("campaign"), "spec": spec, "rows": rows, "failed": failed,
            "code": [{"commit": c, "dirty": d} for c, d in commits],
            "report_code": code_provenance()}
    (out / "table7_1.json").write_text(json.dumps(data, indent=1))
    (out / "table7_1.md").write_text(_markdown(rows, failed, data["code"]))
    world = PushWorldParams(**spec.get("settings", {}).get("world", {}))

    ext = get_object(world.object, world.objects).extents or [0.05, 0.05, 0.05]
    for c in conds:
        runs: dict[str, ClosedLoopResult] = {}
        for m in methods:
            first = sorted((r for r in recs if r.method == m and r.condition == c
                            and r.status == "ok"), key=lambda r: r.trial)
            if first:
                runs[f"{m} ({c}, trial {first[0].trial})"] = _result(first[0].metrics)
        if runs:
            goal = next(iter(runs.values())).goal
            plot_push_paths(out / f"fig7_2_{c}.png", None, runs, goal=goal,
                            half_extents=(ext[0] / 2, ext[1] / 2), box_every=1,
                            title=f"MPPI push sequences from {c} on {world.backend} "
                                  "(grey: start and goal)")
    return data


def _result(m: dict[str, Any]) -> ClosedLoopResult:
    return ClosedLoopResult(states=np.asarray(m["states"]),
                            controls=np.asarray(m["controls"]).reshape(-1, 3),
                            costs=np.asarray(m["costs"]),
                            predicted_sigma=np.asarray(m["predicted_sigma"]),
                            reached=bool(m["reached"]), goal=np.asarray(m["goal"]))


def _fmt(s: dict[str, float], digits: int = 3) -> str:
    return f"{s['mean']:.{digits}f} [{s['lo']:.{digits}f}, {s['hi']:.{digits}f}]"


def _markdown(rows: list[dict[str, Any]], failed: list[str], code: list[dict[str, Any]]) -> str:
    lines = ["| Treatment | Starting pose | Trials | Initial cost | Final cost | Pushes | "
             "Reached | Thesis (initial / final / steps) |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        t = r["thesis"]
        th = f"{t['initial_cost']:.3f} / {t['final_cost']:.3f} / {t['n_pushes']:g}" if t else "-"
        lines.append(f"| {r['method']} | {r['condition']} | {r['trials']} | "
                     f"{_fmt(r['initial_cost'])} | {_fmt(r['final_cost'])} | "
                     f"{_fmt(r['n_pushes'], 1)} | {r['reached']['mean']:.2f} | {th} |")
    lines += ["", "Mean [95 % Student-t interval] over trials; cost = (x - g)^T Q (x - g) with "
              "Q = diag(1.5, 1.5, 0.01); Reached = fraction of trials within the position "
              "tolerance."]
    if failed:
        lines.append(f"Failed trials: {', '.join(failed)}")
    lines.append("Code: " + ", ".join(f"{c['commit']}{' (dirty)' if c['dirty'] else ''}"
                                      for c in code))
    return "\n".join(lines) + "\n"
