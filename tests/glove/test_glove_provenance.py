"""The glove report records its code by the campaigns' rule (issue 25): an untracked file
or an edited results README does not make the tree "dirty"; an edit to the code does."""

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
