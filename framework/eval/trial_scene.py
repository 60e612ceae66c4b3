"""A campaign trial in 3-D: the sensed cloud, the executed grasp and the outcome.

A result store keeps each trial's outcome (success, reason, lift, slip), the executed
wrist pose and, in stores written since the viewer exists, the pre-grasp pose and the
hand configurations (:func:`mantra.eval.grasp_trial.grasp_trial`). It does not keep the
sensed cloud (thousands of points per trial); the grasp trial's sensing is a
deterministic function of the trial's seed and settings, so :func:`trial_scene_data`
senses it again in the same engine, and checks the point count against the stored one.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import MantraError, ValidationError
from mantra.eval.store import ResultStore, TrialRecord


@dataclass
class TrialSceneData:
    record: TrialRecord
    cloud: np.ndarray | None
    spec: Any = None
    hand: Any = None
    notes: list[str] = field(default_factory=list)


def pick_record(store_path: str | Path, trial: str | None = None
                ) -> tuple[TrialRecord, dict[str, Any]]:
    """The record ``trial`` (a key ``method/condition/object/trial``) of a store, or its
    first record; and the campaign spec stored with it."""
    p = Path(store_path)
    if not p.is_file():
        raise ValidationError(f"result store {str(p)!r} does not exist")
    with ResultStore(p) as st:
        records = st.records()
        spec = st.get_meta("spec") or {}
    if not records:
        raise ValidationError(f"result store {str(p)!r} has no trials yet")
    if trial is None:
        return records[0], spec
    by_key = {r.key: r for r in records}
    if trial not in by_key:
        raise ValidationError(
            f"result store {p.name} has no trial {trial!r}; trial ids look like "
            f"{records[0].key!r} (method/condition/object/trial)")
    return by_key[trial], spec


def trial_scene_data(record: TrialRecord, spec: dict[str, Any], *, sense: bool = True
                     ) -> TrialSceneData:
    """Everything the trial page draws; re-senses the cloud when ``sense`` (needs the
    trial's physics engine)."""
    from mantra import registry
    from mantra.eval.grasp_trial import DEFAULTS, sense_object
    from mantra.objects import get_object

    data = TrialSceneData(record, None)
    if spec.get("trial", "grasp") != "grasp":
        data.notes.append(f"trial function {spec.get('trial')!r} is not the grasp trial: "
                          "only its outcome is shown")
        return data
    settings = {**DEFAULTS, **spec.get("settings", {})}
    cond: dict[str, Any] = next((c.get("params", {}) for c in spec.get("conditions", [])
                 if c.get("name") == record.condition), {})
    objects = spec.get("objects", {})
    manifest = objects.get("manifest") if isinstance(objects, dict) else None
    manifest = None if manifest in (None, "default") else manifest
    data.hand = registry.create("hand", settings["hand"], {})
    try:
        data.spec = get_object(record.object, manifest)
    except MantraError as exc:
        data.notes.append(f"object not found ({exc})")
        return data
    if not sense:
        return data
    backend = registry.create("backend", settings["backend"], {})
    try:
        backend.reset()
        oid = backend.load_object(data.spec)
        # the trial's first use of its generator is the sensing (run_grasp_trial)
        data.cloud = sense_object(backend, oid, noise=bool(cond.get("noise", True)),
                                  rng=np.random.default_rng(record.seed),
                                  distance=settings["camera_distance"],
                                  height=settings["camera_height"],
                                  n_views=settings["n_views"])
    finally:
        backend.close()
    n = record.metrics.get("n_points")
    if n is not None and int(n) != len(data.cloud):
        data.notes.append(f"re-sensed cloud has {len(data.cloud)} points, the trial's had "
                          f"{int(n)} (different engine build?)")
    return data


def write_store_trial_page(store_path: str | Path, path: str | Path, trial: str | None = None,
                           *, shared_client: str | Path | None = None) -> Path:
    """Export the page of one trial of a store (see :func:`add_store_trial`)."""
    from mantra.viz import Scene

    rec, spec = pick_record(store_path, trial)
    scene = Scene(port=0, title=f"trial {rec.key}")
    try:
        add_store_trial(scene, rec, spec)
        scene.fit_camera()
        return scene.export_html(path, shared_client)
    finally:
        scene.close()


def add_store_trial(scene: Any, record: TrialRecord, spec: dict[str, Any]) -> TrialSceneData:
    """Draw a stored trial: layers ``object`` (the re-sensed cloud), ``object_mesh`` (the
    object at its rest pose, hidden) and ``trial`` (executed grasp and outcome)."""
    from mantra.geometry import se3
    from mantra.grasp import as_object_model
    from mantra.viz import scenes
    from mantra.viz.files import load_mesh

    data = trial_scene_data(record, spec)
    m = record.metrics
    if data.cloud is not None and len(data.cloud) >= 10:
        radius = float(spec.get("settings", {}).get("feature_radius", 0.01))
        scenes.add_object(scene, as_object_model(data.cloud, radius=radius), "object",
                          label=f"sensed cloud ({len(data.cloud)} points)")
    if data.spec is not None:
        V, F = load_mesh(data.spec.path, data.spec.scale)
        scenes.add_object_mesh(scene, V, F, se3.validate_poses(np.asarray(data.spec.pose)),
                               visible=data.cloud is None)
    outcome = {"success": record.success, **{k: m.get(k) for k in
                                             ("reason", "lift_height_achieved", "slip",
                                              "n_contacts_end")}}
    if record.status == "failed":
        outcome["reason"] = f"the trial failed to run: {(record.error or '').splitlines()[0]}"
    notes = list(data.notes)
    if data.hand is not None and m.get("wrist_pose") is not None:
        grasp_q = m.get("grasp_joints")
        if grasp_q is None:
            grasp_q = data.hand.grasp_configuration()
            notes.append("hand configurations not recorded in this store: the closing "
                         "configuration is the hand's default")
        scenes.add_trial(scene, data.hand, outcome, wrist_pose=m["wrist_pose"],
                         grasp_joints=grasp_q, pregrasp_pose=m.get("pregrasp_pose"),
                         pregrasp_joints=m.get("pregrasp_joints"), note="\n".join(notes))
    else:
        lay = scene.layer("trial", "outcome")
        where = (np.asarray(data.spec.pose, float)[:3] + [0, 0, 0.1]
                 if data.spec is not None else np.zeros(3))
        text = ("SUCCESS" if record.success else
                f"FAILED: {outcome.get('reason') or 'no grasp executed'}")
        lay.label("outcome", "\n".join([text, *notes]), where)
    scene.server.gui.add_markdown(f"trial `{record.key}` (seed {record.seed})")
    return data
