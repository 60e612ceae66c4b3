"""The grip settles until it is still before the lift (``settle_grip``): a grip that is
still at the fixed settle time is lifted then, one that still moves waits (at most
``settle_max_s``), and on the DLR/HIT II's arm grasps that settling is no longer counted
as slip."""

import json
import math
import sqlite3
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from mantra.grasp.execution import (
    STILL_OBJECT_M,
    STILL_WINDOW_S,
    settle_grip,
)

ROOT = Path(__file__).resolve().parents[2]


class DriftingGrip:
    """A backend whose object slides along the hand's x at ``speed`` m/s until
    ``stop_s`` and whose first joint creeps at ``joint_speed`` rad/s until ``joint_stop_s``."""

    timestep = 1.0 / 240.0

    def __init__(self, speed=0.0, stop_s=0.0, joint_speed=0.0, joint_stop_s=0.0):
        self.n_steps = 0
        self.speed, self.stop_s = speed, stop_s
        self.joint_speed, self.joint_stop_s = joint_speed, joint_stop_s
        self.hand = SimpleNamespace(body=1)
        self.targets = []
        self.settled_at = []  # (step, object id) of each grip_settled call

    @property
    def t(self):
        return self.n_steps * self.timestep

    def set_hand_target(self, pose, q):
        self.targets.append(np.array(q))

    def step(self, n=1):
        self.n_steps += n

    def contacts(self, body_a, body_b=None):
        return np.zeros((0, 5))

    def get_hand_pose(self):
        return np.array([0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 1.0])

    def get_object_pose(self, object_id):
        x = self.speed * min(self.t, self.stop_s)
        return np.array([x, 0.0, 0.1, 0.0, 0.0, 0.0, 1.0])

    def get_hand_configuration(self):
        return np.array([self.joint_speed * min(self.t, self.joint_stop_s), 0.0])

    def grip_settled(self, object_id):
        self.settled_at.append((self.n_steps, object_id))


def _settle(backend, settle_s=0.3, settle_max_s=2.0):
    track = {"max_penetration": 0.0}
    qs = np.array([0.5, 0.5])
    return settle_grip(backend, 0, np.array([0, 0, 0.3, 0, 0, 0, 1.0]), qs, settle_s,
                       settle_max_s, track)


def test_a_still_grip_is_lifted_at_the_fixed_time():
    b = DriftingGrip()
    assert _settle(b) == 0.0
    assert b.n_steps == math.ceil(0.3 / b.timestep)  # exactly the fixed settle's steps
    assert all(np.array_equal(q, [0.5, 0.5]) for q in b.targets)  # held at the squeeze
    assert b.settled_at == [(b.n_steps, 0)]  # the engine hears of it once, at the end


def test_the_engine_hears_when_a_moving_grip_has_settled_and_duck_typed_ones_need_not():
    b = DriftingGrip(speed=0.02, stop_s=1.0)
    _settle(b)
    assert b.settled_at == [(b.n_steps, 0)]  # after the waiting, not before
    assert b.n_steps > math.ceil(0.3 / b.timestep)

    class Bare(DriftingGrip):
        grip_settled = None  # an engine without the hook settles just the same

    assert _settle(Bare()) == 0.0


def test_a_moving_object_is_waited_for():
    # 2 cm/s until 1.0 s: the windows ending at 1.1 s and later see it still
    b = DriftingGrip(speed=0.02, stop_s=1.0)
    extra = _settle(b)
    assert b.t == pytest.approx(0.3 + extra)
    assert 1.0 - 0.3 <= extra <= 1.1 - 0.3 + 1e-9
    # a slower drift (below STILL_OBJECT_M per window) counts as still
    slow = DriftingGrip(speed=0.5 * STILL_OBJECT_M / STILL_WINDOW_S, stop_s=5.0)
    assert _settle(slow) == 0.0


def test_moving_fingers_are_waited_for_too():
    b = DriftingGrip(joint_speed=0.5, joint_stop_s=0.8)
    assert 0.8 - 0.3 <= _settle(b) <= 0.9 - 0.3 + 1e-9


def test_the_settle_is_capped():
    b = DriftingGrip(speed=0.05, stop_s=100.0)
    extra = _settle(b, settle_max_s=0.5)
    assert extra == pytest.approx(0.5)
    assert b.t == pytest.approx(0.8)
    off = DriftingGrip(speed=0.05, stop_s=100.0)
    assert _settle(off, settle_max_s=0.0) == 0.0  # the fixed settle only, as before
    assert off.n_steps == math.ceil(0.3 / off.timestep)


def test_a_settle_shorter_than_a_window():
    b = DriftingGrip()
    assert _settle(b, settle_s=0.05) == 0.0
    assert b.n_steps == math.ceil(0.05 / b.timestep)


@pytest.mark.sim
def test_the_dlr_hit2_duck_no_longer_counts_its_settling_as_slip():
    """nbv's duck, trial 3, of the committed arm store (commit 0545888): the fingers push
    the 80 g duck about the hand for about a second after the squeeze; lifted after the
    fixed 0.3 s it "slipped" 4.6 cm, most of it before the lift's first centimetre."""
    pytest.importorskip("pybullet")
    from mantra import registry
    from mantra.eval.active_grasp_trial import episode_config
    from mantra.grasp import execution as ex
    from mantra.motion.arm_reach import ArmReach
    from mantra.objects import get_object

    store = ROOT / "results/active_vision_table6_1_arm/dlr_hit2.sqlite"
    con = sqlite3.connect(f"file:{store}?mode=ro&immutable=1", uri=True)
    try:
        spec = json.loads(con.execute("select value from meta where key='spec'").fetchone()[0])
        m = json.loads(con.execute("select metrics from trials where method='nbv' and "
                                   "object='duck' and trial=3").fetchone()[0])
    finally:
        con.close()
    cond = spec["conditions"][0]["params"]
    cfg = episode_config(spec["settings"], **cond)
    hand = registry.create("hand", cond["hand"], {})
    reach = ArmReach.from_dict(m, hand.flange_mount_pose())
    W = reach.wrist
    pre, hf = np.asarray(m["pregrasp_joints"]), np.asarray(m["grasp_joints"])
    out = {}
    for settle_max_s in (0.0, ex.SETTLE_MAX_S):
        backend = registry.create("backend", cfg.backend, dict(cfg.backend_params))
        try:
            out[settle_max_s] = ex.grasp_trial(
                backend, get_object("duck"), hand, (W[[0, -1]], np.stack([pre, pre])), hf,
                arm=reach, q_squeeze=ex.squeeze_target(hand, hf), lift_height=cfg.lift_height,
                hold_s=cfg.hold_s, settle_max_s=settle_max_s)
        finally:
            backend.close()
    fixed, settled = out[0.0], out[ex.SETTLE_MAX_S]
    assert fixed.success and fixed.slip > 0.03 and fixed.settle_s == 0.0
    assert settled.success and settled.settle_s > 0.3
    assert settled.slip < 0.01
