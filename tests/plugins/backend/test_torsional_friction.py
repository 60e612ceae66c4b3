"""The objects' torsional friction in PyBullet (``torsional_friction``, Bullet's spinning
friction): a committed DLR/HIT II grasp of the 4 cm cube, replayed with a hard point
contact (0.001 m, the default) turns out of the fingertips and falls; with a soft
fingertip's torsional friction (0.005 m, MuJoCo's default) the same grasp holds it."""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
STORE = ROOT / "results" / "offline_dlr_hit2" / "offline_dlr_hit2.sqlite"


def _replay(torsion: float) -> tuple[bool, float]:
    from mantra import registry
    from mantra.grasp import execution as ex
    from mantra.objects import get_object

    con = sqlite3.connect(f"file:{STORE}?mode=ro&immutable=1", uri=True)
    m = json.loads(con.execute("select metrics from trials where method='gmm' and "
                               "object='box_040_040_040' and trial=1").fetchone()[0])
    con.close()
    hand = registry.create("hand", "dlr_hit2", {})
    backend = registry.create("backend", "pybullet", {"torsional_friction": torsion})
    pre, hf = np.asarray(m["pregrasp_joints"]), np.asarray(m["grasp_joints"])
    try:
        out = ex.grasp_trial(backend, get_object("box_040_040_040"), hand,
                             (np.array([m["pregrasp_pose"], m["wrist_pose"]]),
                              np.stack([pre, pre])), hf, q_squeeze=ex.squeeze_target(hand, hf),
                             lift_height=0.2, hold_s=2.0, settle_max_s=2.0)
    finally:
        backend.close()
    return bool(out.success), float(out.slip)


@pytest.mark.sim
def test_a_fingertip_grip_holds_with_torsional_friction():
    pytest.importorskip("pybullet")
    hard, soft = _replay(0.001), _replay(0.005)
    assert not hard[0]  # as stored: the cube turns out and falls
    assert soft[0] and soft[1] < 0.01


def test_the_objects_get_the_setting():
    pb = pytest.importorskip("pybullet")
    from mantra import registry
    from mantra.errors import ConfigError
    from mantra.objects import get_object

    assert registry.create("backend", "pybullet", {}).params.torsional_friction == 0.001
    for v in (0.001, 0.005):
        backend = registry.create("backend", "pybullet", {"torsional_friction": v})
        try:
            backend.reset()
            body = backend.load_object(get_object("box_040_040_040"))
            info = pb.getDynamicsInfo(body, -1, physicsClientId=backend.client)
            assert info[7] == pytest.approx(v)  # spinning friction
        finally:
            backend.close()
    with pytest.raises(ConfigError):
        registry.create("backend", "pybullet", {"torsional_friction": -1})
