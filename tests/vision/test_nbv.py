"""Active grasp loop (thesis Alg. 9-13) on scripted worlds, and one short sim episode."""

from __future__ import annotations

import numpy as np
import pytest

from mantra.errors import ValidationError
from mantra.vision.nbv import Candidate, Planner, active_grasp


class ScriptedWorld:
    """A World whose grasps appear after ``grasp_after`` views and whose trajectories
    have scripted collision probabilities (by order of discovery)."""

    def __init__(self, n_views=34, grasp_after=None, probs=None, safety_value=0.0,
                 contacts_after=None):
        self.n_views = n_views
        self.grasp_after = grasp_after
        self.probs = list(probs or [])
        self.safety_value = safety_value
        self.contacts_after = contacts_after  # views before a grasp has every link's Omega
        self.captured: list[tuple[int, str]] = []
        self.scored: list[str] = []
        self.n_found = 0

    def capture(self, view, phase):
        assert view not in [v for v, _ in self.captured], "a view was taken twice"
        self.captured.append((view, phase))

    def find_grasp(self):
        if self.grasp_after is None or len(self.captured) < self.grasp_after:
            return None
        self.n_found += 1
        on_all = self.contacts_after is None or len(self.captured) >= self.contacts_after
        return Candidate(grasp=self.n_found, n_views=len(self.captured), contacts="omega",
                         contacts_on_all_links=on_all)

    def collision_probability(self, cand):
        i = cand.grasp - 1
        return self.probs[i] if i < len(self.probs) else 0.0

    def score(self, utility, views, candidate, taken):
        self.scored.append(utility)
        u = -np.asarray(views, float)  # the lowest remaining index wins
        if utility == "safety":
            u = u * 0 + self.safety_value
        return u


def test_phase1_stops_at_two_views_when_a_grasp_exists():
    w = ScriptedWorld(grasp_after=1)
    plan = active_grasp(Planner(w, "nbv", max_safety_views=0))
    assert plan.n_phase1 == 2 and plan.safe and plan.chosen is not None
    assert plan.utilities[:2] == ["fixed", "contact"]  # Alg. 10: head(Xi), then eq. 6.6


def test_phase1_goes_on_until_a_grasp_then_stops():
    w = ScriptedWorld(grasp_after=4)
    plan = active_grasp(Planner(w, "nbv", max_safety_views=0))
    assert plan.n_phase1 == 4 and plan.chosen.n_views == 4


def test_phase1_goes_on_while_the_grasps_lack_a_links_contacts():
    # grasps from view 1, but with contacts on every demonstrated link only from view 4:
    # the earlier ones are not in T, views 2-3 are chosen by information gain
    w = ScriptedWorld(grasp_after=1, contacts_after=4)
    plan = active_grasp(Planner(w, "nbv", max_safety_views=0))
    assert plan.n_phase1 == 4 and plan.chosen.n_views == 4
    assert plan.utilities[:4] == ["fixed", "information_gain", "information_gain",
                                  "information_gain"]
    # the full reconstruction executes its one grasp either way
    w = ScriptedWorld(grasp_after=1, contacts_after=99)
    assert active_grasp(Planner(w, "full")).chosen is not None


def test_phase1_stops_at_seven_views_without_a_grasp():
    w = ScriptedWorld(grasp_after=None)
    plan = active_grasp(Planner(w, "nbv", max_cycles=1))
    assert plan.n_phase1 == 7 and plan.chosen is None
    assert "no grasp" in plan.reason


def test_information_gain_is_the_fallback_without_a_grasp():
    w = ScriptedWorld(grasp_after=3)
    plan = active_grasp(Planner(w, "nbv", max_safety_views=0))
    # view 1 fixed; views 2-3 without a grasp: information gain; then contacts
    assert plan.utilities[:3] == ["fixed", "information_gain", "information_gain"]
    assert "contact" not in w.scored[:2]


def test_unsafe_trajectory_is_rejected_and_the_loop_cycles_back():
    # first trajectory: p = 0.9 > alpha; the next one found after cycling back: 0.1
    w = ScriptedWorld(grasp_after=1, probs=[0.9, 0.9, 0.1], safety_value=0.5)
    plan = active_grasp(Planner(w, "nbv", alpha=0.5, beta=0.01, max_safety_views=2))
    assert len(plan.cycles) == 2
    assert not plan.cycles[0].accepted and plan.cycles[0].collision_probability == 0.9
    assert plan.cycles[1].accepted and plan.safe
    assert plan.chosen.grasp == 3 and plan.collision_probability == 0.1
    assert [len(c.phase2_views) for c in plan.cycles] == [2, 2]
    assert plan.phases == ["phase1", "phase1", "phase2", "phase2", "phase1", "phase2", "phase2"]


def test_safety_phase_stops_when_gain_is_at_most_beta():
    w = ScriptedWorld(grasp_after=1, safety_value=0.005)
    plan = active_grasp(Planner(w, "nbv", beta=0.01, max_safety_views=5))
    assert plan.n_phase2 == 0 and plan.safe


def test_no_safe_trajectory_executes_the_least_risky_flagged_unsafe():
    w = ScriptedWorld(grasp_after=1, probs=[0.95, 0.9, 0.97, 0.99])
    plan = active_grasp(Planner(w, "nbv", alpha=0.5, max_cycles=2, max_safety_views=0))
    assert not plan.safe and plan.chosen.collision_probability == 0.9
    assert "least risky" in plan.reason


def test_random_takes_the_given_views_per_phase():
    w = ScriptedWorld(grasp_after=1, probs=[0.9, 0.9, 0.9, 0.1], safety_value=1.0)
    counts = [(3, 2), (1, 4)]
    plan = active_grasp(Planner(w, "random", views_per_phase=counts, rng=0))
    assert plan.views_per_phase() == counts
    # the thesis' baseline: nbv's fixed first view, then random ones (no utility scored)
    assert plan.views[0] == 0 and plan.utilities[0] == "fixed"
    assert set(plan.utilities[1:]) == {"random"} and w.scored == []
    assert len(set(plan.views)) == len(plan.views) == 10
    nbv = active_grasp(Planner(ScriptedWorld(grasp_after=1), "nbv"))
    assert nbv.views[0] == plan.views[0]
    # how results/active_vision_table6_1 ran it: the first view drawn at random too
    firsts = {active_grasp(Planner(ScriptedWorld(grasp_after=1, probs=[0.9, 0.9, 0.9, 0.1],
                                                 safety_value=1.0), "random",
                                   views_per_phase=counts, random_first_view="random",
                                   rng=seed)).views[0] for seed in range(6)}
    assert len(firsts) > 1
    with pytest.raises(ValidationError, match="random_first_view"):
        Planner(w, "random", views_per_phase=counts, random_first_view="best")


def test_random_needs_view_counts():
    with pytest.raises(ValidationError, match="views_per_phase"):
        Planner(ScriptedWorld(), "random")
    with pytest.raises(ValidationError, match="views_per_phase"):
        Planner(ScriptedWorld(), "random", views_per_phase=[(0, 1)])


def test_full_uses_every_view_once():
    w = ScriptedWorld(grasp_after=1)
    plan = active_grasp(Planner(w, "full"))
    assert plan.n_phase1 == 34 and plan.n_phase2 == 0 and plan.chosen.n_views == 34
    assert sorted(plan.views) == list(range(34))


@pytest.mark.parametrize("kw, match", [({"alpha": 1.5}, "alpha"), ({"beta": -1}, "beta"),
                                        ({"min_views": 8}, "min_views"),
                                        ({"max_cycles": 0}, "max_cycles")])
def test_bad_thresholds(kw, match):
    with pytest.raises(ValidationError, match=match):
        Planner(ScriptedWorld(), "nbv", **kw)


def test_bad_strategy_and_empty_view_set():
    with pytest.raises(ValidationError, match="strategy"):
        Planner(ScriptedWorld(), "greedy")
    with pytest.raises(ValidationError, match="view set is empty"):
        Planner(ScriptedWorld(n_views=0), "nbv")


# -- the simulated world -------------------------------------------------------------

def test_swept_points_leave_out_contacts_and_table():
    from mantra import registry
    from mantra.grasp.synthesis import Grasp
    from mantra.interfaces.view_utility import GraspContacts
    from mantra.motion.reach import reach_waypoints
    from mantra.vision.grasp_geometry import swept_points

    hand = registry.create("hand", "wsg50", {})
    wrist = np.array([0.0, 0.0, 0.15, 1.0, 0.0, 0.0, 0.0])  # approach straight down
    q = hand.grasp_configuration()
    g = Grasp(wrist, q, 0.0, {}, reach_waypoints(wrist), hand.pregrasp_configuration(),
              "wsg50")
    S = swept_points(hand, g, table_height=0.0, margin=0.01)
    assert len(S) > 100 and S[:, 2].min() >= 0.01
    assert S[:, 2].max() > 0.2  # the pre-grasp is 10 cm above the grasp
    c = GraspContacts(S[:1], np.array([[0, 0, 1.0]]), np.ones(1), np.array([[0, 0, -1.0]]))
    S2 = swept_points(hand, g, c, table_height=0.0, margin=0.01)
    assert len(S2) < len(S) and np.linalg.norm(S2 - S[0], axis=1).min() > 0.01


def _map_world():
    from mantra.vision.episode import ActiveVisionConfig, SimulatedWorld
    from mantra.vision.occupancy import OccupancyMap

    w = SimulatedWorld.__new__(SimulatedWorld)  # only the map and the workspace are used
    w.occupancy = OccupancyMap(0.01).insert_cloud([[0.3, 0, 0]], origin=[0, 0, 0])
    w.timings, w._phase = {}, "phase2"
    w.cfg, w.center = ActiveVisionConfig(radii=[0.45, 0.6]), np.zeros(3)
    return w


def test_trajectory_leaving_the_workspace_is_a_clear_error():
    cand = Candidate(None, 1, None, np.array([[0.15, 0.0, 0.0], [2.0, 2.0, 2.0]]))
    with pytest.raises(ValidationError, match="cannot judge the grasp trajectory.*leaves"):
        _map_world().collision_probability(cand)


def test_collision_probability_free_occupied_unknown():
    w = _map_world()
    free = Candidate(None, 1, None, np.array([[0.105, 0.0, 0.0], [0.155, 0.0, 0.0]]))
    assert w.collision_probability(free) == 0.0  # known free voxels do not count
    hit = Candidate(None, 1, None, np.array([[0.305, 0.0, 0.0]]))
    assert w.collision_probability(hit) == pytest.approx(0.7)  # one hit, p = prob_hit
    unseen = Candidate(None, 1, None, np.array([[0.105, 0.2, 0.0], [0.105, 0.3, 0.1]]))
    assert w.collision_probability(unseen) == pytest.approx(0.75)  # two unknown voxels
    # eq. 6.15 as printed: a free voxel at its map probability (0.4 after one miss)
    est = free.collision
    assert est.n_free == 2 and est.probability == 0.0
    assert est.probability_as_printed == pytest.approx(1 - 0.6 ** 2)
    assert hit.collision.probability_as_printed == pytest.approx(0.7)
    assert unseen.collision.probability_as_printed == pytest.approx(0.75)
    w.cfg = w.cfg.model_copy(update={"free_voxels": "map_probability"})
    assert w.collision_probability(free) == pytest.approx(0.64)
    # observed again and again, free voxels clamp at 0.12: a long clear path is still
    # "certain" to collide as printed (0.88^n), while ours clears it
    from mantra.vision.occupancy import OccupancyMap

    m = OccupancyMap(0.01)
    for _ in range(10):
        m.insert_cloud([[0.3, 0, 0]], origin=[0, 0, 0])
    path = np.c_[np.arange(0.005, 0.25, 0.01), np.zeros(25), np.zeros(25)]
    e = m.collision_estimate(path)
    assert e.n_free == 25 and e.probability == 0.0
    assert e.probability_as_printed == pytest.approx(1 - (1 - m.clamp_min) ** 25, rel=1e-3)
    assert e.probability_as_printed > 0.95


def test_episode_config_rejects_bad_values():
    from mantra.vision.episode import ActiveVisionConfig

    with pytest.raises(Exception, match="voxel_size"):
        ActiveVisionConfig(voxel_size=0)
    with pytest.raises(Exception, match="strategy"):
        ActiveVisionConfig(strategy="greedy")


def test_episode_experts_are_checked_and_keep_the_table():
    from mantra.vision.episode import ActiveVisionConfig

    assert ActiveVisionConfig().expert_specs() is None  # eq. 5.19's defaults
    with pytest.raises(Exception, match="no_such_expert"):
        ActiveVisionConfig(experts=["contact_query", "no_such_expert"])
    with pytest.raises(Exception, match="reach_end"):
        ActiveVisionConfig(experts=[{"name": "support_plane", "params": {"reach_end": 3}}])
    with pytest.raises(Exception, match="at least one expert"):
        ActiveVisionConfig(experts=[])
    cfg = ActiveVisionConfig(table_height=0.01, experts=[
        "contact_query", "hand_configuration", "collision",
        {"name": "support_plane", "params": {"reach_end": True}}])
    specs = {sp["name"]: sp["params"] for sp in cfg.expert_specs()}
    assert specs["support_plane"] == {"reach_end": True, "table_height": 0.01}
    assert specs["collision"] == {"table_height": 0.01}
    # a list without a hard support plane gets the default one (the table is known)
    names = [sp["name"] for sp in ActiveVisionConfig(
        experts=["contact_query", "collision"]).expert_specs()]
    assert names == ["contact_query", "collision", "support_plane"]
    # the episode's synthesis runs with them
    from mantra.eval.active_grasp_trial import episode_config

    again = episode_config(cfg.model_dump())
    assert again.expert_specs() == cfg.expert_specs()


@pytest.mark.sim
@pytest.mark.slow
def test_short_sim_episode_on_a_box_with_wsg50(tmp_path):
    from mantra.eval.active_grasp_trial import write_figures, write_page
    from mantra.vision.episode import run_episode

    events = []
    cfg = {"width": 320, "height": 240, "hold_s": 0.5, "max_cycles": 2,
           "synthesis": {"n_candidates": 40, "n_iterations": 0}}
    ep = run_episode("box_050_050_050", cfg, seed=0, on_event=events.append)
    m = ep.metrics()
    assert m["views_phase1"] >= 2 and m["views_total"] == len(events) == len(ep.plan.views)
    assert [e["index"] for e in events] == ep.plan.views and ep.plan.views[0] == 0
    assert ep.plan.chosen is not None and 0.0 <= m["collision_probability"] <= 1.0
    assert ep.execution and isinstance(ep.success, bool)
    assert ep.occupancy.n_scans == m["views_total"] and len(ep.cloud) > 500
    assert m["wall_phase1_s"] > 0 and "time_execution_s" in m
    figs = write_figures(ep, tmp_path)
    assert {"views", "occupancy", "contact_regions", "swept_volume"} <= set(figs)
    assert all(p.stat().st_size > 10_000 for p in figs.values())
    assert write_page(ep, tmp_path / "ep.html").stat().st_size > 100_000
    # the random baseline with the nbv episode's counts
    rnd = run_episode("box_050_050_050", {**cfg, "strategy": "random",
                                          "views_per_phase": m["views_per_phase"]},
                      seed=0, execute=False)
    assert rnd.plan.views_per_phase() == [tuple(x) for x in m["views_per_phase"]]


def test_cli_bad_strategy_is_one_line_exit_2(capsys):
    from mantra.cli.main import main

    with pytest.raises(SystemExit) as exc:
        main(["vision", "run", "--object", "mug", "--strategy", "greedy"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "'greedy' is not a choice; choose one of nbv, random, full" in err
    assert "Traceback" not in err


def test_object_touched_by_the_contact_links_at_the_grasp_pose_is_not_a_collision():
    """Surface seen after the grasp was planned, where the contact links close at the
    grasp pose, is the contact region (left out of Lambda_c); the same voxels elsewhere
    on the reach would count."""
    from types import SimpleNamespace

    from mantra import registry
    from mantra.geometry.hand_surface import link_surface, world_link_poses
    from mantra.grasp.synthesis import Grasp
    from mantra.motion.reach import reach_waypoints
    from mantra.vision.grasp_geometry import swept_points

    hand = registry.create("hand", "wsg50", {})
    wrist = np.array([0.0, 0.0, 0.15, 1.0, 0.0, 0.0, 0.0])  # approach straight down
    q = hand.grasp_configuration()
    g = Grasp(wrist, q, 0.0, {}, reach_waypoints(wrist), hand.pregrasp_configuration(),
              "wsg50")
    surf = link_surface(hand, list(hand.contact_links), n_per_link=256)
    pads = surf.world_points(world_link_poses(hand, wrist[None], q[None]))[0]
    w = _map_world()
    w.hand = hand
    from mantra.vision.occupancy import OccupancyMap

    w.occupancy = OccupancyMap(0.0025).insert_cloud(pads, origin=[0.0, 0.0, 0.6])  # the object
    # where the pads close
    w.cloud = lambda: (pads, np.tile([0.0, 0.0, 0.6], (len(pads), 1)))
    w.object_model = lambda: SimpleNamespace(points=pads)
    w._normals = np.tile([0.0, 0.0, 1.0], (len(pads), 1))
    reach = swept_points(hand, g, None, table_height=0.0, margin=0.01)
    assert w.occupancy.collision_estimate(reach, workspace=[[-1] * 3, [1] * 3]).n_occupied > 0
    cand = Candidate(g, 1, None, reach.copy(), reach=reach)
    w.collision_probability(cand)  # the contact region is cut from the reach
    assert cand.collision.n_occupied == 0 and len(cand.swept) < len(reach)
    # without the re-estimate (no cloud yet) the pads' voxels are collisions
    w.cloud = lambda: (np.zeros((0, 3)), np.zeros((0, 3)))
    cand = Candidate(g, 1, None, reach.copy(), reach=reach)
    w.collision_probability(cand)
    assert cand.collision.n_occupied > 0


def test_a_grasp_counts_as_found_only_with_contacts_on_every_demonstrated_link():
    """Alg. 9's "a grasp exists" (ActiveVisionConfig.min_link_contacts): a grasp whose
    contact links touch Gamma_t on one side only (the other finger planned on the unseen
    side) is not found; with both pads on observed surface, or the test off, it is."""
    from types import SimpleNamespace

    from mantra import registry
    from mantra.geometry.hand_surface import link_surface, world_link_poses
    from mantra.grasp.synthesis import Grasp
    from mantra.motion.reach import reach_waypoints
    from mantra.vision.episode import ActiveVisionConfig, SimulatedWorld

    hand = registry.create("hand", "wsg50", {})
    wrist = np.array([0.0, 0.0, 0.15, 1.0, 0.0, 0.0, 0.0])
    q = hand.pregrasp_configuration()  # pads 13 cm apart: one pad's points miss the other
    g = Grasp(wrist, q, 0.0, {}, reach_waypoints(wrist), q, "wsg50")
    links = list(hand.contact_links)
    assert len(links) == 2
    surf = link_surface(hand, links, n_per_link=256)
    pads = surf.world_points(world_link_poses(hand, wrist[None], q[None]))[0]
    one_side = pads[surf.owner == 0]
    w = SimpleNamespace(hand=hand, model=SimpleNamespace(contact_models=dict.fromkeys(links)),
                        cfg=ActiveVisionConfig(hand="wsg50"))
    n = w.cfg.min_link_contacts
    assert n >= 1
    assert SimulatedWorld._has_link_contacts(w, g, pads)
    assert not SimulatedWorld._has_link_contacts(w, g, one_side)
    # exactly n points in each pad's contact region pass, n - 1 in one of them fail
    from mantra.vision.grasp_geometry import contact_regions

    reg = contact_regions(hand, g, pads, w.cfg.contact_distance)
    a, b = (reg[ln] for ln in links)
    assert SimulatedWorld._has_link_contacts(w, g, pads[np.r_[a[:n], b[:n]]])
    assert not SimulatedWorld._has_link_contacts(w, g, pads[np.r_[a[:n], b[:n - 1]]])
    w.cfg = ActiveVisionConfig(hand="wsg50", min_link_contacts=0)
    assert SimulatedWorld._has_link_contacts(w, g, one_side)


@pytest.mark.sim
@pytest.mark.slow
@pytest.mark.parametrize("obj, seed", [("mug", 0), ("duck", 2)])
def test_sim_safety_views_clear_the_reach_of_the_dlr_hit2(obj, seed):
    """The defect this guards against: the collision probability stayed 1 in every cycle
    (mug: 1.0 and 1.0 over two cycles) because safety exploration stopped early and the
    contact region seen after planning counted as a collision.

    The duck runs seed 2, the first seed that exercises the clearing with the support plane
    (issue 23). Seed 0 plans a low side grasp first whose reach stays at probability 1
    after the 5 safety views the cycle allows (issue 25 tracks that case). Since the plane
    projects its samples, seed 1's first grasp has a reach phase 1 already saw
    (probability 0, no safety view)."""
    from mantra.vision.episode import run_episode

    # the four-finger wrap, whose reach phase 1 leaves unobserved on both objects (the
    # default tripod's reach on the duck is already seen after phase 1)
    cfg = {"hand": "dlr_hit2", "demonstration": "dlr_hit2_cylinder", "width": 320,
           "height": 240, "max_cycles": 2, "min_link_contacts": 0,
           "synthesis": {"n_candidates": 60, "n_iterations": 10}}
    plan = run_episode(obj, cfg, seed=seed, execute=False).plan
    first = plan.cycles[0]
    assert first.prior_collision_probability >= 0.5  # phase 1 left the reach unobserved
    assert len(first.phase2_views) >= 1
    assert first.accepted and first.collision_probability <= 0.5
    assert plan.safe and plan.chosen is first.candidate
