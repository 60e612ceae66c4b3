"""The guarded close (mantra.grasp.guarded_close): fingers, couplings, and a finger that
touches waiting for the others."""

from types import SimpleNamespace

import numpy as np
import pytest

import mantra
from mantra.errors import ValidationError
from mantra.grasp import execution as ex
from mantra.grasp.guarded_close import (
    GuardedClose,
    check_independent_fingers,
    finger_of_joints,
    guarded_close_for,
    guarded_phase,
)

TRIPOD_LINKS = ["index_middle", "index_distal", "middle_middle", "middle_distal",
                "thumb_distal"]


@pytest.fixture(scope="module")
def dlr():
    return mantra.registry.create("hand", "dlr_hit2", {})


def test_a_finger_is_the_first_movable_joint_from_the_palm(dlr):
    f = dict(zip(dlr.joint_names, finger_of_joints(dlr), strict=True))
    assert f["index_distal_joint"] == f["index_proximal_joint"] == "index_abduction_joint"
    assert f["thumb_middle_joint"] == "thumb_abduction_joint"
    assert len(set(f.values())) == 5


@pytest.mark.parametrize("name", ["wsg50", "robotiq_2f85", "softhand"])
def test_hands_whose_coupling_ties_two_fingers_are_refused(name):
    hand = mantra.registry.create("hand", name, {})
    with pytest.raises(ValidationError, match="closing: linear"):
        check_independent_fingers(hand)


def test_a_synergy_over_separate_motors_is_not_a_coupling():
    """The Allegro's synergies (mantra's, over its 16 motors) tie no transmission: its
    fingers can be guarded; the WSG 50's jaws (a mimic joint) and the SoftHand's tendon
    cannot, whatever their synergies say."""
    allegro = mantra.registry.create("hand", "allegro", {})
    assert len(allegro.doa_names) == 2  # fingers, thumb: across four fingers
    check_independent_fingers(allegro)
    with pytest.raises(ValidationError, match="mimic joint"):
        check_independent_fingers(mantra.registry.create("hand", "wsg50", {}))
    with pytest.raises(ValidationError, match="tendon synergy 'synergy'"):
        check_independent_fingers(mantra.registry.create("hand", "softhand", {}))


def test_grasp_fingers_from_the_demonstrated_links_or_the_motion(dlr):
    g = guarded_close_for(dlr, TRIPOD_LINKS)
    assert g.grasp_fingers == {"index_abduction_joint", "middle_abduction_joint",
                               "thumb_abduction_joint"}
    pre = np.zeros(dlr.n_joints)
    hf = pre.copy()
    hf[dlr.joint_index("thumb_proximal_joint")] = 0.4
    hf[dlr.joint_index("ring_middle_joint")] = 0.01  # too little to take part
    assert guarded_close_for(dlr, None, pre, hf).grasp_fingers == {"thumb_abduction_joint"}
    with pytest.raises(ValidationError, match="not links of hand"):
        guarded_close_for(dlr, ["no_such_link"])
    with pytest.raises(ValidationError, match="no finger"):
        guarded_close_for(dlr, ["palm"])


class _Engine:
    """Records the joint targets; the thumb touches from the start, the index from
    ``index_from`` on (engine steps; never if None)."""

    timestep = 0.01

    def __init__(self, index_from):
        self.hand = SimpleNamespace(body=1)
        self.targets, self.n, self.index_from = [], 0, index_from

    def set_hand_target(self, pose, q):
        self.targets.append(np.array(q, dtype=float))

    def step(self, n=1):
        self.n += n

    def contacts(self, body_a, body_b=None):
        return np.zeros((0, 5))

    def link_contacts(self, body_a, body_b):
        out = {"thumb_distal": 1.0}
        if self.index_from is not None and self.n >= self.index_from:
            out["index_distal"] = 1.0
        return out


def _guard(dlr):
    """Two grasp fingers, the thumb and the index."""
    names = {"thumb_abduction_joint": "thumb", "index_abduction_joint": "index"}
    return GuardedClose(tuple(names.get(f, f) for f in finger_of_joints(dlr)),
                        {"thumb_distal": "thumb", "index_distal": "index"},
                        frozenset({"thumb", "index"}))


def test_a_touching_finger_waits_for_the_others(dlr):
    g = _guard(dlr)
    thumb, index = dlr.joint_index("thumb_proximal_joint"), dlr.joint_index("index_proximal_joint")
    q0, q1 = np.zeros(dlr.n_joints), np.zeros(dlr.n_joints)
    q1[[thumb, index]] = 0.6
    eng = _Engine(index_from=20)
    guarded_phase(eng, ex.follow, np.zeros(7), q0, q1, 0.3, {"max_penetration": 0.0}, 7, g)
    T = np.array(eng.targets)
    before = T[:18]
    assert np.all(before[:, thumb] == 0.0)  # the thumb touched: it waited ...
    assert before[-1, index] > 0.1  # ... while the index closed
    assert np.allclose(T[-1], q1)  # then both closed on, to the linear close's targets
    assert np.all(np.diff(T[:, thumb]) >= 0) and T[25, thumb] > 0


def test_a_finger_that_never_touches_stops_no_one_for_long(dlr):
    g = _guard(dlr)
    thumb = dlr.joint_index("thumb_proximal_joint")
    q0, q1 = np.zeros(dlr.n_joints), np.full(dlr.n_joints, 0.5)
    eng = _Engine(index_from=None)
    guarded_phase(eng, ex.follow, np.zeros(7), q0, q1, 0.3, {"max_penetration": 0.0}, 7, g)
    T = np.array(eng.targets)
    assert np.allclose(T[-1], q1)
    n = 30  # steps of the linear phase
    assert np.all(T[: int(g.max_wait * n) - 5, thumb] == 0.0)
    assert len(T) <= int(g.max_wait * n) + n + 5


def test_grasp_trial_settings_check_the_closing():
    from mantra.eval.grasp_trial import check_closing

    check_closing("linear", "wsg50", "grasp trial")
    check_closing("guarded", "dlr_hit2", "grasp trial")
    with pytest.raises(ValidationError, match="closing must be one of"):
        check_closing("gentle", "dlr_hit2", "grasp trial")
    with pytest.raises(ValidationError, match="grasp trial: closing: guarded needs"):
        check_closing("guarded", "wsg50", "grasp trial")


def test_active_vision_config_checks_the_closing():
    from mantra.vision.episode import ActiveVisionConfig

    assert ActiveVisionConfig(hand="dlr_hit2", closing="guarded").closing == "guarded"
    with pytest.raises(Exception, match="fingers that move independently"):
        ActiveVisionConfig(hand="wsg50", closing="guarded")


@pytest.mark.sim
@pytest.mark.parametrize("backend", ["pybullet", "mujoco", "sapien"])
def test_the_tripod_lifts_with_a_guarded_close_and_contacts_name_links(backend, dlr):
    pytest.importorskip(backend)
    from mantra.grasp import bundled_demo, load_demonstration
    from mantra.grasp.recording import demonstration_plan
    from mantra.objects import get_object

    demo = load_demonstration(bundled_demo("dlr_hit2_tripod"))
    traj, q, qs = demonstration_plan(dlr, demo)
    eng = mantra.registry.create("backend", backend, {})
    try:
        out = ex.grasp_trial(eng, get_object("box_050_050_050"), dlr, traj, q, q_squeeze=qs,
                             guard=guarded_close_for(dlr, TRIPOD_LINKS))
        assert out.success, out.reason
        touching = eng.link_contacts(eng.hand.body, eng.object_ids[0])
        assert touching and set(touching) <= set(dlr.link_names)
        assert {"thumb_distal"} <= set(touching) and all(f >= 0 for f in touching.values())
    finally:
        eng.close()
