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


@register_check("hand")
def check_hand_coupling(cls: type) -> None:
    """The synergy map respects the URDF mimic relations; ``project_to_coupling`` maps
    any joint vector to one the map reaches (idempotent, zero residual) and leaves
    reachable ones unchanged; the default configurations are reachable."""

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
