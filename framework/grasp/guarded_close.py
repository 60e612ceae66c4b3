"""A guarded close: every finger of the grasp closes until it touches, then waits for the
others before the squeeze (mantra's, beside the thesis' linear close).

The thesis closes the hand from the pre-grasp ``h^t`` to the grasp ``h^f`` (section 5.6;
eq. 5.14's line) without saying how the fingers are timed. :func:`execute_grasp
<mantra.grasp.execution.execute_grasp>` moves every joint linearly in time, so the finger
that is nearest the object reaches it first and pushes it alone, and then squeezes it
alone, until the others arrive: a light object is pushed out of a dexterous hand before
it is held (the DLR/HIT II's thumb pushed a 4 cm cube 3.6 cm out of the hand in
``results/offline_dlr_hit2/``). A guarded close is what a real hand controller does with
contact sensing: each finger that takes part in the grasp (a chain of the hand with a
demonstrated contact link) stops advancing its targets while it touches the object and
some grasp finger does not; once every grasp finger touches, all fingers close on
together. A finger outside the grasp is held the same way while it touches, and closes as
before while it does not. A finger that never touches stops
no one for longer than :attr:`GuardedClose.max_wait` times the phase: after that the
close goes on as the linear one would.

Both phases are guarded, ``h^t -> h^f`` and the squeeze beyond ``h^f``
(:func:`~mantra.grasp.execution.squeeze_target`), each with the linear phase's duration
as its pace; the targets at the end are the linear close's, so the settle, lift and hold
that follow are unchanged.

It needs fingers that move independently: a hand whose physical coupling (a URDF mimic
joint or a tendon synergy) ties joints of two fingers cannot hold one finger while the
other closes (:func:`check_independent_fingers` says which). Parallel grippers are such
hands: their jaws are one transmission. A synergy over joints that each have a motor (the
Allegro's) is not a coupling: the guard holds the joints of one finger.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from mantra.errors import ValidationError

#: how a hand is closed: the thesis' linear close, or this module's
CLOSINGS = ("linear", "guarded")
#: normal force (N) above which a link counts as touching the object
TOUCH_FORCE = 0.05
#: a guarded phase lasts at most this many times the linear phase
MAX_WAIT = 4.0
#: the contacts are read every this many engine steps
CHECK_EVERY = 5
#: a finger whose joints move less than this (rad or m) from h^t to h^f takes no part in
#: the grasp when the grasp does not name its contact links
MOVES = 0.05


def finger_of_joints(hand: Any) -> list[str | None]:
    """Per joint of ``hand``, the finger it belongs to: the name of the first movable
    joint on the path from the root to the joint's child link (``None``: none, a joint
    of the palm itself)."""
    return _fingers(hand)[0]


def _fingers(hand: Any) -> tuple[list[str | None], dict[str, str]]:
    """:func:`finger_of_joints` and :func:`_finger_of_links` of ``hand``, one tree walk."""
    tree = hand.tree
    link_finger = _finger_of_links(tree)
    by_name = {j.name: j for j in tree.joints}
    return [link_finger.get(by_name[n].child) for n in tree.joint_names], link_finger


def _finger_of_links(tree: Any) -> dict[str, str]:
    """Link name -> its finger (see :func:`finger_of_joints`); palm links are absent."""
    by_child = {j.child: j for j in tree.joints}
    out: dict[str, str] = {}
    for link in tree.link_names:
        finger, cur = None, link
        while cur in by_child:
            j = by_child[cur]
            if j.name in tree.joint_names:
                finger = j.name  # the last one seen walking up is the topmost
            cur = j.parent
        if finger is not None:
            out[link] = finger
    return out


@dataclass(frozen=True)
class GuardedClose:
    """How :func:`~mantra.grasp.execution.execute_grasp` closes a hand with guards.

    Attributes
    ----------
    joint_finger : tuple of (str or None)
        Per joint, its finger (:func:`finger_of_joints`).
    link_finger : dict of str -> str
        Per link, its finger.
    grasp_fingers : frozenset of str
        The fingers that must all touch before any closes on.
    touch_force, max_wait, check_every
        :data:`TOUCH_FORCE`, :data:`MAX_WAIT`, :data:`CHECK_EVERY`.
    """

    joint_finger: tuple[str | None, ...]
    link_finger: dict[str, str]
    grasp_fingers: frozenset[str]
    touch_force: float = TOUCH_FORCE
    max_wait: float = MAX_WAIT
    check_every: int = CHECK_EVERY


def check_closing(closing: Any, hand: Any) -> None:
    """Raise :class:`ValidationError` unless ``closing`` is one of :data:`CLOSINGS` and,
    for ``guarded``, ``hand`` (a hand component; None: not checked) has fingers that move
    independently (:func:`check_independent_fingers`)."""
    if closing not in CLOSINGS:
        raise ValidationError(f"closing must be one of {list(CLOSINGS)}; got {closing!r}")
    if closing == "guarded" and hand is not None:
        check_independent_fingers(hand)


def check_independent_fingers(hand: Any, fingers: list[str | None] | None = None) -> None:
    """Raise :class:`ValidationError` unless every physical coupling of ``hand`` stays
    within one finger (``fingers``: its :func:`finger_of_joints`, when known).

    The physical couplings are its URDF mimic joints (a belt, a linkage, a wire) and its
    tendon synergy (:attr:`~mantra.interfaces.hand.URDFHand.tendon_synergy`, one motor
    pulling every finger). Any other synergy is how mantra commands joints that each have
    a motor (the Allegro's, fitted by mantra over its 16 motors): the engines drive those
    joints one servo each, and the real hand can hold one finger while another closes."""
    fingers = finger_of_joints(hand) if fingers is None else fingers
    names = list(hand.joint_names)
    ties: list[tuple[str, str, str]] = []
    tendon = getattr(hand, "tendon_synergy", None)
    doas = list(getattr(hand, "doa_names", ()))
    if tendon in doas:  # the other synergies command separately driven joints
        rows = np.flatnonzero(np.abs(np.asarray(hand.synergy_matrix)[:, doas.index(tendon)]) > 0)
        if len({fingers[r] for r in rows}) > 1:
            ties.append((f"tendon synergy {tendon!r}", names[rows[0]], names[rows[-1]]))
    for j in hand.model.joints:
        m = getattr(j, "mimic_joint", None)
        if m is not None and j.name in names and m in names and \
                fingers[names.index(j.name)] != fingers[names.index(m)]:
            ties.append(("mimic joint", j.name, m))
    if ties:
        what, a, b = ties[0]
        raise ValidationError(
            f"closing: guarded needs fingers that move independently; hand "
            f"{getattr(hand, 'name', hand)!r} ties joints {a!r} and {b!r} of two fingers "
            f"({what}; {len(ties)} such coupling(s)). Use closing: linear for this hand")


def guarded_close_for(hand: Any, contact_links: Any = None, pregrasp: Any = None,
                      grasp: Any = None) -> GuardedClose:
    """The :class:`GuardedClose` of a grasp of ``hand``.

    The grasp fingers are those of ``contact_links`` (the links with a contact model,
    :attr:`GraspModel.links <mantra.grasp.contact_model.GraspModel.links>`), or, without
    them, the fingers whose joints move more than :data:`MOVES` from ``pregrasp`` to
    ``grasp``. Raises :class:`ValidationError` for a hand whose fingers are coupled
    (:func:`check_independent_fingers`) or a grasp that names no finger.
    """
    fingers, link_finger = _fingers(hand)
    check_independent_fingers(hand, fingers)
    joint_finger = tuple(fingers)
    if contact_links is not None:
        unknown = [lk for lk in contact_links if lk not in hand.link_names]
        if unknown:
            raise ValidationError(f"contact links {unknown} are not links of hand "
                                  f"{hand.name!r} ({hand.link_names})")
        grasp_fingers = {link_finger[lk] for lk in contact_links if lk in link_finger}
    elif pregrasp is not None and grasp is not None:
        d = np.abs(np.asarray(grasp, dtype=float) - np.asarray(pregrasp, dtype=float))
        grasp_fingers = {f for f, dj in zip(joint_finger, d, strict=True)
                         if f is not None and dj > MOVES}
    else:
        raise ValidationError("guarded_close_for needs the grasp's contact links, or its "
                              "pre-grasp and grasp joints")
    if not grasp_fingers:
        raise ValidationError(f"closing: guarded found no finger of hand {hand.name!r} in "
                              "the grasp (no contact link on a finger); use closing: linear")
    return GuardedClose(joint_finger, link_finger, frozenset(grasp_fingers))


def guarded_phase(backend: Any, follow: Any, wrist: Any, q_from: np.ndarray,
                  q_to: np.ndarray, duration: float, track: dict[str, float],
                  object_id: int, guard: GuardedClose) -> None:
    """Drive the joint targets from ``q_from`` to ``q_to`` at the pace of a linear
    ``duration``-second phase, holding each finger that touches the object while a grasp
    finger does not (module docstring). ``follow`` is
    :func:`mantra.grasp.execution.follow`; the targets end at ``q_to``."""
    dt = backend.timestep
    n = max(1, int(math.ceil(duration / dt)))
    q_from = np.asarray(q_from, dtype=float)
    q_to = np.asarray(q_to, dtype=float)
    rate = (q_to - q_from) / n  # per step
    fingers = guard.joint_finger
    body = backend.hand.body
    q, k, k_max, c = q_from.copy(), 0, int(math.ceil(guard.max_wait * n)), guard.check_every
    while k < k_max and not np.allclose(q, q_to, rtol=0.0, atol=1e-9):
        forces = backend.link_contacts(body, object_id)
        touching = {guard.link_finger[lk] for lk, f in forces.items()
                    if f > guard.touch_force and lk in guard.link_finger}
        all_in = guard.grasp_fingers <= touching
        step = min(c, n - k) if k < n else c
        nxt = q + rate * step
        nxt = np.where(rate >= 0, np.minimum(nxt, q_to), np.maximum(nxt, q_to))
        hold = np.array([not all_in and f in touching for f in fingers])
        nxt = np.where(hold, q, nxt)
        follow(backend, [wrist], q, nxt, (step - 0.5) * dt, track)
        q, k = nxt, k + step
    if not np.allclose(q, q_to, rtol=0.0, atol=1e-9):  # waited long enough: close on
        rest = float(np.max(np.abs(q_to - q) / np.maximum(np.abs(rate), 1e-12)))
        follow(backend, [wrist], q, q_to, max(1.0, min(rest, n)) * dt, track)
