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
from mantra.objects import get_object
from mantra.provenance import code_provenance

#: Table 7.1 of the thesis (Baxter for E-MDN/GP, Box2D as the physics model)
THESIS_TABLE_7_1: dict[tuple[str, str], dict[str, float]] = {
    ("physics", "pose1"): {"initial_cost": 0.800, "final_cost": 0.112, "n_pushes": 13},
    ("emdn", "pose1"): {"initial_cost": 0.795, "final_cost": 0.057, "n_pushes": 8},
    ("gp", "pose1"): {"initial_cost": 0.764, "final_cost": 0.255, "n_pushes": 12},
    ("physics", "pose2"): {"initial_cost": 0.766, "final_cost": 0.097, "n_pushes": 12},
    ("emdn", "pose2"): {"initial_cost": 0.768, "final_cost": 0.079, "n_pushes": 8},
    ("gp", "pose2"): {"initial_cost": 0.729, "final_cost": 0.072, "n_pushes": 9},
}
METRICS = ("initial_cost", "final_cost", "n_pushes", "position_error", "orientation_error",
           "reached_position", "reached_pose")
#: the orientation tolerance of "reached (pose)" for a campaign whose task had none (rad)
DEFAULT_TOL_ANGLE = math.radians(10.0)


def pose_errors(states: Any, goal: Any, tol: float, tol_angle: float) -> dict[str, float]:
    """The final position error (m) and orientation error (rad, wrapped to [-pi, pi), as
    the cost sees it: a box's 180-degree symmetry is not used) of a run's ``states``
    ``(n + 1, 3)``, and whether it was reached: ``reached_position`` if the position error
    was within ``tol`` at any visited state (the stopping rule of a position-only task),
    ``reached_pose`` if the final state is within ``tol`` and ``tol_angle`` both."""
    x = np.asarray(states, dtype=float).reshape(-1, 3)
    g = np.asarray(goal, dtype=float).reshape(3)
    pos = np.linalg.norm(x[:, :2] - g[:2], axis=1)
    ang = np.abs(np.remainder(x[:, 2] - g[2] + np.pi, 2 * np.pi) - np.pi)
    return {"position_error": float(pos[-1]), "orientation_error": float(ang[-1]),
            "reached_position": float((pos <= tol).any()),
            "reached_pose": float(pos[-1] <= tol and ang[-1] <= tol_angle)}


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
    # a method may set MPPI fields of its own (e.g. eq. 7.8's temperature in place of the
    # PI2 reading of h), over the campaign's settings.mppi
    mppi = _parse(MPPIParams, {**_experiment2_mppi().model_dump(), **s.get("mppi", {}),
                               **task.method.get("mppi", {}), "seed": task.seed}, "mppi")
    ptask = _parse(PushTask, {**s.get("task", {}), **task.condition}, "task")
    model = load_model(task.method["model_file"])
    world = PushWorld(**world_p.model_dump())
    try:
        r = run_task(model, world, mppi, ptask)
    finally:
        world.close()
    prov = code_provenance().record()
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
    task_s = {**PushTask().model_dump(), **spec.get("settings", {}).get("task", {})}
    tol = float(task_s["tol"])
    tol_angle = float(task_s["tol_angle"]) if task_s.get("tol_angle") is not None \
        else DEFAULT_TOL_ANGLE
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
            errs = [{**r.metrics, **pose_errors(r.metrics["states"], r.metrics["goal"], tol,
                                                tol_angle)} for r in ok]
            for k in METRICS:
                row[k] = mean_ci([float(e[k]) for e in errs])
            row["thesis"] = THESIS_TABLE_7_1.get((model, c))
            rows.append(row)
    commits = sorted({(str(r.metrics.get("commit")), bool(r.metrics.get("dirty")))
                      for r in recs if r.status == "ok"})
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    data = {"campaign": spec.get("campaign"), "spec": spec, "rows": rows, "failed": failed,
            "tol": tol, "tol_angle": tol_angle,
            "code": [{"commit": c, "dirty": d} for c, d in commits],
            "report_code": code_provenance().record()}
    (out / "table7_1.json").write_text(json.dumps(data, indent=1))
    (out / "table7_1.md").write_text(_markdown(rows, failed, data["code"], tol, tol_angle,
                                               task_s.get("tol_angle") is not None))
    world = PushWorldParams(**spec.get("settings", {}).get("world", {}))

    ext = get_object(world.object, world.objects).extents or [0.05, 0.05, 0.05]
    for c in conds:
        runs: dict[str, ClosedLoopResult] = {}
        for m in methods:
            first = sorted((r for r in recs if r.method == m and r.condition == c
                            and r.status == "ok"), key=lambda r: r.trial)
            if first:
                runs[f"{m} ({c}, trial {first[0].trial})"] = run_result(first[0].metrics)
        if runs:
            goal = next(iter(runs.values())).goal
            plot_push_paths(out / f"fig7_2_{c}.png", None, runs, goal=goal,
                            half_extents=(ext[0] / 2, ext[1] / 2), box_every=1,
                            title=f"MPPI push sequences from {c} on {world.backend} "
                                  "(grey: start and goal)")
    return data


def run_result(m: dict[str, Any]) -> ClosedLoopResult:
    """A stored push trial's run (the inverse of ``push_pipeline.result_json``)."""
    return ClosedLoopResult(states=np.asarray(m["states"]),
                            controls=np.asarray(m["controls"]).reshape(-1, 3),
                            costs=np.asarray(m["costs"]),
                            predicted_sigma=np.asarray(m["predicted_sigma"]),
                            reached=bool(m["reached"]), goal=np.asarray(m["goal"]))


def _fmt(s: dict[str, float], digits: int = 3) -> str:
    return f"{s['mean']:.{digits}f} [{s['lo']:.{digits}f}, {s['hi']:.{digits}f}]"


def _markdown(rows: list[dict[str, Any]], failed: list[str], code: list[dict[str, Any]],
              tol: float, tol_angle: float, task_angle: bool) -> str:
    lines = ["| Treatment | Starting pose | Trials | Initial cost | Final cost | Pushes | "
             "Position error (cm) | Orientation error (deg) | Reached (position) | "
             "Reached (pose) | Thesis (initial / final / steps) |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        t = r["thesis"]
        th = f"{t['initial_cost']:.3f} / {t['final_cost']:.3f} / {t['n_pushes']:g}" if t else "-"
        cm = {k: 100 * v for k, v in r["position_error"].items() if k != "n"}
        deg = {k: math.degrees(v) for k, v in r["orientation_error"].items() if k != "n"}
        lines.append(f"| {r['method']} | {r['condition']} | {r['trials']} | "
                     f"{_fmt(r['initial_cost'])} | {_fmt(r['final_cost'])} | "
                     f"{_fmt(r['n_pushes'], 1)} | {_fmt(cm, 1)} | {_fmt(deg, 1)} | "
                     f"{r['reached_position']['mean']:.2f} | {r['reached_pose']['mean']:.2f} | "
                     f"{th} |")
    stop = ("a run stopped when both held" if task_angle else
            "a run stopped at the position tolerance (its task had no orientation tolerance)")
    lines += ["", "Mean [95 % Student-t interval] over trials; cost = (x - g)^T Q (x - g) with "
              "Q = diag(1.5, 1.5, 0.01); errors of the final state (orientation wrapped to "
              "[-180, 180) degrees, as the cost sees it). Reached (position): the box centre "
              f"came within {100 * tol:g} cm of the goal; Reached (pose): the final state is "
              f"within {100 * tol:g} cm and {math.degrees(tol_angle):.3g} degrees; {stop}."]
    if failed:
        lines.append(f"Failed trials: {', '.join(failed)}")
    lines.append("Code: " + ", ".join(f"{c['commit']}{' (dirty)' if c['dirty'] else ''}"
                                      for c in code))
    return "\n".join(lines) + "\n"
