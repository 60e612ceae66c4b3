"""Provenance of campaign results, resume across code changes, retried errors, both
paired t-tests and the Fig. 5.11 table (issue 10)."""

import os
import sqlite3
from pathlib import Path

import pytest

from mantra.errors import ConfigError, MantraError
from mantra.eval import ResultStore, load_campaign, run_campaign
from mantra.eval.report import build_report
from mantra.eval.stats import paired_tests, rates_by
from mantra.eval.store import CodeProvenance, code_provenance

HERE = Path(__file__).parent


@pytest.fixture(autouse=True)
def _importable_trials(monkeypatch):
    monkeypatch.syspath_prepend(str(HERE))
    monkeypatch.setenv("PYTHONPATH", str(HERE) + os.pathsep + os.environ.get("PYTHONPATH", ""))


def spec(**over):
    d = {"campaign": "coins", "trial": "campaign_trials:coin_trial",
         "methods": [{"name": "a", "params": {"p": 0.8}}, {"name": "b", "params": {"p": 0.3}}],
         "conditions": [{"name": "opt", "params": {"optimise": True}},
                        {"name": "no_opt", "params": {"optimise": False}},
                        {"name": "crashy", "params": {"crash_object": "o2"}}],
         "objects": ["o1", "o2", "o3"], "trials": 3, "seed": 1,
         "executor": {"name": "local", "params": {"workers": 0}}}
    d.update(over)
    return load_campaign(d)


def test_every_trial_records_the_code(tmp_path):
    run_campaign(spec(), tmp_path / "r.sqlite", progress=False)
    here = code_provenance()
    with ResultStore(tmp_path / "r.sqlite") as s:
        recs = s.records()
    assert {(r.code_version, r.code_commit, r.code_dirty, r.code_id) for r in recs} == {
        (here.version, here.commit, here.dirty, here.id)}
    md = build_report(tmp_path / "r.sqlite", tmp_path / "rep")["markdown"].read_text()
    assert "Code that produced these results" in md and here.version in md
    if here.commit:
        assert here.commit in md


def _add_foreign(path, code):
    s = spec()
    from mantra.eval.campaign import enumerate_tasks
    t = enumerate_tasks(s)[0]
    with ResultStore(path) as st:
        st.set_meta("fingerprint", s.fingerprint())
        st.add(t.key, t.seed, "ok", True, {}, code=code)


def test_resume_refuses_other_code_unless_allowed(tmp_path):
    store = tmp_path / "r.sqlite"
    _add_foreign(store, CodeProvenance("0.0.1", "f" * 40, False, "f" * 40))
    with pytest.raises(MantraError, match="f{40}.*--allow-code-change"):
        run_campaign(spec(), store, resume=True, progress=False)
    s = run_campaign(spec(), store, resume=True, progress=False, allow_code_change=True)
    assert s.done_before == 1 and s.ran == 2 * 3 * 3 * 3 - 1


def test_old_store_without_provenance_opens_and_resume_needs_the_flag(tmp_path):
    store = tmp_path / "old.sqlite"
    db = sqlite3.connect(store)
    db.executescript("""
    CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
    CREATE TABLE trials (key TEXT PRIMARY KEY, method TEXT NOT NULL, condition TEXT NOT NULL,
      object TEXT NOT NULL, trial INTEGER NOT NULL, seed INTEGER NOT NULL,
      status TEXT NOT NULL, success INTEGER NOT NULL, metrics TEXT NOT NULL, error TEXT,
      finished REAL NOT NULL);
    INSERT INTO meta VALUES ('schema_version', '1');
    INSERT INTO trials VALUES ('a/opt/o1/0', 'a', 'opt', 'o1', 0, 5, 'ok', 1, '{}', NULL, 0.0);
    """)
    db.execute("INSERT INTO meta VALUES ('fingerprint', ?)", (f'"{spec().fingerprint()}"',))
    db.commit()
    db.close()
    with ResultStore(store) as s:
        (rec,) = s.records()
        assert rec.code_id is None and s.get_meta("schema_version") == 2
    md = build_report(store, tmp_path / "rep")["markdown"].read_text()
    assert "unknown code" in md
    with pytest.raises(MantraError, match="unknown code.*--allow-code-change"):
        run_campaign(spec(), store, resume=True, progress=False)


def test_retry_errors_reruns_errors_not_failed_grasps(tmp_path):
    store = tmp_path / "r.sqlite"
    first = run_campaign(spec(), store, progress=False)
    assert first.failed == 2 * 3  # crashy/o2, both methods, 3 trials
    with ResultStore(store) as s:
        before = {r.key: r for r in s.records()}
    again = run_campaign(spec(), store, resume=True, retry_errors=True, progress=False)
    assert again.ran == 6 and again.done_before == len(before) - 6
    with ResultStore(store) as s:
        after = {r.key: r for r in s.records()}
    lost = [k for k, r in before.items() if r.status == "ok" and not r.success]
    assert lost and all(after[k].finished == before[k].finished for k in lost)
    with pytest.raises(MantraError, match="resume"):
        run_campaign(spec(), tmp_path / "new.sqlite", retry_errors=True, progress=False)


def test_cli_resume_flags_one_line_error(tmp_path):
    from helpers import run_cli
    store = tmp_path / "r.sqlite"
    _add_foreign(store, CodeProvenance("0.0.1", "e" * 40, True, "e" * 40 + "+dirty.abc"))
    f = tmp_path / "c.yaml"
    import yaml
    f.write_text(yaml.safe_dump(spec().model_dump(mode="json")))
    r = run_cli("campaign", "resume", str(f), "--store", str(store), "--no-progress")
    assert r.returncode == 2 and "e" * 40 in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_unknown_object_rejected_up_front(tmp_path):
    s = load_campaign({"campaign": "x", "trial": "grasp",
                       "methods": [{"name": "gmm", "params": {"density": "gmm"}}],
                       "objects": ["box_050_050_050", "no_such_thing"]})
    with pytest.raises(ConfigError, match="no_such_thing"):
        run_campaign(s, tmp_path / "r.sqlite", progress=False)
    assert not (tmp_path / "r.sqlite").exists()


def test_both_paired_tests():
    # a wins on every trial by the same margin on o1 only: over trials the differences
    # are constant (p = 0), over objects they are not
    a = {(o, t): (o == "o1") or (t % 2 == 0) for o in ("o1", "o2", "o3") for t in range(4)}
    b = {(o, t): t % 2 == 0 for o in ("o1", "o2", "o3") for t in range(4)}
    assert rates_by(a, "trial") == {0: 1.0, 1: 1 / 3, 2: 1.0, 3: 1 / 3}
    assert rates_by(a, "object")["o1"] == 1.0
    tt = paired_tests(a, b)
    assert tt["trials"].n_pairs == 4 and tt["objects"].n_pairs == 3
    assert tt["trials"].mean_difference == pytest.approx(tt["objects"].mean_difference)
    assert tt["trials"].p_value != tt["objects"].p_value


def test_thesis_figure_names_only_for_the_thesis_grasp_protocol():
    """Fig. 5.9 / 5.11 name the parallel-gripper grasp protocol of section 5.6; the same
    protocol with a dexterous hand, or another trial kind, gets plain names."""
    from mantra.eval.report import thesis_figure_names

    assert thesis_figure_names({"trial": "grasp", "settings": {"hand": "wsg50"}})
    assert thesis_figure_names({"trial": "grasp"})  # the grasp trial's default hand
    assert not thesis_figure_names({"trial": "grasp", "settings": {"hand": "softhand"}})
    assert not thesis_figure_names({"trial": "grasp", "settings": {"hand": "dlr_hit2"}})
    assert not thesis_figure_names({"trial": "active_grasp"})


def test_fig_5_11_is_synthesis_on_optimised_trials(tmp_path):
    run_campaign(spec(), tmp_path / "r.sqlite", progress=False)
    md = build_report(tmp_path / "r.sqlite", tmp_path / "rep")["markdown"].read_text()
    # a coin trial is not the thesis' grasp protocol: same tables, no thesis figure names
    # (tests/eval/test_grasp_campaign.py checks them on a grasp campaign)
    assert "Fig. 5.9" not in md and "Fig. 5.11" not in md
    fig = md.split("## Grasp synthesis runtime")[1].split("##")[0]
    # opt and crashy (optimise defaults to true) count; crashy/o2 errors do not
    assert "(opt, crashy)" in fig and "no_opt" not in fig
    row = next(ln for ln in fig.splitlines() if ln.startswith("| a |"))
    # 0.005 + 0.01 + 0.03 per trial, execution (0.02) not included; 9 + 6 trials
    assert "0.045 s" in row and row.rstrip().endswith("| 15 |")
    assert "## Per-stage wall time, all conditions" in md
    assert "over trials" in md and "over objects" in md


def test_code_is_taken_at_launch_and_a_change_warns(tmp_path, monkeypatch):
    """A commit landing while the first trial runs is not what the trials ran: the store
    records the code at launch, and the run warns that the tree changed."""
    import campaign_trials

    import mantra.eval.campaign as campaign_mod
    import mantra.eval.store as store_mod
    import mantra.provenance as provenance_mod
    from mantra.errors import CodeChangedWarning

    launch = CodeProvenance("1.0", "a" * 40, False, "a" * 40)
    later = CodeProvenance("1.0", "b" * 40, False, "b" * 40)
    state = {"now": launch}
    monkeypatch.setattr(provenance_mod, "current_code_provenance", lambda: state["now"])
    monkeypatch.setattr(campaign_mod, "current_code_provenance", lambda: state["now"])
    orig = campaign_trials.coin_trial

    def trial(task):
        state["now"] = later
        return orig(task)

    monkeypatch.setattr(campaign_trials, "coin_trial", trial)
    store_mod.code_provenance.cache_clear()
    try:
        with pytest.warns(CodeChangedWarning, match="b" * 40):
            run_campaign(spec(), tmp_path / "r.sqlite", progress=False)
        with ResultStore(tmp_path / "r.sqlite") as s:
            assert {r.code_id for r in s.records()} == {"a" * 40}
    finally:
        store_mod.code_provenance.cache_clear()


def test_only_edits_to_the_code_make_the_tree_dirty(monkeypatch):
    """A results README or a test edited during a campaign does not change what trials
    run; an edit under framework/ or plugins/ does."""
    from mantra import provenance as st

    edited = []

    def fake_git(args, cwd):
        if args[0] == "rev-parse":
            return "a" * 40 + "\n"
        paths = args[args.index("--") + 1:]
        return "".join(f"diff --git a/{e}\n" for e in edited
                       if any(e == p or e.startswith(p + "/") for p in paths))

    monkeypatch.setattr(st, "_git", fake_git)
    edited[:] = ["results/push_table7_1/README.md", "tests/eval/test_store.py"]
    assert st.current_code_provenance().dirty is False
    edited.append("plugins/forward_models/emdn.py")
    here = st.current_code_provenance()
    assert here.dirty is True and here.id.startswith("a" * 40 + "+dirty.")


def test_the_report_shows_success_with_a_slip_limit(tmp_path):
    """Beside the success criterion the report gives success with the object moved at most
    SLIP_LIMIT in the hand (issue 25): a success that slipped more counts as a failure
    there, a failure stays one, and a cell whose successes record no slip says n/a."""
    from mantra.eval.campaign import enumerate_tasks
    from mantra.eval.report import SLIP_LIMIT

    s = spec(conditions=[{"name": "opt", "params": {"optimise": True}}])
    tasks = enumerate_tasks(s)
    path = tmp_path / "slip.sqlite"
    here = code_provenance()
    # method a: object o1 lifts 3 times (slips 0.2 cm, 0.8 cm, 3 cm), o2 fails 3 times with
    # no execution, o3 lifts 3 times without a slip metric in one: a's cell is n/a
    # method b: every trial lifts, slips alternate 0.5 cm and 2 cm
    with ResultStore(path) as st:
        st.set_meta("fingerprint", s.fingerprint())
        st.set_meta("spec", s.model_dump(mode="json") if hasattr(s, "model_dump") else {})
        for t in tasks:
            k = t.key
            if k.method == "b":
                st.add(k, t.seed, "ok", True, {"slip": 0.005 if k.trial % 2 == 0 else 0.02},
                       code=here)
            elif k.object == "o1":
                st.add(k, t.seed, "ok", True, {"slip": (0.002, 0.008, 0.03)[k.trial]}, code=here)
            elif k.object == "o2":
                st.add(k, t.seed, "ok", False, {}, code=here)
            else:
                st.add(k, t.seed, "ok", True, {} if k.trial == 0 else {"slip": 0.001}, code=here)
    md = build_report(path, tmp_path / "rep")["markdown"].read_text()
    lim = f"{100 * SLIP_LIMIT:g} cm"
    assert f"success, slip <= {lim}" in md
    rows = {line.split("|")[1].strip(): line for line in md.splitlines()
            if line.startswith("| a | opt") or line.startswith("| b | opt")}
    assert rows["a"].rstrip().endswith("| n/a | n/a |")
    # b: per object 2 of 3 trials (trials 0 and 2) within the limit -> 66.7%
    assert "| 100.0% |" in rows["b"] and "| 66.7% |" in rows["b"]
    from mantra.eval.report import _group, within_slip

    with ResultStore(path) as st:
        recs = [r for r in st.records() if r.method == "a" and r.object != "o3"]
    g = _group(recs, within_slip)[("a", "opt")]
    assert g["o1"] == [True, True, False] and g["o2"] == [False] * 3
