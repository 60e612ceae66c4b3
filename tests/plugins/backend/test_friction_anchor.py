"""PyBullet's friction anchors hold a settled grip (``friction_anchor: hold``): a committed
Robotiq 2F-85 grasp of the flat soap bar, replayed without them, slides through the pads
during the lift and the hold; with them it stays (results/friction_anchor/). MuJoCo's soft
contacts creep the same way, and its noslip solver (``noslip_iterations``) holds it."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
STORE = ROOT / "results" / "flat_objects" / "flat_objects_robotiq_2f85_c5f26d4.sqlite"


def _replay(anchor: str, backend_name: str = "pybullet", params: dict | None = None) -> float:
    from mantra import registry
    from mantra.grasp import execution as ex
    from mantra.objects import get_object

    con = sqlite3.connect(f"file:{STORE}?mode=ro&immutable=1", uri=True)
    m = json.loads(con.execute("select metrics from trials where method='kde' and "
                               "object='soap_bar' and trial=0").fetchone()[0])
    con.close()
    hand = registry.create("hand", "robotiq_2f85", {})
    backend = registry.create("backend", backend_name,
                              params if params is not None else {"friction_anchor": anchor})
    pre, hf = np.asarray(m["pregrasp_joints"]), np.asarray(m["grasp_joints"])
    try:
        out = ex.grasp_trial(backend, get_object("soap_bar", ROOT / "results" / "flat_objects"
                                                 / "flat_set.yaml"), hand,
                             (np.array([m["pregrasp_pose"], m["wrist_pose"]]),
                              np.stack([pre, pre])), hf, q_squeeze=ex.squeeze_target(hand, hf),
                             lift_height=0.2, hold_s=2.0)
    finally:
        backend.close()
    assert out.success
    return float(out.slip)


@pytest.mark.sim
def test_a_settled_grip_is_held_with_anchors_and_creeps_without():
    pytest.importorskip("pybullet")
    off, hold = _replay("off"), _replay("hold")
    assert off == pytest.approx(0.0134, abs=0.002)  # the store's own slip: 13.4 mm
    assert hold < 0.008  # 6.7 mm: half of it, the slide of the lift and the hold, is gone


def test_the_setting_reads_the_old_bool():
    pytest.importorskip("pybullet")
    from mantra import registry
    from mantra.errors import ConfigError

    def setting(v):
        return registry.create("backend", "pybullet", {"friction_anchor": v}).params.friction_anchor

    assert registry.create("backend", "pybullet", {}).params.friction_anchor == "hold"
    assert (setting(True), setting(False), setting("always")) == ("always", "off", "always")
    with pytest.raises(ConfigError, match="friction_anchor"):
        setting("sometimes")


@pytest.mark.sim
def test_mujoco_creeps_without_its_noslip_solver_and_holds_with_it():
    pytest.importorskip("mujoco")
    off = _replay("", "mujoco", {})
    noslip = _replay("", "mujoco", {"noslip_iterations": 5})
    assert off > 0.012  # 19.4 mm: more than PyBullet's 13.4 mm without anchors
    assert noslip < 0.005  # 2.5 mm
