"""The grasping trial of the thesis protocol (sections 5.5-5.6, Fig. 5.9 and 5.11).

One trial: learn the grasp model from a demonstration (cached per process: learning is
offline and not part of the protocol's timings), put a novel object on the table, sense
it with the 4 fixed depth cameras (with or without the noise model of eq. 5.26), build
the object model O(v, r), synthesise grasps (200 candidates; the best refined by 100
simulated-annealing iterations, or none without optimisation), execute the best one in
the physics engine (reach the synthesised pre-grasp, move the joints to the synthesised
grasp, squeeze, lift 20 cm, hold 2 s) and report success with a
runtime breakdown.

The campaign calls :func:`grasp_trial`; ``mantra demo`` calls :func:`run_grasp_trial`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError as PydanticValidationError

from mantra import registry
from mantra.component import format_pydantic_errors
from mantra.config import check_backend_params
from mantra.errors import BackendError, MantraError, ValidationError
from mantra.grasp import plot_grasps
from mantra.grasp.demonstration import demonstration_path
from mantra.grasp.execution import execution_metrics
from mantra.grasp.pipeline import GraspRunner, expert_specs
from mantra.grasp.synthesis import (
    SynthesisConfig,
    build_experts,
    default_experts,
    is_support_plane,
)
from mantra.objects import get_object
from mantra.vision.sensing import sense_object

#: settings of the trial itself (scene, sensing, execution) in the thesis protocol; a
#: campaign's ``settings:`` overrides them. ``lift_height`` is the lift executed in the
#: simulator (20 cm, section 5.6), not the synthesised trajectory's lift waypoint.
DEFAULTS: dict[str, Any] = {
    "hand": "wsg50",
    "demonstration": "wsg50_box",
    "backend": "pybullet",
    # parameters of the backend plugin (its Params), e.g. {mimic_drive: servo}
    "backend_params": {},
    "camera": "depth_camera",  # sensor plugin of the fixed views
    "lift_height": 0.2,
    "hold_s": 2.0,
    "camera_distance": 0.5,
    "camera_height": 0.35,
    "n_views": 4,
    "table_height": 0.0,
    # the hard support plane (issue 23, beyond the thesis); the thesis' Fig. 5.9 protocol
    # (configs/campaign_thesis_fig5_9.yaml) turns it off: eq. 5.19's experts alone
    "support_plane": True,
    # the product of experts (eq. 5.21) as expert specs (names or {name, params}); None:
    # eq. 5.19's (DEFAULT_EXPERTS). See trial_experts.
    "experts": None,
    # how the hand closes: "linear" (the thesis', every joint linearly in time) or
    # "guarded" (mantra's, mantra.grasp.guarded_close: each finger waits for the others)
    "closing": "linear",
}

#: synthesis parameters a campaign's ``settings:`` may also set: the fields of
#: :class:`mantra.grasp.synthesis.SynthesisConfig` (with its defaults: 200 candidates,
#: 100 annealing iterations, 10 results...), except the names the trial uses itself
SYNTHESIS_SETTINGS: tuple[str, ...] = tuple(
    f for f in SynthesisConfig.model_fields if f not in DEFAULTS)

#: trial settings a campaign method may set for itself (over ``settings:``): the product
#: of experts is part of the method, so one campaign can hold the thesis' methods and a
#: variant with other experts, paired by seed
METHOD_SETTINGS: tuple[str, ...] = ("experts", "support_plane", "backend_params", "closing")


def method_settings(task: Any) -> dict[str, Any]:
    """A task's trial settings: the campaign's ``settings:`` with its method's synthesis
    settings (:data:`SYNTHESIS_SETTINGS`) and :data:`METHOD_SETTINGS` over them."""
    m = task.method
    return {**task.settings, **{k: v for k, v in m.items()
                                if k in SYNTHESIS_SETTINGS or k in METHOD_SETTINGS}}


def trial_experts(settings: dict[str, Any]) -> list[Any]:
    """The expert specs of a trial: ``settings["experts"]`` (default: eq. 5.19's,
    :func:`~mantra.grasp.synthesis.default_experts`), every expert that takes a table
    plane keeping the hand above ``table_height`` (unless it gives its own). With
    ``support_plane`` the default hard support plane joins a list without one; without it
    a list may not name one (the two settings would contradict each other). The experts
    themselves are built (and their params checked) by :func:`validate_grasp_task`.

    Raises
    ------
    ValidationError
        A malformed list, or a support plane listed with ``support_plane: false``.
    """
    s = {**DEFAULTS, **{k: v for k, v in settings.items() if k in DEFAULTS}}
    if s["experts"] is None:
        return default_experts(s["table_height"], bool(s["support_plane"]))
    if not isinstance(s["experts"], list) or not s["experts"]:
        raise ValidationError("grasp trial: settings.experts must be a non-empty list of "
                              "expert names or {name, params}; leave it out for eq. 5.19's")
    try:
        specs = expert_specs(s["experts"], s["table_height"],
                             support_plane=bool(s["support_plane"]))
    except (KeyError, TypeError):
        raise ValidationError("grasp trial: settings.experts: every entry is an expert "
                              "name or {name: ..., params: {...}}") from None
    planes = [sp["name"] for sp in specs if is_support_plane(sp["name"])]
    if planes and not s["support_plane"]:
        raise ValidationError(f"grasp trial: settings.experts lists {planes[0]!r}, a hard "
                              "support plane, and support_plane is false; drop one of them")
    return specs


def synthesis_config(settings: dict[str, Any], optimise: bool = True) -> SynthesisConfig:
    """The :class:`SynthesisConfig` of a trial: the synthesis fields of ``settings``
    over the model's defaults.

    ``optimise=False`` is the thesis' "without optimisation" condition (section 5.6): the
    200 candidates are only ranked and the best one is executed, so ``n_iterations`` is 0
    and the final contact closure (beyond the thesis, a local optimisation of the
    fingers) is off too.
    """
    try:
        cfg = SynthesisConfig(**{k: v for k, v in settings.items() if k in SYNTHESIS_SETTINGS})
    except PydanticValidationError as exc:
        raise ValidationError("invalid grasp-trial synthesis settings: "
                              + "; ".join(format_pydantic_errors(exc))) from None
    return cfg if optimise else cfg.model_copy(update={"n_iterations": 0,
                                                       "close_to_contact": False})


@dataclass
class TrialOutcome:
    success: bool
    reason: str
    timings: dict[str, float]
    n_points: int
    n_grasps: int
    best: Any = None
    execution: dict[str, Any] = field(default_factory=dict)
    picture: str | None = None
    #: the executed wrist trajectory (pre-grasp, grasp) and hand configurations
    executed: dict[str, Any] = field(default_factory=dict)
    page: str | None = None


def run_grasp_trial(object_id: str, *, density: str = "gmm",
                    density_params: dict[str, Any] | None = None, noise: bool = True,
                    optimise: bool = True, seed: int = 0, picture: str | Path | None = None,
                    manifest: str | None = None, page: str | Path | None = None,
                    **settings: Any) -> TrialOutcome:
    """Sense, synthesise and execute one grasp of object ``object_id``.

    Parameters
    ----------
    object_id : str
        An id of the object manifest (``mantra.objects``).
    density : str
        Density plugin of the contact and query models (``gmm`` or ``kde``).
    noise : bool
        Apply the depth-camera noise model (eq. 5.26).
    optimise : bool
        Refine the candidates by simulated annealing (Alg. 7) or only rank them.
    seed : int
        Drives the sensor noise and the synthesis; same seed, same trial.
    picture : path, optional
        Write a PNG of the contact likelihoods and the top grasps.
    manifest : path, optional
        Object manifest of ``object_id`` (default: the built-in object set).
    page : path, optional
        Write the trial as a 3-D scene page that opens offline (:mod:`mantra.viz`): the
        sensed object model, the contact likelihoods on it, the top grasps, the executed
        grasp and its outcome.
    **settings
        Overrides of :data:`DEFAULTS` and of the synthesis parameters
        (:data:`SYNTHESIS_SETTINGS`, the fields of :class:`SynthesisConfig`).
    """
    unknown = sorted(set(settings) - set(DEFAULTS) - set(SYNTHESIS_SETTINGS))
    if unknown:
        raise ValidationError(f"unknown grasp-trial settings {unknown}; allowed: "
                              f"{', '.join(sorted(DEFAULTS) + sorted(SYNTHESIS_SETTINGS))}")
    s = {**DEFAULTS, **{k: v for k, v in settings.items() if k in DEFAULTS}}
    rng = np.random.default_rng(seed)
    timings: dict[str, float] = {}
    runner = GraspRunner(registry.create("hand", s["hand"], {}), density=density,
                         density_params=density_params,
                         synthesis=synthesis_config(settings, optimise),
                         table_height=s["table_height"],
                         experts=trial_experts(s), closing=s["closing"])
    t0 = time.perf_counter()
    model = runner.learn(s["demonstration"])
    timings["learning_s"] = time.perf_counter() - t0
    hand = runner.hand
    spec = get_object(object_id, manifest)

    backend = registry.create("backend", s["backend"], dict(s["backend_params"] or {}))
    try:
        t = time.perf_counter()
        backend.reset()
        oid = backend.load_object(spec)
        cloud = sense_object(backend, oid, noise=noise, rng=rng,
                             distance=s["camera_distance"], height=s["camera_height"],
                             n_views=s["n_views"], camera=s["camera"])
        timings["sensing_s"] = time.perf_counter() - t
        if len(cloud) < 50:
            return TrialOutcome(False, f"the cameras saw only {len(cloud)} object points",
                                _stage_times(timings), len(cloud), 0)
        t = time.perf_counter()
        om = runner.object_model(cloud)
        timings["object_model_s"] = time.perf_counter() - t
        syn: dict[str, float] = {}
        grasps = runner.synthesize(model, om, rng, timings=syn)
        timings.update(syn)
        if not grasps:
            return TrialOutcome(False, "every candidate grasp was rejected",
                                _stage_times(timings), len(cloud), 0)
        best = grasps[0]
        # the synthesised grasp: reach h^t, joints to h^f, squeeze, lift, hold (5.6)
        out, executed = runner.execute(backend, spec, best, lift_height=s["lift_height"],
                                       hold_s=s["hold_s"], timings=timings)
    finally:
        backend.close()
    pic = None
    if picture is not None:
        pic = str(plot_grasps(picture, om, model, grasps, hand))
    res = TrialOutcome(bool(out.success), out.reason, _stage_times(timings), len(cloud),
                       len(grasps), best, out.to_dict(), pic, executed)
    if page is not None:
        res.page = str(write_trial_page(page, res, om, model, grasps, hand, spec))
    return res


def write_trial_page(path: str | Path, res: TrialOutcome, object_model: Any, model: Any,
                     grasps: list[Any], hand: Any, spec: Any = None,
                     shared_client: str | Path | None = None, note: str = "") -> Path:
    """The 3-D scene page of one trial (see ``run_grasp_trial(page=...)``)."""
    from mantra.viz import Scene, scenes

    scene = Scene(port=0, title=f"trial: {spec.id if spec is not None else 'object'}")
    try:
        scenes.add_object(scene, object_model, "object", label="sensed object cloud")
        if model is not None:
            scenes.add_contact_likelihood(scene, model, object_model)
            scene.set_visible("contact_likelihood", False)
        if spec is not None:
            from mantra.geometry import se3
            from mantra.viz.files import load_mesh

            V, F = load_mesh(spec.path, spec.scale)
            scenes.add_object_mesh(scene, V, F, se3.validate_poses(np.asarray(spec.pose)),
                                   visible=False)
        if grasps:
            scenes.add_grasps(scene, grasps, hand)
            scene.set_visible("grasps", False)
        ex = {**res.execution, "success": res.success, "reason": res.reason}
        if res.executed:
            scenes.add_trial(scene, hand, ex, wrist_pose=res.executed["wrist_pose"],
                             grasp_joints=res.executed["grasp_joints"],
                             pregrasp_pose=res.executed.get("pregrasp_pose"),
                             pregrasp_joints=res.executed.get("pregrasp_joints"), note=note)
        scene.fit_camera()
        return scene.export_html(path, shared_client)
    finally:
        scene.close()


def _stage_times(t: dict[str, float]) -> dict[str, float]:
    """Stage timings ``time_<stage>_s`` (the report's runtime breakdown); learning is
    offline and not a stage; counts keep their own names."""
    return {(f"time_{k}" if k.endswith("_s") else k): float(v) for k, v in t.items()
            if k != "learning_s"}


def validate_grasp_task(task: Any) -> None:
    """Check one campaign task's method, condition and settings without running it, so a
    typo in a campaign file is one error up front, not thousands of failed trials.

    Raises
    ------
    ValidationError
        Unknown method/condition params or settings, an invalid synthesis setting, an
        unknown density, hand, backend or demonstration.
    """
    m, c = task.method, task.condition
    unknown_m = sorted(set(m) - {"density", "density_params"} - set(SYNTHESIS_SETTINGS)
                       - set(METHOD_SETTINGS))
    unknown_c = sorted(set(c) - {"noise", "optimise"})
    if unknown_m or unknown_c:
        raise ValidationError(
            f"grasp trial: unknown method params {unknown_m} / condition params {unknown_c}; "
            "methods take density, density_params, experts, support_plane, backend_params, "
            "closing and synthesis "
            f"settings ({', '.join(SYNTHESIS_SETTINGS)}); conditions take noise, optimise")
    settings = method_settings(task)
    unknown = sorted(set(settings) - set(DEFAULTS) - set(SYNTHESIS_SETTINGS))
    if unknown:
        raise ValidationError(f"unknown grasp-trial settings {unknown}; allowed: "
                              f"{', '.join(sorted(DEFAULTS) + sorted(SYNTHESIS_SETTINGS))}")
    cfg = synthesis_config(settings, bool(c.get("optimise", True)))
    s = {**DEFAULTS, **{k: v for k, v in settings.items() if k in DEFAULTS}}
    experts = trial_experts(s)
    try:
        build_experts(experts)
    except MantraError as exc:
        raise ValidationError("grasp trial: settings.experts: "
                              + " ".join(str(exc).split())) from None
    density = m.get("density", "gmm")
    if density in registry.names("density"):  # params checked by building the components
        from mantra.grasp.contact_model import make_density
        from mantra.grasp.query_density import DEFAULT_QUERY_PARAMS

        qd = cfg.query_density or density
        for what, name, params in (
                ("density_params", density, m.get("density_params")),
                ("query_density_params", qd, {**DEFAULT_QUERY_PARAMS.get(qd, {}),
                                              **(cfg.query_density_params or {})})):
            try:
                make_density(name, params)
            except MantraError as exc:
                msg = " ".join(str(exc).split())  # one line
                raise ValidationError(f"grasp trial: {what}: {msg}") from None
    for kind, name in (("density", m.get("density", "gmm")), ("hand", s["hand"]),
                       ("backend", s["backend"]), ("sensor", s["camera"])):
        names = registry.names(kind)
        if name not in names:
            raise ValidationError(f"grasp trial: unknown {kind} {name!r}; allowed: "
                                  f"{', '.join(sorted(names))}")
    check_backend_params(s["backend"], s["backend_params"], "grasp trial")
    demonstration_path(s["demonstration"])
    check_closing(s["closing"], s["hand"], "grasp trial")


def check_closing(closing: Any, hand: str, what: str) -> None:
    """:func:`mantra.grasp.guarded_close.check_closing` of the hand plugin ``hand``, its
    error prefixed by ``what``."""
    from mantra.grasp.guarded_close import check_closing as check

    try:
        check(closing, registry.create("hand", hand, {}) if closing == "guarded" else None)
    except ValidationError as exc:
        raise ValidationError(f"{what}: {exc}") from None


def grasp_trial(task: Any) -> dict[str, Any]:
    """Campaign trial function: method params choose the density (``density``,
    ``density_params``) and may override synthesis settings (any field of
    :class:`SynthesisConfig`, e.g. ``query_density_params`` for a ``gmm_kq15`` method)
    and the product of experts (``experts``, ``support_plane``: :data:`METHOD_SETTINGS`);
    condition params ``noise`` and ``optimise``; the campaign's settings override
    :data:`DEFAULTS`."""
    m, c = task.method, task.condition
    validate_grasp_task(task)
    settings = method_settings(task)
    res = run_grasp_trial(task.key.object, density=m.get("density", "gmm"),
                          density_params=m.get("density_params"),
                          noise=bool(c.get("noise", True)),
                          optimise=bool(c.get("optimise", True)), seed=task.seed,
                          manifest=getattr(task, "manifest", None), **settings)
    ex = res.execution
    metrics: dict[str, Any] = dict(res.timings)
    metrics.update({"n_points": res.n_points, "n_grasps": res.n_grasps})
    if res.best is not None:
        metrics["best_log_value"] = float(res.best.log_value)
        metrics["wrist_pose"] = [float(x) for x in res.best.wrist_pose]
    # what was executed, for the trial's 3-D page: pre-grasp wrist pose and hand
    # configuration, and the commanded closing configuration
    for k in ("pregrasp_pose", "pregrasp_joints", "grasp_joints"):
        if k in res.executed:
            metrics[k] = res.executed[k]
    metrics.update(execution_metrics(ex))
    metrics["reason"] = res.reason
    if ex.get("error"):  # the engine failed (missing file, NaN state): not a grasp result
        raise BackendError(ex.get("reason", "backend error"))
    return {"success": res.success, "metrics": metrics}


#: the campaign runner checks every (method, condition) with this before any trial runs
grasp_trial.validate = validate_grasp_task  # type: ignore[attr-defined]
