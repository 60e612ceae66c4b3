"""Conformance checks of ``hand`` components (registered for every hand plugin).

The FK oracle is pybullet (imported inside the check): the same URDF loaded with a fixed
base at the identity, link frames from ``getLinkState(..., computeForwardKinematics=1)``.
"""

from __future__ import annotations

import numpy as np

from mantra.errors import KinematicsError
from mantra.kinematics import KinematicTree, parse_urdf_string, write_urdf
from mantra.kinematics.pybullet_oracle import PybulletFK
from mantra.testing.checks import register_check

_RNG_SEED = 20190101


def _quat_close(a: np.ndarray, b: np.ndarray) -> float:
    """Largest component difference of quaternions, up to the q/-q sign."""
    return float(np.max(np.minimum(np.abs(a - b).max(-1), np.abs(a + b).max(-1))))


def _random_q(hand, n: int) -> np.ndarray:
    return hand.sample_configurations(n, np.random.default_rng(_RNG_SEED))


@register_check("hand")
def check_hand_names(cls: type) -> None:
    """joint_names are unique movable joints; link_names are every URDF link; FK shape."""
    hand = cls()
    jn, ln = hand.joint_names, hand.link_names
    assert len(set(jn)) == len(jn) and len(set(ln)) == len(ln), "duplicate names"
    assert len(jn) >= 1, "a hand has at least one movable joint"
    model = hand.model
    assert set(ln) == {lk.name for lk in model.links}, "link_names must list every URDF link"
    movable = {j.name for j in model.joints if j.type in ("revolute", "continuous", "prismatic")}
    assert set(jn) == movable, "joint_names must list every movable joint (mimic ones too)"
    lim = hand.joint_limits
    assert lim.shape == (len(jn), 2) and np.all(lim[:, 0] <= lim[:, 1])
    out = hand.forward_kinematics(np.zeros(len(jn)))
    assert out.shape == (1, len(ln), 7), f"single q must be promoted to (1, n_links, 7); got {out.shape}"
    assert np.allclose(out[0, hand.link_index(hand.base_link)], [0, 0, 0, 0, 0, 0, 1]), \
        "the base link frame is the FK reference frame"


@register_check("hand")
def check_hand_fk_matches_pybullet(cls: type) -> None:
    """FK of every link equals pybullet's for the same URDF to 1e-6 at random configurations."""

    hand = cls()
    q = _random_q(hand, 25)
    ours = hand.forward_kinematics(q)
    with PybulletFK(hand.urdf_path, hand.joint_names, hand.link_names) as oracle:
        ref = oracle.link_poses(q)
    dp = float(np.abs(ours[..., :3] - ref[..., :3]).max())
    dq = _quat_close(ours[..., 3:], ref[..., 3:])
    assert dp < 1e-6 and dq < 1e-6, f"FK differs from pybullet: position {dp:.2e} m, quaternion {dq:.2e}"


@register_check("hand")
def check_hand_batch_consistency(cls: type) -> None:
    """B = 1 (each configuration alone) gives the same poses as B = N."""
    hand = cls()
    q = _random_q(hand, 7)
    batch = hand.forward_kinematics(q)
    loop = np.concatenate([hand.forward_kinematics(qi) for qi in q])
    assert np.allclose(batch, loop, atol=1e-12), "batched FK differs from one-by-one FK"


@register_check("hand")
def check_hand_joint_limits_respected(cls: type) -> None:
    """Sampled configurations, pre-grasp and grasp configurations lie inside the joint limits."""
    hand = cls()
    lim = hand.joint_limits
    q = hand.sample_configurations(500, np.random.default_rng(_RNG_SEED))
    assert q.shape == (500, hand.n_joints)
    assert np.all(q >= lim[:, 0]) and np.all(q <= lim[:, 1]), "samples outside the joint limits"
    for name in ("pregrasp_configuration", "grasp_configuration"):
        qc = getattr(hand, name)()
        assert qc.shape == (hand.n_joints,), f"{name}() must have shape (n_joints,)"
        assert np.all(qc >= lim[:, 0] - 1e-12) and np.all(qc <= lim[:, 1] + 1e-12), \
            f"{name}() is outside the joint limits"
    assert not np.allclose(hand.pregrasp_configuration(), hand.grasp_configuration()), \
        "pre-grasp and grasp configurations must differ"


@register_check("hand")
def check_hand_synergy_within_limits(cls: type) -> None:
    """actuation_to_joints maps [0, 1]^n_doa inside the limits and honours URDF mimic joints."""
    hand = cls()
    m = hand.n_actuated
    assert m >= 1, "a hand has at least one DoA"
    g = np.random.default_rng(_RNG_SEED)
    a = np.concatenate([g.uniform(size=(200, m)), np.zeros((1, m)), np.ones((1, m))])
    q = hand.actuation_to_joints(a)
    lim = hand.joint_limits
    assert q.shape == (len(a), hand.n_joints)
    assert np.all(q >= lim[:, 0] - 1e-12) and np.all(q <= lim[:, 1] + 1e-12), \
        "synergy map leaves the joint limits"
    assert np.allclose(hand.actuation_to_joints(a[0]), q[:1]), "single actuation not promoted"
    for j in hand.model.joints:
        if j.mimic_joint is not None:
            qj, qm = q[:, hand.joint_index(j.name)], q[:, hand.joint_index(j.mimic_joint)]
            assert np.allclose(qj, j.mimic_multiplier * qm + j.mimic_offset, atol=1e-9), \
                f"synergy map breaks mimic joint {j.name!r}"
    for bad in (np.full((1, m), np.nan), np.ones((1, m + 1)), np.full((1, m), 2.0)):
        try:
            hand.actuation_to_joints(bad)
        except KinematicsError:
            pass
        else:
            raise AssertionError(f"actuation {bad.tolist()} was accepted")


@register_check("hand")
def check_hand_rejects_bad_input(cls: type) -> None:
    """Unknown link/joint names, wrong-length and NaN joint vectors raise KinematicsError."""
    hand = cls()
    n = hand.n_joints

    def raises(fn, *args, contains: str = "") -> None:
        try:
            fn(*args)
        except KinematicsError as exc:
            assert contains in str(exc), f"error {exc} does not mention {contains!r}"
        else:
            raise AssertionError(f"{fn.__name__}{args!r} did not raise KinematicsError")

    raises(hand.link_index, "no_such_link", contains="no_such_link")
    raises(hand.joint_index, "no_such_joint", contains="no_such_joint")
    raises(hand.sample_link_surface, "no_such_link", 3, contains="no_such_link")
    raises(hand.forward_kinematics, np.zeros(n + 1), contains=str(n))
    q = np.zeros((2, n))
    q[1, n - 1] = np.nan
    raises(hand.forward_kinematics, q, contains=hand.joint_names[n - 1])


@register_check("hand")
def check_hand_contact_surfaces(cls: type) -> None:
    """Contact links exist, have collision geometry; samples are on it with unit outward normals."""
    hand = cls()
    assert hand.contact_links, "contact_links must name the links that can touch objects"
    hand.link_index(hand.palm_link)
    hand.palm_pose()
    for link in hand.contact_links:
        p, d = hand.sample_link_surface(link, 64, np.random.default_rng(_RNG_SEED))
        assert p.shape == (64, 3) and d.shape == (64, 3)
        assert np.allclose(np.linalg.norm(d, axis=1), 1.0), f"normals of {link!r} not unit"
        # outward: moving along the normal leaves the element (farther from its centre)
        c = np.mean(p, axis=0)
        assert np.mean(np.sum((p - c) * d, axis=1) > 0) > 0.6, f"normals of {link!r} not outward"
        p2, _ = hand.sample_link_surface(link, 64, np.random.default_rng(_RNG_SEED))
        assert np.array_equal(p, p2), "sample_link_surface is not deterministic given rng"


@register_check("hand")
def check_hand_urdf_round_trip(cls: type) -> None:
    """Writing the parsed model back to URDF and re-parsing it gives the same FK and limits."""

    hand = cls()
    text = write_urdf(hand.model)
    again = KinematicTree(parse_urdf_string(text, hand.urdf_path))
    assert again.joint_names == hand.joint_names and again.link_names == hand.link_names
    assert np.allclose(again.joint_limits, hand.joint_limits)
    q = _random_q(hand, 10)
    assert np.allclose(again.forward_kinematics(q), hand.forward_kinematics(q), atol=1e-12), \
        "FK changed in the URDF round trip"
    geo = {lk.name: [(g.kind, g.size, g.radius, g.length) for g in lk.collisions]
           for lk in hand.model.links}
    geo2 = {lk.name: [(g.kind, g.size, g.radius, g.length) for g in lk.collisions]
            for lk in again.model.links}
    assert geo == geo2, "collision geometry changed in the URDF round trip"


# -- conventions synthesis relies on ----------------------------------------------------
# A hand can pass every check above and still never grasp: the approach axis, the palm
# frame and the closing direction are conventions (docs/writing-a-hand.md), not URDF
# validity. These checks say, in plain language, which one a hand breaks.

#: how far (m) a contact surface may lie behind the palm plane and still count as in front
_PALM_TOL = 0.01


def _contact_points(hand, q: np.ndarray) -> dict[str, np.ndarray]:
    """Surface samples ``(128, 3)`` of every contact link in the wrist frame at ``q``."""
    out = {}
    for link in hand.contact_links:
        p, _ = hand.sample_link_surface(link, 128, np.random.default_rng(_RNG_SEED))
        out[link] = hand.link_points_in_wrist(q, link, p)[0][0]
    return out


def _fixed_to_base(hand, link: str) -> bool:
    return not hand.tree._ancestors[hand.link_index(link)].any()


def _root_hint(hand) -> str:
    """Advice when the URDF's root is not the hand's base: a root without collision
    geometry (a ``world`` link with helper joints) names the first link that has some."""
    if not getattr(hand, "wrist_link", None) and not hand.collision_geometry(hand.base_link):
        carriers = [lk for lk in hand.link_names if hand.collision_geometry(lk)]
        if carriers:
            return (f"; the URDF's root {hand.base_link!r} has no geometry: if it is a "
                    f"helper (a floating 'world' link), declare wrist_link = "
                    f"{carriers[0]!r} (the hand's base) on the plugin class")
    return ""


_PALM_DECLARE = ("declare palm_position = (x, y, z), the palm centre in the wrist link's "
                 "frame, and a new palm_link name (e.g. 'mantra_palm') on the plugin class, "
                 "instead of editing the URDF")


@register_check("hand")
def check_hand_palm_frame(cls: type) -> None:
    """The palm link is fixed to the base, has the wrist frame's axes and is not behind it."""
    hand = cls()
    assert hand.palm_link in hand.link_names, (
        f"palm_link {hand.palm_link!r} is not a link of the URDF (links: {hand.link_names}); "
        f"{_PALM_DECLARE}")
    assert _fixed_to_base(hand, hand.palm_link), (
        f"palm_link {hand.palm_link!r} moves with the joints; it must be fixed to the "
        f"hand's base {hand.base_link!r}: {_PALM_DECLARE}{_root_hint(hand)}")
    pp = hand.palm_pose()
    assert _quat_close(pp[3:], np.array([0.0, 0.0, 0.0, 1.0])) < 1e-6, (
        f"the palm frame {hand.palm_link!r} is rotated with respect to the wrist frame "
        f"(quaternion {np.round(pp[3:], 4).tolist()}): its z axis must be the approach "
        f"axis; {_PALM_DECLARE} (and approach_axis / finger_axis if the wrist link's own "
        f"axes are not mantra's)")
    assert pp[2] >= -1e-9, (
        f"the palm {hand.palm_link!r} is behind the wrist (z = {pp[2]:.4f} m); the approach "
        f"axis is +z of the wrist frame, so the palm centre must have z >= 0 (if the hand "
        f"approaches along another axis of its base link, declare approach_axis)")


@register_check("hand")
def check_hand_inertials(cls: type) -> str | None:
    """Every link of the hand has an inertial an engine can use: a positive mass and a
    tensor some rigid body has. PyBullet loads a link without ``<inertial>`` as 1 kg with
    unit inertia, so fingers never reach their targets; published URDFs often carry
    tensors that break the triangle inequality. Returns what the hand's declared
    ``inertial_fix`` changed."""
    from mantra.kinematics.hand_adapter import DEFAULT_LINK_DENSITY, inertial_problems

    hand = cls()
    if not hasattr(hand, "source_urdf_path"):
        return None
    fixed = [c for c in getattr(hand.adaptation, "changes", [])
             if c.startswith("inertials from")]
    left = inertial_problems(hand.urdf_path, list(hand.link_names))
    if left:
        src = inertial_problems(hand.source_urdf_path, list(hand.link_names))
        raise AssertionError(
            f"links {', '.join(str(p) for p in (src or left))} have no usable <inertial>: "
            f"PyBullet loads a missing one as 1 kg with unit inertia, and an impossible "
            f"tensor makes the joints jitter or explode. Declare inertial_fix = "
            f"'collision_volume' on the plugin class (mass from the collision volume at "
            f"link_density, {getattr(cls, 'link_density', DEFAULT_LINK_DENSITY):g} kg/m^3 now; published "
            f"masses are kept and only their tensors replaced), or give the links "
            f"inertials")
    return fixed[0] if fixed else None


def _palm_tolerance(hand) -> float:
    """How far (m) a finger may lie behind the palm plane and count as in front of it:
    :data:`_PALM_TOL`, or a quarter of the contact links' extent along the approach axis
    when that is larger (a thick or slanted palm)."""
    pts = np.concatenate(list(_contact_points(hand, hand.pregrasp_configuration()).values()))
    return max(_PALM_TOL, 0.25 * float(np.ptp(pts[:, 2])))


@register_check("hand")
def check_hand_approach_axis(cls: type) -> None:
    """The fingers are in front of the palm along +z (the approach axis), open and closed,
    and a palm contact link faces +z with its broad face (a hand whose fingers point
    along +z, which would approach fingertips first, has its palm facing sideways)."""
    hand = cls()
    z_palm = float(hand.palm_pose()[2])
    tol = _palm_tolerance(hand)
    for label, q in (("pre-grasp", hand.pregrasp_configuration()),
                     ("grasp", hand.grasp_configuration())):
        pts = _contact_points(hand, q)
        behind = [lk for lk, p in pts.items()
                  if p[:, 2].max() < z_palm - tol and not _fixed_to_base(hand, lk)]
        assert not behind, (
            f"in the {label} configuration the contact links {behind} are entirely behind the "
            f"palm (wrist z < {z_palm - tol:.3f} m): the approach axis must be +z of the "
            f"wrist frame, with the fingers on the +z side; if the hand's base link has "
            f"another convention, declare approach_axis (and finger_axis) on the plugin "
            f"class")
        c = np.concatenate(list(pts.values())).mean(axis=0)
        # a flat open hand has its fingers in the palm plane: only the closed hand must wrap
        # the space in front of the palm
        assert label == "pre-grasp" or c[2] >= z_palm - tol, (
            f"in the {label} configuration the contact surfaces' centre is behind the palm "
            f"(z = {c[2]:.3f} m < palm z = {z_palm:.3f} m): objects are grasped in front of the "
            f"palm, along +z of the wrist frame")
    # a palm touches objects with its broad face, which faces the approach axis; a hand
    # whose fingers point along +z (a published Allegro's base frame) has its palm's broad
    # face sideways, and would approach fingertips first
    for lk in hand.contact_links:
        if not _fixed_to_base(hand, lk):
            continue
        p, nrm = hand.sample_link_surface(lk, 2000, np.random.default_rng(_RNG_SEED))
        _, nw = hand.link_points_in_wrist(np.zeros(hand.n_joints), lk, p, nrm)
        nw = np.asarray(nw).reshape(-1, 3)
        frac = [float((np.abs(nw[:, k]) > 0.7).mean()) for k in range(3)]
        broad = "xyz"[int(np.argmax(frac))]
        assert frac[2] >= max(frac[:2]), (
            f"the palm contact link {lk!r} has its broad face along the wrist's {broad} axis "
            f"({frac[int(np.argmax(frac))]:.0%} of its surface faces +-{broad}, "
            f"{frac[2]:.0%} faces +-z): the palm must face the approach axis +z. If the "
            f"fingers point along +z of the base link, declare approach_axis = the palm "
            f"normal and finger_axis = the fingers' direction, in the base link's frame")


@register_check("hand")
def check_hand_closing_direction(cls: type) -> None:
    """Going from the pre-grasp to the grasp configuration brings the contact links together."""
    hand = cls()
    moving = [lk for lk in hand.contact_links if not _fixed_to_base(hand, lk)]
    assert moving, (f"every contact link {list(hand.contact_links)} is fixed to the base: "
                    f"list the finger links that touch the object in contact_links")

    def spread(q: np.ndarray) -> float:
        pts = _contact_points(hand, q)
        m = np.array([pts[lk].mean(axis=0) for lk in hand.contact_links])
        return float(np.mean(np.linalg.norm(m - m.mean(axis=0), axis=1)))

    s_open = spread(hand.pregrasp_configuration())
    s_closed = spread(hand.grasp_configuration())
    assert s_closed < 0.95 * s_open, (
        f"closing does not bring the contact links together (their spread goes from "
        f"{s_open * 1000:.1f} mm pre-grasp to {s_closed * 1000:.1f} mm closed): check the signs "
        f"of the synergies (actuation 0 = open, 1 = closed), open_configuration and "
        f"pregrasp_actuation/grasp_actuation")


@register_check("hand")
def check_hand_contact_links_reachable(cls: type) -> None:
    """Every contact link is fixed to the base or moved by a DoA; every DoA moves a contact link."""
    hand = cls()
    m = hand.n_actuated
    base_q = hand.actuation_to_joints(np.zeros(m))[0]
    ref = _contact_points(hand, base_q)
    moved_by: dict[str, list[str]] = {lk: [] for lk in hand.contact_links}
    for k, doa in enumerate(hand.doa_names):
        a = np.zeros(m)
        a[k] = 1.0
        pts = _contact_points(hand, hand.actuation_to_joints(a)[0])
        movers = [lk for lk in hand.contact_links
                  if np.abs(pts[lk] - ref[lk]).max() > 1e-3]
        assert movers, (f"DoA {doa!r} moves no contact link (by more than 1 mm): its synergy "
                        f"{hand.synergies.get(doa, {})} names no joint of the contact links, or "
                        f"the joints sit at their limits")
        for lk in movers:
            moved_by[lk].append(doa)
    stuck = [lk for lk, doas in moved_by.items() if not doas and not _fixed_to_base(hand, lk)]
    assert not stuck, (f"contact links {stuck} are moved by joints but by no DoA: the hand can "
                       f"never close them onto an object; add their joints to a synergy")


def check_hand_lifts_box(cls: type, object_id: str | None = None,
                         backend: str = "pybullet", objects: str | None = None) -> str:
    """Simulation check (optional, not in the default suite: needs a physics engine):
    a demonstration recorded with the hand's own ``record_options`` (default: from the top,
    :func:`mantra.grasp.recording.record_demonstration`) on a manifest box
    (``object_id``, else the options' ``object``, else ``box_050_050_050``) lifts it 20 cm
    and holds it 2 s, executed as ``mantra grasp execute`` executes a grasp (with its
    squeeze). Returns a one-line summary.
    """
    from mantra import registry
    from mantra.grasp import as_object_model
    from mantra.grasp.recording import (
        demonstration_lifts,
        hand_record_options,
        record_with_hand_options,
    )
    from mantra.objects import get_object
    from mantra.vision.sensing import sense_object

    hand = cls()
    opts = hand_record_options(hand)
    object_id = object_id or str(opts.get("object") or "box_050_050_050")
    spec = get_object(object_id, objects)  # objects: a set name or manifest (None: built-in)
    sim = registry.create("backend", backend, {})
    try:
        sim.reset()
        oid = sim.load_object(spec)
        P = sense_object(sim, oid, noise=False, rng=0, distance=0.5, height=0.35, n_views=4)
        om = as_object_model(P)  # the sensed cloud: normals towards its cameras
        demo = record_with_hand_options(hand, np.asarray(om.points, dtype=float), om.normals)
        out = demonstration_lifts(sim, spec, hand, demo)
    finally:
        sim.close()
    how = ", ".join(f"{k}={v}" for k, v in opts.items() if k != "object") or "defaults"
    assert out.success, (
        f"a grasp of {object_id} recorded for this hand ({how}) does not lift it in "
        f"{backend}: {out.reason} (contacts after closing: {out.n_contacts_closed}); "
        f"declare the recording options the hand needs in record_options (approach, yaw, "
        f"depth, preshape_margin, adaptive, closed_actuation) and try them with "
        f"'mantra grasp record'")
    return (f"a grasp of {object_id} ({how}) lifts it {out.lift_height_achieved:.3f} m "
            f"({out.n_contacts_end} contacts at the end)")
#: a fingertip force (N) no hand's data sheet reaches (the Robotiq 2F-85 grips with at
#: most 235 N, a human finger presses about 50 N): URDF efforts giving more are placeholders
MAX_FINGERTIP_FORCE = 500.0


@register_check("hand")
def check_hand_grip_force(cls: type) -> str | None:
    """Every movable joint is driven with a positive, finite effort: the hand's declared
    ``fingertip_force`` (its data sheet) at the joint's lever arm, or the URDF's
    ``<limit effort>``. Returns the fingertip force those limits give (``mantra hand
    check`` prints it); for a hand driven by a tendon (``URDFHand.tendon``), the force
    its tension limit gives at the grasp posture, which is what the engines apply."""

    hand = cls()
    if not hasattr(hand, "joint_efforts"):
        return None
    eff = np.asarray(hand.joint_efforts(), dtype=float)
    bad = [n for n, e in zip(hand.joint_names, eff, strict=True)
           if not (np.isfinite(e) and e > 0)]
    assert not bad, (
        f"joints {bad} have no effort limit: the engines would drive them with their "
        "default_effort (50 N m), far beyond a real finger. Declare the hand's "
        "fingertip_force (N, from its data sheet) on the plugin class, or give the URDF "
        "joints <limit effort=...>")
    f = np.asarray(hand.fingertip_forces(), dtype=float)
    src = getattr(cls, "grip_force_source", "") or ""
    declared = getattr(cls, "fingertip_force", None)
    torque = getattr(cls, "joint_torque", None)
    # published URDFs often carry placeholder efforts (1000 N m) that no finger has
    strong = [n for n, fi in zip(hand.joint_names, f, strict=True) if fi > MAX_FINGERTIP_FORCE]
    assert declared is not None or torque is not None or not strong, (
        f"the URDF's <limit effort> gives joints {strong} a fingertip force up to "
        f"{f.max():.3g} N, beyond any hand's ({MAX_FINGERTIP_FORCE:g} N): the efforts are "
        f"placeholders. Declare the hand's fingertip_force (N, from its data sheet) and "
        f"grip_force_source on the plugin class, or joint_torque (N m) when the data "
        f"sheet gives a torque at every joint")
    how = (f"declared {declared:g} N" + (f" ({src})" if src else "")
           if declared is not None else "URDF efforts")
    td = hand.tendon() if hasattr(hand, "tendon") else None
    if td is not None:
        # what the engines apply: one tension over the synergy, not a servo per joint
        lever = np.asarray(hand.joint_levers(), dtype=float)[td.index]
        q = np.asarray(hand.grasp_configuration(), dtype=float)[td.index]
        tau = np.abs(td.radius * td.t_max - td.stiffness * (q - td.q_open))
        flex = (np.abs(td.radius) >= 0.5 * np.abs(td.radius).max()) & (lever > 0)
        ft = tau[flex] / lever[flex]
        prox = flex & (lever >= 0.8 * lever[flex].max())
        fp = tau[prox] / lever[prox]
        return (f"tendon over {len(td.index)} joints, tension limit {td.t_max:.3g} N "
                f"({how}): fingertip force {fp.min():.3g}-{fp.max():.3g} N at the "
                f"proximal joints' levers, up to {ft.max():.3g} N at a distal phalanx "
                "blocked alone, at the grasp posture")
    if torque is not None:
        # a joint whose axis runs along the stretched finger has no lever there: its tip
        # force at that posture means nothing, so the range is over the other joints
        lever = np.asarray(hand.joint_levers(), dtype=float)
        ok = lever >= 0.01
        return (f"joint torque {torque:g} N m at every revolute joint (declared"
                + (f", {src}" if src else "") + f"): fingertip force "
                f"{f[ok].min():.3g}-{f[ok].max():.3g} N over the levers of the stretched "
                f"finger ({int((~ok).sum())} joints with levers under 1 cm left out)")
    note = ""
    if declared is not None:
        # a joint whose axis runs along the stretched finger has no lever there: the
        # floor drives it at a fraction of its motor (the Allegro's abduction joints);
        # a prismatic joint's lever is 1, so only revolute joints are named
        from mantra.interfaces.hand import LEVER_FLOOR

        passive = set(getattr(hand, "passive_joints", ()))  # no motor: no effort
        floor = [n for n, lv in zip(hand.joint_names, hand.joint_levers(), strict=True)
                 if lv < LEVER_FLOOR and n not in passive]
        if floor:
            note = (f"; joints {floor} have no lever at the stretched finger and get the "
                    f"{1000 * LEVER_FLOOR:g} mm floor ({declared * LEVER_FLOOR:.3g} N m): if "
                    f"the data sheet gives a joint torque, declare joint_torque")
    return (f"fingertip force {f.min():.3g}-{f.max():.3g} N over the joints' levers "
            f"({how}); efforts {eff.min():.3g}-{eff.max():.3g}" + note)


@register_check("hand")
def check_hand_coupling(cls: type) -> str | None:
    """The synergy map respects the URDF mimic relations; ``project_to_coupling`` maps
    any joint vector to one the map reaches (idempotent, zero residual) and leaves
    reachable ones unchanged; the default configurations are reachable; the hand's
    ``mimic_drive`` is one the engines know. Returns how the engines drive its mimic
    joints (``mantra hand check`` prints it), for a hand that has any."""

    hand = cls()
    q = _random_q(hand, 50)
    if hasattr(hand, "actuation_to_joints") and hand.n_actuated:
        a = np.random.default_rng(_RNG_SEED).uniform(0.0, 1.0, (50, hand.n_actuated))
        qa = hand.actuation_to_joints(a)
        assert float(hand.mimic_residual(qa).max()) < 1e-12, \
            "actuation_to_joints breaks a URDF mimic relation: fix the synergies"
        assert float(np.abs(hand.project_to_coupling(qa) - qa).max()) < 1e-9, \
            "project_to_coupling moves configurations the synergy map reaches"
    p = hand.project_to_coupling(q)
    lim = hand.joint_limits
    assert p.shape == q.shape and np.all(p >= lim[:, 0] - 1e-12) and np.all(p <= lim[:, 1] + 1e-12)
    assert float(hand.coupling_residual(p).max()) < 1e-9, "project_to_coupling is not idempotent"
    if hasattr(hand, "mimic_residual"):
        assert float(hand.mimic_residual(p).max()) < 1e-9, "projected joints break a mimic relation"
    for name in ("pregrasp_configuration", "grasp_configuration"):
        if hasattr(hand, name):
            assert float(hand.coupling_residual(getattr(hand, name)()).max()) < 1e-9, \
                f"{name}() is not a configuration the hand can reach"
    from mantra.interfaces.hand import MIMIC_DRIVES

    drive = getattr(cls, "mimic_drive", None)
    if drive is None or not hasattr(hand, "urdf_path"):
        return None
    assert drive in MIMIC_DRIVES, (
        f"mimic_drive is {drive!r}: declare 'rigid' (the engines keep each mimic joint on "
        "its leader, as a belt or linkage does) or 'servo' (each its own servo)")
    from mantra.kinematics.urdf_geometry import read_urdf_geometry

    movable = read_urdf_geometry(hand.urdf_path).movable_joints
    names = {j.name for j in movable}
    mimic = [j.name for j in movable if j.mimic_joint in names]
    if not mimic:
        return None
    n = f"{len(mimic)} mimic joint" + ("s" if len(mimic) > 1 else "")
    if drive == "rigid":
        return f"{n} driven as rigid transmissions (kept on their leaders by the engine)"
    return f"{n} driven by their own position servos (mimic_drive: servo)"


@register_check("hand")
def check_hand_loop_closures(cls: type) -> str | None:
    """Each declared closed loop (``loop_closures``) is one over the hand's coupled
    stroke (:meth:`~mantra.interfaces.hand.URDFHand.loop_pins` solves its pin, and fails
    naming the pair when the links drift apart, or a ``passive_joints`` entry that is not a
    joint of the hand). Returns the pins (``mantra hand check`` prints them)."""

    hand = cls()
    if not getattr(hand, "loop_closures", ()):
        assert not getattr(hand, "passive_joints", ()), (
            "passive_joints without loop_closures: no motor and no loop would move them")
        return None
    pins = hand.loop_pins()  # also refuses a passive joint the hand does not have
    worst = max(p.residual for p in pins)
    return (f"{len(pins)} closed loop(s) pinned ({', '.join(f'{p.link_a}-{p.link_b}' for p in pins)}; "
            f"largest drift over the stroke {worst * 1000:.3f} mm), "
            f"{len(hand.passive_joints)} passive joint(s)")
