"""Reports say when failed grasps lost the object (issue 23)."""

from __future__ import annotations

from mantra.eval.report import _loss_table
from mantra.eval.store import TrialRecord


def _rec(i, success, metrics, status="ok", method="gmm"):
    return TrialRecord(f"k{i}", method, "c", f"o{i}", 0, i, status, success, metrics, None, 0.0)


def test_loss_table_counts_each_phase():
    recs = [_rec(0, True, {"lift_height_achieved": 0.2, "loss_phase": ""}),
            _rec(1, False, {"lift_height_achieved": 0.0, "loss_phase": "never_touched"}),
            _rec(2, False, {"lift_height_achieved": 0.0, "loss_phase": "never_rose"}),
            _rec(3, False, {"lift_height_achieved": 0.0, "loss_phase": "never_rose"}),
            _rec(4, False, {"lift_height_achieved": 0.0, "loss_phase": "dropped_in_hold"}),
            _rec(5, False, {"reason": "every candidate grasp was rejected"}),
            _rec(6, False, {"lift_height_achieved": 0.0}),  # an older store: no phase
            _rec(7, False, {}, status="failed")]            # did not run: not counted
    md = "\n".join(_loss_table(recs, ["gmm"], ["c"]))
    assert "When the object was lost" in md
    assert "| gmm | c | 6 | 1 | 2 | 0 | 1 | 1 | 1 |" in md


def test_no_table_for_stores_without_phases():
    assert _loss_table([_rec(0, False, {"lift_height_achieved": 0.0})], ["gmm"], ["c"]) == []
