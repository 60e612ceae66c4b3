"""Recording a grasp demonstration for any hand (``mantra grasp record``).

A demonstration (thesis section 5.5) is a hand trajectory ending in a grasp of an object
cloud. :func:`record_demonstration` builds one kinematically for any installed hand: the
wrist pose follows from the approach direction and the hand's own geometry (forward
kinematics of its contact links, not hand-computed offsets), and the fingers pre-shape and
close until contact with :func:`mantra.grasp.demo_builder.approach_demonstration`.
:func:`demonstration_lifts` replays the demonstration in simulation (reach, close, lift,
hold) to check that it lifts the object.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from mantra.errors import ValidationError
from mantra.geometry.hand_penetration import HandPenetration, PointCloud
from mantra.grasp.demo_builder import approach_demonstration
from mantra.grasp.demonstration import Demonstration
from mantra.interfaces.expert import GraspBatch

#: approach directions: the world direction the hand moves along (its +z axis) and the
#: world direction of the wrist's x axis (for grippers: the closing axis)
APPROACHES: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "top": ((0.0, 0.0, -1.0), (1.0, 0.0, 0.0)),
    "side": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
}


def approach_rotation(approach: str, yaw: float = 0.0) -> np.ndarray:
    """Wrist orientation (quaternion ``(4,)``, xyzw) approaching along ``approach``
    (:data:`APPROACHES`), turned by ``yaw`` (rad) about the approach axis."""
    if approach not in APPROACHES:
        raise ValidationError(f"unknown approach {approach!r}; allowed: {', '.join(APPROACHES)}")
    z, x = (np.asarray(v, float) for v in APPROACHES[approach])
    R = np.stack([x, np.cross(z, x), z], axis=1)  # columns: the wrist's x, y, z in the world
    return (Rotation.from_matrix(R) * Rotation.from_euler("z", yaw)).as_quat()


def _moving_contact_links(hand: Any, closed: Any = None) -> list[str]:
    """The contact links that closing moves (from the pre-grasp actuation to ``closed``,
    default the hand's grasp actuation, by more than 1 mm): the fingers that grasp, not
    the palm nor a finger the synergies (or a ``closed`` that leaves it at its pre-shape)
    leave still; all contact links if none moves."""
    n = hand.n_actuated
    a0 = np.asarray(hand.pregrasp_actuation or (0.0,) * n, float)
    a1 = np.asarray(hand.grasp_actuation or (1.0,) * n, float) if closed is None else (
        np.asarray(closed, float))
    fk0 = hand.forward_kinematics(hand.actuation_to_joints(a0))[0]
    fk1 = hand.forward_kinematics(hand.actuation_to_joints(a1))[0]
    moving = [lk for lk in hand.contact_links
              if np.linalg.norm(fk1[hand.link_index(lk), :3] - fk0[hand.link_index(lk), :3])
              > 1e-3]
    return moving or list(hand.contact_links)


def _link_surfaces(hand: Any, actuation: Any, links: list[str], n_per_link: int
                   ) -> dict[str, np.ndarray]:
    q = hand.actuation_to_joints(np.asarray(actuation, float))
    out = {}
    for link in links:
        p, _ = hand.sample_link_surface(link, n_per_link, np.random.default_rng(0))
        out[link] = hand.link_points_in_wrist(q, link, p)[0][0]
    return out


def hand_reach(hand: Any, actuation: Any, n_per_link: int = 256) -> float:
    """How far (m) any contact link reaches along the approach axis at ``actuation``:
    the largest wrist-frame z of their collision surfaces (what must clear the table)."""
    pts = _link_surfaces(hand, actuation, list(hand.contact_links), n_per_link)
    return float(max(p[:, 2].max() for p in pts.values()))


def finger_reach(hand: Any, actuation: Any, n_per_link: int = 256, closed: Any = None
                 ) -> float:
    """How far (m) the fingers reach along the approach axis (+z of the wrist) with the
    hand at ``actuation``: the median over the moving contact links of the largest
    wrist-frame z of their collision surfaces (FK).

    The median, not the farthest link: a hand whose opposed thumb sticks out in front
    of the others (Allegro, DLR/HIT II) would otherwise measure ``depth`` from the thumb
    alone, and a parallel gripper's fingers all reach alike. The moving links are those
    that closing towards ``closed`` (default: the hand's grasp actuation) moves: a pinch
    measures the depth from its own two fingers, not from the ones it leaves open.
    """
    pts = _link_surfaces(hand, actuation, _moving_contact_links(hand, closed), n_per_link)
    return float(np.median([p[:, 2].max() for p in pts.values()]))


def grasp_centre(hand: Any, actuation: Any = None, n_per_link: int = 128) -> np.ndarray:
    """Where the closed fingers meet: the centroid ``(3,)``, in the wrist frame, of the
    moving contact links' surfaces at ``actuation`` (default: the hand's
    ``grasp_actuation``). A parallel gripper's is midway between its pads; a hand with
    an opposed thumb has it between the thumb and the fingers, not at the palm centre."""
    a = (hand.grasp_actuation or (1.0,) * hand.n_actuated) if actuation is None else actuation
    # the links this closing moves: a pinch's two fingers, not the three it leaves open
    pts = _link_surfaces(hand, a, _moving_contact_links(hand, a), n_per_link)
    return np.concatenate(list(pts.values())).mean(axis=0)


def _free_depth(hand: Any, points: np.ndarray, normals: np.ndarray, rot: np.ndarray,
                centre: np.ndarray, d: np.ndarray, s_grid: np.ndarray, q: np.ndarray) -> float:
    """Deepest advance ``s`` along ``d`` (in ``s_grid``, increasing) at which the hand in
    configuration ``q`` does not penetrate the cloud, starting from the first (free) value."""

    W = np.array([[*(centre + s * d), *rot] for s in s_grid])
    poses = GraspBatch(W, np.repeat(q[None], len(W), axis=0)).world_link_poses(hand)
    pen = HandPenetration(n_per_link=96).depth(hand, PointCloud(points, normals), poses).max(
        axis=1)
    bad = np.nonzero(pen > 0)[0]
    return float(s_grid[-1] if len(bad) == 0 else s_grid[max(int(bad[0]) - 1, 0)])


def record_demonstration(hand: Any, points: Any, normals: Any, *, approach: str = "top",
                         yaw: float = 0.0, depth: float = 0.03, height: float | None = None,
                         table_height: float | None = 0.0, table_clearance: float = 0.005,
                         retreat: float = 0.1, preshape_margin: float | None = None,
                         adaptive: bool = False, closed_actuation: Any = None,
                         ) -> Demonstration:
    """A demonstration of ``hand`` grasping the cloud from ``approach``.

    The closed fingers' meeting point (:func:`grasp_centre`) goes on the line through the
    cloud's centre along the approach axis (``approach="side"``: at ``height``, default the
    cloud's mid-height) and the wrist advances along the approach axis until its
    fingertips are ``depth`` m beyond the first point of the object they meet, computed
    from the hand's forward kinematics at the pre-grasp actuation (:func:`finger_reach`,
    the fingers' median reach); it stops earlier
    if the open hand would penetrate the cloud, and its fingertips stay ``table_clearance``
    above the table. The hand then closes until contact with the object, no link going
    below the table (:func:`~mantra.grasp.demo_builder.approach_demonstration`).

    Parameters
    ----------
    hand : URDFHand
    points, normals : arrays of shape (N, 3)
        Object cloud in the world frame (the object standing on the table ``z = 0``).
    approach : {"top", "side"}
        Top: down along world -z, wrist x along world x. Side: along world +x, wrist x
        along world y (a parallel gripper closes horizontally).
    yaw : float
        Rotation (rad) of the hand about the approach axis.
    depth : float
        How far (m) the fingertips go past the object's first surface.
    height : float, optional
        Side approach: world z of the wrist (default: the cloud's mid-height).
    table_height : float or None
        The table plane; ``None``: no table.
    retreat, preshape_margin, adaptive, closed_actuation
        As in :func:`~mantra.grasp.demo_builder.approach_demonstration` (the actuation
        the fingers close towards; default ``hand.grasp_actuation``).

    Returns
    -------
    Demonstration
    """
    P = np.asarray(points, float)
    N = np.asarray(normals, float)
    if P.ndim != 2 or P.shape[1] != 3 or len(P) < 10 or N.shape != P.shape:
        raise ValidationError(f"record_demonstration needs points and normals of shape (N, 3), "
                              f"N >= 10; got {P.shape} and {N.shape}")
    if not depth >= 0:
        raise ValidationError(f"depth must be >= 0 (m); got {depth}")
    if closed_actuation is not None:
        closed_actuation = np.asarray(closed_actuation, float).reshape(-1)
        if closed_actuation.shape != (hand.n_actuated,) or not (
                np.all(closed_actuation >= 0) and np.all(closed_actuation <= 1)):
            raise ValidationError(
                f"closed_actuation must be {hand.n_actuated} values in [0, 1], one per DoA "
                f"{list(hand.doa_names)}; got {closed_actuation.tolist()}")
    rot = approach_rotation(approach, yaw)
    d = np.asarray(APPROACHES[approach][0], float)
    lo, hi = P.min(axis=0), P.max(axis=0)
    centre = 0.5 * (lo + hi)
    if approach == "side" and height is not None:
        centre[2] = float(height)
    centre -= d * float(centre @ d)  # the line through the centre, along d
    # the closed fingers' meeting point (not the wrist, nor the palm centre) goes on that
    # line: anthropomorphic hands have it off the wrist's z axis (fingers along +y), and a
    # hand with an opposed thumb between the thumb and the fingers
    gc = grasp_centre(hand, closed_actuation)
    centre -= Rotation.from_quat(rot).apply(np.r_[gc[:2], 0.0])
    a_open = np.asarray(hand.pregrasp_actuation or (0.0,) * hand.n_actuated, float)
    reach = finger_reach(hand, a_open, closed=closed_actuation)
    entry = float((P @ d).min())  # first object point met along d
    s_target = entry - reach + depth  # wrist advance: fingertips `depth` past the entry
    if table_height is not None and d[2] < 0:  # every link above the table
        s_target = min(s_target, -(table_height + table_clearance + hand_reach(hand, a_open)))
    span = float(np.linalg.norm(hi - lo))
    s_grid = np.linspace(entry - reach - span - 0.2, s_target, 601)
    s_free = _free_depth(hand, P, N, rot, centre, d, s_grid, hand.actuation_to_joints(a_open)[0])
    wrist = np.r_[centre + min(s_target, s_free) * d, rot]
    demo = approach_demonstration(hand, P, N, wrist, retreat=retreat, open_actuation=a_open,
                                  closed_actuation=closed_actuation, adaptive=adaptive,
                                  preshape_margin=preshape_margin, table_height=table_height)
    demo.source = f"<mantra grasp record: {hand.name}, {approach} approach>"
    return demo


#: the options of :func:`record_demonstration` a hand may declare in ``record_options``
#: (``yaw`` in degrees), and ``object``: the manifest object of ``mantra hand check``
RECORD_OPTIONS = ("approach", "yaw", "depth", "height", "preshape_margin", "adaptive",
                  "closed_actuation", "object")


def hand_record_options(hand: Any) -> dict[str, Any]:
    """The recording options ``hand`` declares (``URDFHand.record_options``), checked.

    Raises
    ------
    ValidationError
        An option :func:`record_demonstration` does not take.
    """
    opts = dict(getattr(hand, "record_options", {}) or {})
    unknown = sorted(set(opts) - set(RECORD_OPTIONS))
    if unknown:
        raise ValidationError(
            f"hand {getattr(hand, 'name', hand)!r} declares unknown record_options {unknown}; "
            f"allowed: {', '.join(RECORD_OPTIONS)}")
    return opts


def record_with_hand_options(hand: Any, points: Any, normals: Any, **overrides: Any
                             ) -> Demonstration:
    """:func:`record_demonstration` with the hand's declared ``record_options``, each
    overridden by a keyword not ``None`` (``yaw`` in degrees; ``object`` is ignored)."""
    import math

    opts = hand_record_options(hand)
    opts.update({k: v for k, v in overrides.items() if v is not None})
    opts.pop("object", None)
    if "yaw" in opts:
        opts["yaw"] = math.radians(float(opts["yaw"]))
    return record_demonstration(hand, points, normals, **opts)


def demonstration_plan(hand: Any, demo: Demonstration, squeeze: float = 1.0
                       ) -> tuple[tuple[np.ndarray, np.ndarray], np.ndarray, np.ndarray]:
    """What the engine is sent to replay ``demo``, in the form of
    :func:`mantra.grasp.execution.synthesised_plan`: its waypoints (wrist poses and
    joints up to the grasp), its grasp joints, and the squeeze that
    ``mantra grasp execute`` applies to every grasp
    (:func:`~mantra.grasp.execution.squeeze_target`)."""
    from mantra.grasp.execution import squeeze_target

    traj = (np.asarray(demo.wrist_poses[:-1], float), np.asarray(demo.joints[:-1], float))
    q = np.asarray(demo.joints[-1], float)
    return traj, q, squeeze_target(hand, q, squeeze)


def demonstration_lifts(backend: Any, spec: Any, hand: Any, demo: Demonstration,
                        lift_height: float = 0.2, hold_s: float = 2.0,
                        squeeze: float = 1.0) -> Any:
    """Replay ``demo`` on object ``spec`` in ``backend`` as ``mantra grasp execute``
    executes a grasp: reach along its waypoints, close to its grasp joints, squeeze
    (:func:`demonstration_plan`), lift ``lift_height`` and hold ``hold_s``. One execution
    path for recording, checking and executing: a demonstration that passes here is
    executed the same way everywhere else.

    Returns
    -------
    mantra.grasp.execution.GraspOutcome
    """
    from mantra.grasp.execution import grasp_trial

    traj, q, qs = demonstration_plan(hand, demo, squeeze)
    return grasp_trial(backend, spec, hand, traj, q, q_squeeze=qs,
                       lift_height=lift_height, hold_s=hold_s)
