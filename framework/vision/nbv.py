"""Active vision for grasping: next-best-view planning and the active grasp loop
(thesis chapter 6, Alg. 9-13).

The algorithms run over a :class:`World`, the thing that senses from a view, plans a
grasp on the fused cloud and evaluates the collision probability of a trajectory; the
simulated episode (:mod:`mantra.vision.episode`) is one, tests use scripted ones.

- :func:`next_best_view` (Alg. 9): take views until ``|V| >= 2`` and a grasp trajectory
  exists, or ``|V| >= 7``; each view is chosen by :meth:`Planner.select_contact`
  (Alg. 10: the first view is fixed, then contact-based selection, eq. 6.6, falling back
  to information gain, eq. 6.14, while no grasp exists);
- :func:`safety_exploration` (Alg. 11-12): views chosen for the information they give
  about the voxels the hand sweeps (eq. 6.17), while that gain is above ``beta``; then
  the collision probability of the trajectory (eq. 6.15);
- :func:`active_grasp` (Alg. 13): alternate both phases; a trajectory whose collision
  probability is above ``alpha`` is rejected and the loop cycles back to phase 1.

Strategies (section 6.2.1): ``nbv`` (the above), ``random`` (every selection replaced by
a uniform random choice, with the number of views per phase given, e.g. those an
``nbv`` episode took) and ``full`` (all views, then one grasp).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, Protocol

import numpy as np

from mantra.errors import ValidationError

Strategy = Literal["nbv", "random", "full"]
STRATEGIES: tuple[str, ...] = ("nbv", "random", "full")


@dataclass(eq=False)
class Candidate:
    """A grasp trajectory tau with the planned contacts Omega it was found with.

    Attributes
    ----------
    grasp : Any
        The planned grasp (a :class:`mantra.grasp.synthesis.Grasp` in the episode).
    n_views : int
        Views fused into Gamma_t when it was planned ("views used for grasp planning").
    contacts : Any
        Planned contacts (:class:`mantra.interfaces.view_utility.GraspContacts`).
    swept : array of shape (K, 3), optional
        Points the hand sweeps along the reach (Lambda_c, section 6.1.4), without the
        contact region.
    reach : array of shape (K', 3), optional
        All points the hand sweeps (above the table), from which ``swept`` is cut again
        when the contact region is re-estimated on a grown cloud; with an arm, the arm's
        too, from its home configuration on.
    contacts_on_all_links : bool
        Whether the grasp has planned contacts on every link that touched the object in
        the demonstration; phase 1 (Alg. 9) counts only such a grasp as found.
    """

    grasp: Any
    n_views: int
    contacts: Any = None
    swept: np.ndarray | None = None
    collision_probability: float | None = None
    #: the last collision estimate (an OccupancyMap.CollisionEstimate in the episode)
    collision: Any = None
    reach: np.ndarray | None = None
    contacts_on_all_links: bool = True
    #: the arm condition: the planned arm reach (a mantra.motion.arm_reach.ArmReach),
    #: which of ``reach`` are arm points (bool (K',)), and, under the last estimate, the
    #: voxels of the swept volume outside the map and those of Lambda_c the arm sweeps
    motion: Any = None
    reach_is_arm: np.ndarray | None = None
    swept_outside: int = 0
    swept_arm: int = 0


class World(Protocol):
    """What the algorithms need from the scene (the simulated episode, or a test double)."""

    #: number of candidate views |Xi|
    n_views: int

    def capture(self, view: int, phase: str) -> None:
        """Sense from view ``view``, fuse the cloud into Gamma (eq. 6.1) and insert it
        into Lambda from the camera origin."""

    def find_grasp(self) -> Candidate | None:
        """Plan a grasp on the current Gamma_t (``None``: no grasp found)."""

    def collision_probability(self, candidate: Candidate) -> float:
        """``p(tau | Lambda)`` of eq. 6.15 with the current map."""

    def score(self, utility: str, views: np.ndarray, candidate: Candidate | None,
              taken: list[int]) -> np.ndarray:
        """Utilities ``(len(views),)`` of the candidate view indices under the
        ``view_utility`` component ``utility``."""


@dataclass
class PhaseRecord:
    """One cycle of Alg. 13: the views of each phase and the trajectory it judged, with
    its collision probability before (``prior_collision_probability``, when tau* was
    chosen) and after the safety views (``collision_probability``)."""

    phase1_views: list[int] = field(default_factory=list)
    phase2_views: list[int] = field(default_factory=list)
    candidate: Candidate | None = None
    collision_probability: float | None = None
    accepted: bool = False
    prior_collision_probability: float | None = None


@dataclass
class Plan:
    """Outcome of :func:`active_grasp`.

    Attributes
    ----------
    views : list of int
        Views taken, in order (V).
    phases : list of str
        ``"phase1"`` (grasp planning) or ``"phase2"`` (safety) per view.
    cycles : list of PhaseRecord
    chosen : Candidate, optional
        The trajectory to execute (``None``: no grasp was found).
    collision_probability : float, optional
    safe : bool
        ``collision_probability <= alpha``; an unsafe ``chosen`` is the lowest-risk
        trajectory after ``max_cycles`` rejections.
    utilities : list of str
        The view utility that chose each view (``fixed`` for the first one).
    reason : str
        Why there is no trajectory, or why it is unsafe.
    """

    views: list[int] = field(default_factory=list)
    phases: list[str] = field(default_factory=list)
    cycles: list[PhaseRecord] = field(default_factory=list)
    chosen: Candidate | None = None
    collision_probability: float | None = None
    safe: bool = False
    utilities: list[str] = field(default_factory=list)
    reason: str = ""

    @property
    def n_phase1(self) -> int:
        return sum(p == "phase1" for p in self.phases)

    @property
    def n_phase2(self) -> int:
        return sum(p == "phase2" for p in self.phases)

    def cycle_collision_probabilities(self) -> list[tuple[float | None, float | None]]:
        """``(before, after)`` the safety views, per cycle, of the trajectory judged."""
        return [(c.prior_collision_probability, c.collision_probability) for c in self.cycles]

    def views_per_phase(self) -> list[tuple[int, int]]:
        """``(phase-1 views, phase-2 views)`` per cycle: what a ``random`` episode needs to
        take the same number of views."""
        return [(len(c.phase1_views), len(c.phase2_views)) for c in self.cycles]


class Planner:
    """The view-selection state shared by Alg. 9-13 over one episode.

    Parameters
    ----------
    world : World
    strategy : {"nbv", "random", "full"}
    alpha : float
        Collision-probability threshold of Alg. 13 (execute when ``p <= alpha``).
    beta : float
        Information-gain threshold of Alg. 11 (explore while ``u_2 > beta``).
    min_views, max_views : int, default 2, 7
        CHECKSTOP of Alg. 9.
    max_safety_views : int
        Cap on the views of one safety phase.
    max_cycles : int
        Phase-1/phase-2 cycles before giving up on a safe trajectory.
    views_per_phase : list of (int, int), optional
        ``random`` only: the views of phase 1 and phase 2 in each cycle.
    random_first_view : {"fixed", "random"}, default "fixed"
        ``random`` only: its first view is nbv's fixed first view (the thesis' baseline
        differs from nbv only in how the later views are chosen), or drawn at random
        like the rest (how ``results/active_vision_table6_1`` ran it).
    rng : Generator or int
        Drives the random selection.
    """

    def __init__(self, world: World, strategy: str = "nbv", *, alpha: float = 0.5,
                 beta: float = 0.0, min_views: int = 2, max_views: int = 7,
                 max_safety_views: int = 6, max_cycles: int = 3,
                 views_per_phase: Any = None, random_first_view: str = "fixed",
                 rng: Any = None) -> None:
        if strategy not in STRATEGIES:
            raise ValidationError(f"unknown view-selection strategy {strategy!r}; choose one "
                                  f"of {', '.join(STRATEGIES)}")
        if not 0.0 <= alpha <= 1.0:
            raise ValidationError(f"alpha is a collision probability in [0, 1]; got {alpha!r}")
        if not beta >= 0:
            raise ValidationError(f"beta (an information gain, nats) must be >= 0; got {beta!r}")
        if not 1 <= min_views <= max_views:
            raise ValidationError(f"need 1 <= min_views <= max_views; got {min_views}, "
                                  f"{max_views}")
        if max_safety_views < 0 or max_cycles < 1:
            raise ValidationError(f"need max_safety_views >= 0 and max_cycles >= 1; got "
                                  f"{max_safety_views}, {max_cycles}")
        if world.n_views < 1:
            raise ValidationError("the view set is empty: every view was rejected")
        if random_first_view not in ("fixed", "random"):
            raise ValidationError(f"random_first_view must be 'fixed' or 'random'; got "
                                  f"{random_first_view!r}")
        self.random_first_view = random_first_view
        self.counts: list[tuple[int, int]] | None = None
        if strategy == "random":
            if views_per_phase is None:
                raise ValidationError(
                    "the random strategy takes the same number of views per phase as an nbv "
                    "episode: pass views_per_phase=[(phase-1 views, phase-2 views), ...] "
                    "(Plan.views_per_phase() of the nbv run)")
            try:
                counts = [(int(a), int(b)) for a, b in views_per_phase]
            except (TypeError, ValueError):
                raise ValidationError(f"views_per_phase must be pairs (phase 1, phase 2) of "
                                      f"view counts; got {views_per_phase!r}") from None
            if not counts or any(a < 1 or b < 0 for a, b in counts):
                raise ValidationError(f"views_per_phase needs at least one cycle, >= 1 "
                                      f"phase-1 view and >= 0 phase-2 views each; got {counts}")
            self.counts = counts
        self.world = world
        self.strategy = strategy
        self.alpha, self.beta = float(alpha), float(beta)
        self.min_views, self.max_views = int(min_views), int(max_views)
        self.max_safety_views, self.max_cycles = int(max_safety_views), int(max_cycles)
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self.plan = Plan()

    # -- bookkeeping ---------------------------------------------------------------

    @property
    def taken(self) -> list[int]:
        return self.plan.views

    def remaining(self) -> np.ndarray:
        """Xi - V."""
        mask = np.ones(self.world.n_views, bool)
        mask[self.taken] = False
        return np.nonzero(mask)[0]

    def _take(self, view: int, phase: str, utility: str) -> None:
        self.world.capture(int(view), phase)
        self.plan.views.append(int(view))
        self.plan.phases.append(phase)
        self.plan.utilities.append(utility)

    def _argmax(self, utility: str, candidate: Candidate | None) -> tuple[int, float]:
        rest = self.remaining()
        u = np.asarray(self.world.score(utility, rest, candidate, list(self.taken)), float)
        if u.shape != (len(rest),):
            raise ValidationError(f"view utility {utility!r} returned shape {u.shape} for "
                                  f"{len(rest)} views")
        k = int(np.argmax(u))
        return int(rest[k]), float(u[k])

    def _random(self) -> int:
        rest = self.remaining()
        return int(rest[self.rng.integers(len(rest))])

    # -- Alg. 10 and 12 --------------------------------------------------------------

    def select_contact(self, candidate: Candidate | None) -> tuple[int, str]:
        """Alg. 10: the first view of Xi when none is taken, else eq. 6.6 (contact
        utility) when there are planned contacts, else eq. 6.14 (information gain)."""
        if not self.taken:
            return 0, "fixed"  # head(Xi)
        if candidate is not None and candidate.contacts is not None:
            return self._argmax("contact", candidate)[0], "contact"
        return self._argmax("information_gain", None)[0], "information_gain"

    def select_safety(self, candidate: Candidate) -> tuple[int, float]:
        """Alg. 12: the view of most information about the swept voxels Lambda_c
        (eq. 6.17) and that information ``u_2``."""
        return self._argmax("safety", candidate)


def next_best_view(p: Planner, trajectories: list[Candidate], n_fixed: int | None = None
                   ) -> list[int]:
    """Alg. 9: take views and plan grasps until CHECKSTOP; found trajectories are appended
    to ``trajectories`` (T). With ``n_fixed`` (the random baseline), take exactly that
    many views, chosen at random. Returns the views taken in this phase."""
    views: list[int] = []
    # Omega, tau: the most recent grasp still in T (after a rejection, the one before it)
    latest: Candidate | None = trajectories[-1] if trajectories else None
    while len(p.remaining()):
        if n_fixed is None or (not p.taken and p.random_first_view == "fixed"):
            v, how = p.select_contact(latest)  # the random baseline's first view too
        else:
            v, how = p._random(), "random"
        p._take(v, "phase1", how)
        views.append(v)
        found = p.world.find_grasp()
        # "a grasp trajectory and contacts are found" (section 6.2): a grasp missing the
        # contacts of a demonstrated link is not (SimulatedWorld._has_link_contacts)
        if found is not None and found.contacts_on_all_links:
            latest = found
            trajectories.append(found)
        if n_fixed is not None:
            if len(views) >= n_fixed:
                break
        elif (len(p.taken) >= p.min_views and trajectories) or len(p.taken) >= p.max_views:
            break  # CHECKSTOP
    return views


def safety_exploration(p: Planner, candidate: Candidate, n_fixed: int | None = None
                       ) -> tuple[list[int], float]:
    """Alg. 11: views for the swept voxels while their predicted gain is above beta,
    then ``p(tau | Lambda)`` (eq. 6.15). With ``n_fixed`` take exactly that many random
    views. Returns the views taken and the collision probability."""
    views: list[int] = []
    limit = p.max_safety_views if n_fixed is None else n_fixed
    while len(views) < limit and len(p.remaining()):
        if n_fixed is None:
            v, value = p.select_safety(candidate)
            # the text of section 6.1.4 ("run while the information gain is above beta"):
            # a view predicted to bring no more than beta is not taken (Alg. 11 as printed
            # would take it and stop after)
            if value <= p.beta:
                break
            how = "safety"
        else:
            v, how = p._random(), "random"
        p._take(v, "phase2", how)
        views.append(v)
    prob = float(p.world.collision_probability(candidate))
    candidate.collision_probability = prob
    return views, prob


def _least_risky(p: Planner, trajectories: list[Candidate]) -> Candidate:
    """tau* = arg min_{tau in T} p(tau | Lambda) (Alg. 9 line 15); ties go to the most
    recent trajectory (planned on the most complete cloud)."""
    probs = [float(p.world.collision_probability(t)) for t in trajectories]
    for t, q in zip(trajectories, probs, strict=True):
        t.collision_probability = q
    best = min(range(len(trajectories)), key=lambda i: (probs[i], -i))
    return trajectories[best]


def active_grasp(p: Planner) -> Plan:
    """Alg. 13 (or the ``full`` baseline): returns the :class:`Plan`; the caller
    executes ``plan.chosen``."""
    plan = p.plan
    if p.strategy == "full":
        rec = PhaseRecord()
        for v in range(p.world.n_views):
            p._take(v, "phase1", "all")
            rec.phase1_views.append(v)
        plan.cycles.append(rec)
        cand = p.world.find_grasp()
        if cand is None:
            plan.reason = f"no grasp found on the cloud of all {p.world.n_views} views"
            return plan
        rec.candidate = cand
        rec.collision_probability = float(p.world.collision_probability(cand))
        cand.collision_probability = rec.collision_probability
        rec.accepted = rec.collision_probability <= p.alpha
        plan.chosen, plan.collision_probability = cand, rec.collision_probability
        plan.safe = rec.accepted
        if not plan.safe:
            plan.reason = (f"collision probability {rec.collision_probability:.3g} > alpha "
                           f"{p.alpha:g}")
        return plan
    trajectories: list[Candidate] = []  # T
    rejected: list[Candidate] = []
    n_cycles = p.max_cycles if p.counts is None else len(p.counts)
    for c in range(n_cycles):
        if not len(p.remaining()):
            break
        n1, n2 = (None, None) if p.counts is None else p.counts[c]
        rec = PhaseRecord()
        plan.cycles.append(rec)
        rec.phase1_views = next_best_view(p, trajectories, n1)
        if not trajectories:
            continue  # no grasp yet: phase 1 again (if views and cycles are left)
        tau = _least_risky(p, trajectories)
        rec.candidate = tau
        rec.prior_collision_probability = tau.collision_probability
        rec.phase2_views, prob = safety_exploration(p, tau, n2)
        rec.collision_probability = prob
        if prob <= p.alpha:
            rec.accepted = True
            plan.chosen, plan.collision_probability, plan.safe = tau, prob, True
            return plan
        trajectories.remove(tau)  # T = T - {tau*}: cycle back
        rejected.append(tau)
    if not trajectories and not rejected:
        plan.reason = f"no grasp found in {len(p.taken)} views"
        return plan
    # no trajectory met alpha within the cycles: the least risky one under the final map
    tau = _least_risky(p, trajectories + rejected)
    plan.chosen = tau
    plan.collision_probability = tau.collision_probability
    plan.safe = bool(tau.collision_probability is not None
                     and tau.collision_probability <= p.alpha)
    if not plan.safe:
        plan.reason = (f"no trajectory with collision probability <= alpha {p.alpha:g} in "
                       f"{len(plan.cycles)} cycles; executing the least risky "
                       f"(p = {tau.collision_probability:.3g})")
    return plan
