"""The glove report (issue 25): its code is recorded by the campaigns' rule (an untracked file
or an edited results README does not make the tree "dirty"; an edit to the code does), it
states its ground truth and shows both raw voltage ranges."""

import mantra.provenance as prov
from mantra.glove.evaluation import provenance


def test_the_glove_report_uses_the_campaigns_provenance_rule(monkeypatch):
    calls = []

    def fake_git(args, cwd):
        calls.append(args)
        if args[0] == "rev-parse":
            return "c" * 40 + "\n"
        # `git status --porcelain` would list this untracked file; the rule diffs the code
        assert args[0] == "diff" and "framework" in args
        return ""

    monkeypatch.setattr(prov, "_git", fake_git)
    p = provenance()
    assert p["commit"] == "c" * 40 and p["dirty"] is False and p["code_id"] == "c" * 40
    assert not any(a[0] == "status" for a in calls)

    def fake_git_dirty(args, cwd):
        return "c" * 40 + "\n" if args[0] == "rev-parse" else "diff --git a/framework/x.py\n"

    monkeypatch.setattr(prov, "_git", fake_git_dirty)
    p = provenance()
    assert p["dirty"] is True and p["code_id"].startswith("c" * 40 + "+dirty.")


def test_the_simulated_report_states_its_ground_truth_and_both_raw_ranges():
    """The simulated bench's report says what its ground truth is, and shows the raw
    mapping with the other voltage range beside the one evaluated (issue 25): the circuit
    specification's range, whose raw bias the thesis' calibration corrects."""
    import warnings

    from mantra.glove.bench import run_bench
    from mantra.glove.evaluation import (
        add_other_raw_range,
        bench_data_from_recording,
        evaluate_bench,
        report_markdown,
    )
    from mantra.glove.mapping import GloveRangeWarning

    rec = run_bench(0)
    res = add_other_raw_range(evaluate_bench(bench_data_from_recording(rec, "two_pose")),
                              rec, "two_pose")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GloveRangeWarning)
        spec = evaluate_bench(bench_data_from_recording(rec, "spec"))
    o = res["raw_other_range"]
    assert o["raw_range"] == "spec" and o["agreement"] == spec["raw"]["agreement"]
    assert abs(o["agreement"]["bias"]) > 5 * abs(res["raw"]["agreement"]["bias"])
    md = report_markdown(res)
    assert "Ground truth is the angle the simulated bench commands" in md
    assert (f"| Raw (eq. 5.24), the circuit specification's range V_min = {o['v_min']:.4f} V"
            in md)
    assert f"| {o['agreement']['bias']:.2f} | {o['agreement']['sd']:.2f} |" in md
