"""Layers of mantra's own data: object models, grasp models, ranked grasps, trials.

Each ``add_*`` function draws one kind of data into a :class:`~mantra.viz.layers.Scene`
as toggleable layers, and, on a live server, adds the GUI controls that go with it (a
slider over the grasp ranking, the expert values of the selected grasp, the link whose
contact likelihood is shown). Exported pages keep every layer and group; the GUI is not
part of a static page, so what a control shows is also in the scene (labels, groups), and
a ranking becomes the page's timeline (``Scene.export_html(step_s=...)``: one grasp after
the other, scrubbed with the playback bar).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from mantra.errors import ValidationError
from mantra.viz.layers import Layer, Scene

#: display budget of a cloud (points drawn; the data are never decimated)
MAX_POINTS = 6000
GRASP_COLOURS = [(230, 60, 40), (240, 150, 30), (200, 200, 40), (90, 180, 90),
                 (60, 150, 220), (150, 90, 210), (220, 90, 170), (120, 120, 120)]


def add_object(scene: Scene, object_model: Any, name: str = "object", *,
               label: str | None = None, max_points: int = MAX_POINTS,
               normal_length: float = 0.006) -> Layer:
    """The object model O(v, r) (section 5.2.1): points coloured by the principal
    curvature k1 (group ``k1``), by k2 (``k2``, hidden) or plain (``plain``, hidden), and
    the normals as short segments (``normals``, hidden).

    Parameters
    ----------
    object_model : ObjectModel
        ``points`` (N, 3), ``normals`` (N, 3), ``curvatures`` (N, 2).
    """
    P = np.asarray(object_model.points, dtype=float)
    N = np.asarray(object_model.normals, dtype=float)
    K = np.asarray(object_model.curvatures, dtype=float)
    lay = scene.layer(name, label or f"{name} ({len(P)} points)")
    groups = {"k1": lay.group("k1"), "k2": lay.group("k2", visible=False),
              "plain": lay.group("plain", visible=False)}
    groups["k1"].points("points", P, values=K[:, 0], max_points=max_points)
    groups["k2"].points("points", P, values=K[:, 1], max_points=max_points)
    groups["plain"].points("points", P, (90, 90, 90), max_points=max_points)
    # normals start hidden: drawn over the points they hide the curvature colours
    lay.group("normals", visible=False).normals("segments", P, N, length=normal_length,
                                                max_points=max_points // 2)
    with scene.gui_folder(f"{name}: colour"):
        dd = scene.server.gui.add_dropdown("colour by", ("k1", "k2", "plain"),
                                           initial_value="k1")

    def show(value: str) -> None:
        for k, g in groups.items():
            g.visible = k == value

    scene.on(dd, show)
    return lay


def contact_log_likelihood(grasp_model: Any, object_model: Any) -> dict[str, np.ndarray]:
    """``log M_i(r)`` (eq. 5.13) of every point's features ``r``, per contact link:
    ``{link: (N,)}``."""
    F = np.asarray(object_model.features, dtype=float)
    return {ln: np.asarray(cm.feature_log_likelihood(F), dtype=float)
            for ln, cm in grasp_model.contact_models.items()}


def add_grasp_model(scene: Scene, grasp_model: Any, demonstration: Any = None,
                    hand: Any = None, *, max_points: int = MAX_POINTS, prefix: str = "",
                    collision: bool = False) -> None:
    """A learnt grasp model in 3-D (the thesis' Fig. 5.2 view): the demonstration cloud,
    the demonstrated hand at each waypoint and, per contact link, the cloud coloured by
    ``log M_i(r)`` (layer ``contact_likelihood``, one group per link, the first shown).

    Parameters
    ----------
    grasp_model : GraspModel
    demonstration : Demonstration, optional
        Its cloud and waypoints (a model file keeps only the path of its demonstration).
    hand : BaseHand, optional
        Default: the registered hand the model was learnt for.
    prefix : str
        Put before the layer names (to show several models side by side).
    collision : bool
        Draw the hand's collision geometry instead of its visual geometry.
    """
    from mantra import registry
    from mantra.grasp import as_object_model

    hand = hand or registry.create("hand", grasp_model.hand, {})
    if demonstration is None:
        lay = scene.layer(f"{prefix}grasp_model", "grasp model")
        lay.label("note", f"grasp model for {grasp_model.hand}: the demonstration file is "
                  "not available, so there is no cloud to show", np.zeros(3))
        return
    radius = float(grasp_model.meta.get("feature_radius", 0.01))
    om = as_object_model(demonstration.points, radius=radius, normals=demonstration.normals)
    add_object(scene, om, f"{prefix}demonstration_cloud", label="demonstration cloud",
               max_points=max_points)
    demo = scene.layer(f"{prefix}demonstration", f"demonstrated hand ({len(demonstration.joints)} "
                                        "waypoints)")
    n = len(demonstration.joints)
    for i, (W, q) in enumerate(zip(demonstration.wrist_poses, demonstration.joints,
                                   strict=True)):
        last = i == n - 1
        demo.hand(f"waypoint_{i:02d}", hand, W, q, color=(90, 150, 230) if last else
                  (150, 170, 200), opacity=None if last else 0.25 + 0.4 * i / max(n - 1, 1),
                  collision=collision)
    if n > 1:
        demo.polyline("wrist_path", np.asarray(demonstration.wrist_poses)[:, :3])
    # each contact link's query frame (ContactModel.query_frame) at the demonstrated grasp:
    # where its query density Q_i is centred, beside the link's URDF frame
    from mantra.geometry import se3
    from mantra.geometry.hand_surface import world_link_poses

    qf = scene.layer(f"{prefix}query_frames", "query frames of the contact links")
    poses = world_link_poses(hand, np.asarray(demonstration.wrist_poses)[-1:],
                             np.asarray(demonstration.joints)[-1:])[0]
    names = list(hand.link_names)
    for ln, cm in grasp_model.contact_models.items():
        s = poses[names.index(ln)]
        f = se3.compose(s[None], np.asarray(cm.query_frame, dtype=float)[None])[0]
        qf.frame(f"{ln}.query_frame", f, axes_length=0.015, axes_radius=0.0008)
        qf.frame(f"{ln}.link_frame", s, axes_length=0.008, axes_radius=0.0005)
        qf.polyline(f"{ln}.offset", np.stack([s[:3], f[:3]]))
    add_contact_likelihood(scene, grasp_model, om, max_points=max_points,
                           name=f"{prefix}contact_likelihood")
    scene.set_visible(f"{prefix}demonstration_cloud", False)


def add_contact_likelihood(scene: Scene, grasp_model: Any, object_model: Any, *,
                           max_points: int = MAX_POINTS,
                           name: str = "contact_likelihood") -> Layer:
    """Layer ``contact_likelihood``: the cloud coloured by each contact link's
    ``log M_i(r)`` (eq. 5.13), one group per link (the first shown), the colour range
    the top 30 nats below the 99th percentile (as :func:`~mantra.grasp.plot_grasps`)."""
    ll = contact_log_likelihood(grasp_model, object_model)
    P = np.asarray(object_model.points, dtype=float)
    cl = scene.layer(name, "contact likelihood log M_i(r)")
    links = list(ll)
    for k, (ln, v) in enumerate(ll.items()):
        finite = v[np.isfinite(v)]
        hi = float(np.percentile(finite, 99)) if len(finite) else 0.0
        lo = max(float(np.percentile(finite, 1)), hi - 30.0) if len(finite) else -1.0
        g = cl.group(ln, visible=k == 0)
        g.points("points", P, values=v, value_range=(lo, hi), max_points=max_points)
        g.label("range", f"log M({ln}): {lo:.1f} (dark) .. {hi:.1f} (yellow)", P.max(axis=0))
    if links:
        with scene.gui_folder(name.replace("_", " ")):
            dd = scene.server.gui.add_dropdown("link", tuple(links), initial_value=links[0])

        def show(value: str) -> None:
            for ln, g in cl.children.items():
                g.visible = ln == value

        scene.on(dd, show)
    return cl


def _grasp_text(rank: int, g: Any) -> str:
    lines = [f"#{rank}  log L = {g.log_value:.2f}  (demonstration {g.model_index})"]
    lines += [f"{k}: {v:.2f}" for k, v in g.expert_log_values.items()]
    return "\n".join(lines)


def add_grasps(scene: Scene, grasps: list[Any], hand: Any, *, top_k: int = 5,
               collision: bool = False, name: str = "grasps") -> Layer:
    """The top ``top_k`` ranked grasps (layer ``grasps``, group ``rank_NN`` each): the
    hand at the pre-grasp (translucent) and the grasp configuration, the reach trajectory
    of the wrist, and a label with ``log L`` and every expert's log value (eq. 5.21).

    On a live server a slider selects the grasp of the ranking (only the best one is
    shown at first) and a text panel lists its expert values; each grasp is also a step
    of the scene's timeline, which an exported page can play.
    """
    lay = scene.layer(name, f"{name} (top {min(top_k, len(grasps))} of {len(grasps)})")
    top = grasps[:top_k]
    for r, g in enumerate(top):
        col = GRASP_COLOURS[r % len(GRASP_COLOURS)]
        grp = lay.group(f"rank_{r:02d}", visible=r == 0)
        grp.hand("pregrasp", hand, g.trajectory[0], g.pregrasp_joints, color=col,
                 opacity=0.3, collision=collision)
        grp.hand("grasp", hand, g.wrist_pose, g.joints, color=col, collision=collision)
        reach = np.stack([w for w, _q in g.execution_waypoints()])[:, :3]
        grp.polyline("reach", reach, col)
        grp.frame("wrist", g.wrist_pose, axes_length=0.02, axes_radius=0.0015)
        grp.label("values", _grasp_text(r, g), reach[0])
    if not top:
        return lay
    for r in range(len(top)):  # an exported page can step through the ranking
        def only(r: int = r) -> None:
            for k, grp in enumerate(lay.children.values()):
                grp.visible = k == r

        scene.add_step(f"{name} #{r}", only)
    with scene.gui_folder(f"{name}: ranking"):
        slider = scene.server.gui.add_slider("rank", min=0, max=max(len(top) - 1, 1), step=1,
                                             initial_value=0, disabled=len(top) == 1)
        show_all = scene.server.gui.add_checkbox("show all top grasps", initial_value=False)
        text = scene.server.gui.add_markdown(_markdown(0, top[0]))

    def refresh(_: Any = None) -> None:
        r = int(slider.value)
        for k, grp in enumerate(lay.children.values()):
            grp.visible = bool(show_all.value) or k == r
        text.content = _markdown(r, top[min(r, len(top) - 1)])

    scene.on(slider, refresh)
    scene.on(show_all, refresh)
    return lay


def _markdown(rank: int, g: Any) -> str:
    rows = "\n".join(f"| {k} | {v:.3f} |" for k, v in g.expert_log_values.items())
    return (f"**grasp #{rank}**: log L = {g.log_value:.3f}\n\n| expert | log value |\n"
            f"|---|---|\n{rows}\n\nwrist [{', '.join(f'{x:.3f}' for x in g.wrist_pose[:3])}]")


def add_object_mesh(scene: Scene, vertices: Any, faces: Any, pose: Any = None, *,
                    name: str = "object_mesh", visible: bool = True) -> Layer:
    """The ground-truth object mesh (e.g. a manifest object at its rest pose)."""
    lay = scene.layer(name, "object mesh (ground truth)", visible=visible)
    lay.mesh("mesh", vertices, faces, (200, 190, 170), pose=pose, opacity=0.6)
    return lay


def outcome_lines(outcome: dict[str, Any]) -> list[str]:
    """The label of an executed grasp (:func:`add_trial`): success or the reason, the
    lift, the slip and the contacts at the end. The slip (the object's motion in the hand
    frame from the closed grip to the end) is shown for a held object only: an object
    left on the table "slips" by the whole lift."""
    ok = bool(outcome.get("success"))
    lines = ["SUCCESS" if ok else f"FAILED: {outcome.get('reason') or 'no reason recorded'}"]
    if outcome.get("lift_height_achieved") is not None:
        lines.append(f"lift {float(outcome['lift_height_achieved']) * 1000:.1f} mm")
    if outcome.get("slip") is not None:
        lines.append(f"slip {float(outcome['slip']) * 1000:.1f} mm in the hand" if ok
                     else "slip not measured: the object was not held")
    if outcome.get("n_contacts_end") is not None:
        lines.append(f"{int(outcome['n_contacts_end'])} contacts at the end")
    return lines


def add_trial(scene: Scene, hand: Any, outcome: dict[str, Any], *, wrist_pose: Any,
              grasp_joints: Any, pregrasp_pose: Any = None, pregrasp_joints: Any = None,
              note: str = "") -> Layer:
    """An executed grasp and its outcome (layer ``trial``): the hand at the executed
    pre-grasp and grasp, the approach, and a label with success, reason, lift and slip.

    Parameters
    ----------
    outcome : dict
        ``success`` (bool) and, when known, ``reason``, ``lift_height_achieved`` (m),
        ``slip`` (m), ``n_contacts_end``.
    """
    ok = bool(outcome.get("success"))
    col = (60, 180, 80) if ok else (220, 60, 50)
    lay = scene.layer("trial", "executed grasp and outcome")
    lay.hand("grasp", hand, wrist_pose, grasp_joints, color=col)
    if pregrasp_pose is not None and pregrasp_joints is not None:
        lay.hand("pregrasp", hand, pregrasp_pose, pregrasp_joints, color=col, opacity=0.3)
        lay.polyline("approach", np.stack([np.asarray(pregrasp_pose)[:3],
                                           np.asarray(wrist_pose)[:3]]), col)
    lines = outcome_lines(outcome)
    if note:
        lines.append(note)
    lay.label("outcome", "\n".join(lines), np.asarray(wrist_pose, float)[:3] + [0, 0, 0.03])
    scene.server.gui.add_markdown("**outcome**: " + "; ".join(lines))
    return lay


# -- layers of the next capabilities (active vision, pushing) ---------------------------

def add_occupancy(scene: Scene, occupied: Any, unknown: Any = None, *, voxel_size: float,
                  name: str = "occupancy") -> Layer:
    """An occupancy map (chapter 6): occupied voxel centres ``(n, 3)`` as opaque cubes
    (group ``occupied``) and unknown ones ``(m, 3)`` as faint cubes (``unknown``)."""
    lay = scene.layer(name, f"occupancy map ({voxel_size * 1000:.0f} mm voxels)")
    occ = np.asarray(occupied, dtype=float).reshape(-1, 3)
    if len(occ):
        lay.group("occupied").voxels("cells", occ, voxel_size, (200, 80, 60))
    if unknown is not None and len(np.asarray(unknown).reshape(-1, 3)):
        lay.group("unknown").voxels("cells", unknown, voxel_size, (150, 150, 170),
                                    opacity=0.15)
    return lay


def add_views(scene: Scene, chosen: Any, candidates: Any = None, *, name: str = "views",
              fov: float = 1.0, scale: float = 0.04) -> Layer:
    """The view sphere (chapter 6): candidate camera poses ``(m, 7)`` as small grey
    frustums (group ``candidates``, hidden) and the chosen views ``(n, 7)`` numbered in
    the order they were taken, joined by the camera path (group ``chosen``)."""
    lay = scene.layer(name, "views (chosen, in order)")
    if candidates is not None and len(np.asarray(candidates).reshape(-1, 7)):
        lay.group("candidates", visible=False).cameras(
            "cameras", candidates, fov=fov, scale=scale * 0.6, color=(160, 160, 160),
            numbered=False)
    lay.group("chosen").cameras("cameras", chosen, fov=fov, scale=scale)
    return lay


def add_push(scene: Scene, mean: Any, std: Any, *, name: str = "push",
             n_sigma: float = 2.0, z: float = 0.0, target: Any = None,
             color: Any = (220, 120, 0)) -> Layer:
    """A predicted push trajectory (chapter 7): the mean object positions ``(T, 2)`` (on
    the table, at height ``z``) or ``(T, 3)`` as a polyline and a tube of radius
    ``n_sigma`` times the predicted standard deviation ``(T,)`` (or the largest of
    ``(T, d)``) around it; an optional ``target`` position."""
    M = np.asarray(mean, dtype=float)
    if M.ndim != 2 or M.shape[1] not in (2, 3):
        raise ValidationError(f"push mean must have shape (T, 2) or (T, 3); got {M.shape}")
    if M.shape[1] == 2:
        M = np.concatenate([M, np.full((len(M), 1), z)], axis=1)
    S = np.asarray(std, dtype=float)
    r = n_sigma * (S.max(axis=1) if S.ndim == 2 else S.reshape(-1))
    lay = scene.layer(name, f"push trajectory (+-{n_sigma:g} sigma)")
    lay.polyline("mean", M, color)
    lay.tube("uncertainty", M, np.maximum(r, 1e-4), color, opacity=0.25)
    if target is not None:
        t = np.asarray(target, dtype=float).reshape(-1)
        t3 = np.append(t, z) if len(t) == 2 else t
        lay.frame("target", np.concatenate([t3, [0, 0, 0, 1.0]]), axes_length=0.03)
    return lay
