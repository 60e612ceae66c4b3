import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from scipy import stats

from mantra.errors import ConfigError, MantraError
from mantra.eval import ResultStore, load_campaign, run_campaign
from mantra.eval.campaign import enumerate_tasks
from mantra.eval.report import build_report
from mantra.eval.stats import paired_ttest, wilson_interval

HERE = Path(__file__).parent


def spec_dict(**over):
    d = {
        "campaign": "coins",
        "trial": "campaign_trials:coin_trial",
        "methods": [{"name": "a", "params": {"p": 0.8}}, {"name": "b", "params": {"p": 0.3}}],
        "conditions": [{"name": "clean"}, {"name": "crashy", "params": {"crash_object": "o2"}}],
        "objects": ["o1", "o2", "o3"],
        "trials": 2,
        "seed": 7,
        "executor": {"name": "local", "params": {"workers": 2}},
    }
    d.update(over)
    return d


@pytest.fixture(autouse=True)
def _importable_trials(monkeypatch):
    monkeypatch.syspath_prepend(str(HERE))
    monkeypatch.setenv("PYTHONPATH", str(HERE) + os.pathsep + os.environ.get("PYTHONPATH", ""))


def _rows(path):
    with ResultStore(path) as s:
        return {r.key: r for r in s.records()}


def test_runs_every_trial_once_and_records_failures(tmp_path):
    spec = load_campaign(spec_dict())
    s = run_campaign(spec, tmp_path / "r.sqlite", progress=False)
    assert s.total == s.ran == 2 * 2 * 3 * 2
    rows = _rows(tmp_path / "r.sqlite")
    assert len(rows) == 24
    failed = [r for r in rows.values() if r.status == "failed"]
    assert len(failed) == 4 and all(r.object == "o2" and r.condition == "crashy" for r in failed)
    assert all("simulation exploded" in r.error for r in failed)
    assert all(r.metrics["worker_peak_rss_bytes"] > 0 for r in rows.values())


def test_paired_seeds_shared_across_methods():
    tasks = enumerate_tasks(load_campaign(spec_dict()))
    by = {}
    for t in tasks:
        by.setdefault((t.key.condition, t.key.object, t.key.trial), set()).add(t.seed)
    assert all(len(v) == 1 for v in by.values())
    assert len({next(iter(v)) for v in by.values()}) == len(by)


def test_a_campaign_cut_short_holds_whole_trials_of_every_object(tmp_path):
    """Trial-major order: --max-trials (or a stop) keeps whole trials of the whole set,
    not every trial of the first objects."""
    d = spec_dict(executor={"name": "local", "params": {"workers": 1}})
    spec = load_campaign(d)
    tasks = enumerate_tasks(spec)
    trials = [t.key.trial for t in tasks]
    assert trials == sorted(trials)
    run_campaign(spec, tmp_path / "r.sqlite", progress=False, max_trials=len(tasks) // 2)
    rows = _rows(tmp_path / "r.sqlite").values()
    assert {r.trial for r in rows} == {0}
    assert {(r.method, r.condition, r.object) for r in rows} == {
        (m, c, o) for m in ("a", "b") for c in ("clean", "crashy") for o in ("o1", "o2", "o3")}


def test_resume_completes_without_repeats(tmp_path):
    spec = load_campaign(spec_dict())
    p = tmp_path / "r.sqlite"
    s1 = run_campaign(spec, p, progress=False, max_trials=5)
    assert s1.ran == 5 and s1.done_before == 0  # --max-trials does not count as done
    with pytest.raises(MantraError, match="resume"):
        run_campaign(spec, p, progress=False)
    s2 = run_campaign(spec, p, resume=True, progress=False)
    assert s2.done_before == 5 and s2.ran == 19
    assert len(_rows(p)) == 24
    other = load_campaign(spec_dict(trials=3))
    with pytest.raises(MantraError, match="different campaign"):
        run_campaign(other, p, resume=True, progress=False)


def test_same_results_inline_and_pool(tmp_path):
    a = load_campaign(spec_dict(executor={"name": "local", "params": {"workers": 0}}))
    b = load_campaign(spec_dict())
    run_campaign(a, tmp_path / "a.sqlite", progress=False)
    run_campaign(b, tmp_path / "b.sqlite", progress=False)
    ra, rb = _rows(tmp_path / "a.sqlite"), _rows(tmp_path / "b.sqlite")
    assert {k: (r.success, r.metrics.get("u")) for k, r in ra.items()} == \
           {k: (r.success, r.metrics.get("u")) for k, r in rb.items()}


@pytest.mark.slow
def test_ray_gives_identical_results(tmp_path):
    pytest.importorskip("ray", reason="the ray extra is not installed")
    a = load_campaign(spec_dict(executor={"name": "local", "params": {"workers": 0}}))
    b = load_campaign(spec_dict(executor={"name": "ray", "params": {"num_cpus": 2}}))
    run_campaign(a, tmp_path / "a.sqlite", progress=False)
    run_campaign(b, tmp_path / "b.sqlite", progress=False)
    ra, rb = _rows(tmp_path / "a.sqlite"), _rows(tmp_path / "b.sqlite")
    assert {k: r.success for k, r in ra.items()} == {k: r.success for k, r in rb.items()}


def test_kill_9_then_resume_gives_exactly_one_result_per_trial(tmp_path):
    spec_path = tmp_path / "coins.yaml"
    d = spec_dict(settings={"sleep": 0.15})
    spec_path.write_text(yaml.safe_dump(d))
    store = tmp_path / "coins.sqlite"
    cmd = [sys.executable, "-c", "import sys; from mantra.cli.main import main; main()",
           "campaign", "run", str(spec_path), "--store", str(store), "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True)
    deadline = time.time() + 120
    n = 0
    while time.time() < deadline:
        time.sleep(0.2)
        if store.exists():
            try:
                with ResultStore(store) as s:
                    n = s.count()
            except MantraError:
                continue
            if n >= 4:
                break
    os.killpg(proc.pid, signal.SIGKILL)  # the coordinator and its workers, mid-campaign
    proc.wait()
    assert 4 <= n < 24
    r = subprocess.run(cmd[:4] + ["resume"] + cmd[5:], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    rows = _rows(store)
    assert len(rows) == 24
    assert sorted(rows) == sorted(t.key.id for t in enumerate_tasks(load_campaign(d)))


def test_report(tmp_path):
    spec = load_campaign(spec_dict(objects=["o1", "o2", "o3", "o4", "o5"], trials=4))
    run_campaign(spec, tmp_path / "r.sqlite", progress=False)
    paths = build_report(tmp_path / "r.sqlite", tmp_path / "rep")
    md = paths["markdown"].read_text()
    assert "| a | clean |" in md and "Paired t-tests" in md and "simulation exploded" in md
    assert paths["success_rate"].stat().st_size > 1000
    assert paths["runtime_breakdown"].is_file()
    assert "<table>" in paths["html"].read_text()


def test_bad_specs():
    with pytest.raises(ConfigError, match="unique"):
        load_campaign(spec_dict(methods=[{"name": "a"}, {"name": "a"}]))
    with pytest.raises(ConfigError, match="executor"):
        load_campaign(spec_dict(executor={"name": "pybullet_nope"}))
    with pytest.raises(ConfigError, match="trial"):
        load_campaign(spec_dict(trial="nonsense"))
    with pytest.raises(ConfigError, match="trials"):
        load_campaign(spec_dict(trials=0))


def test_stats_against_references():
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.4902, abs=1e-3) and hi == pytest.approx(0.9433, abs=1e-3)
    rng = np.random.default_rng(0)
    a = {f"o{i}": float(x) for i, x in enumerate(rng.uniform(size=12))}
    b = {k: v * 0.8 + 0.05 * rng.normal() for k, v in a.items()}
    t = paired_ttest(a, b)
    ref = stats.ttest_rel(list(a.values()), list(b.values()))
    assert t.p_value == pytest.approx(ref.pvalue) and t.n_pairs == 12
    same = paired_ttest({"x": 1.0, "y": 0.5}, {"x": 1.0, "y": 0.5})
    assert same.p_value == 1.0


def test_store_grows_linearly(tmp_path):
    from mantra.eval.campaign import TrialKey

    sizes = []
    for n in (500, 1000, 2000):
        with ResultStore(tmp_path / f"s{n}.sqlite") as s:
            for i in range(n):
                s.add(TrialKey("gmm", "noise_opt", f"obj_{i % 60:03d}", i // 60), i, "ok",
                      i % 3 == 0, {"time_sensing_s": 0.5, "n_points": 17000 + i,
                                   "wrist_pose": [0.1] * 7})
            sizes.append(s.size_bytes())
    r1, r2 = sizes[1] / sizes[0], sizes[2] / sizes[1]
    assert 1.7 < r1 < 2.3 and 1.7 < r2 < 2.3, sizes
    assert sizes[2] / 2000 < 1024  # well under a kilobyte per trial


def test_compare_stores(tmp_path):
    from mantra.eval.report import compare_stores

    a = load_campaign(spec_dict(executor={"name": "local", "params": {"workers": 0}}))
    b = load_campaign(spec_dict(methods=[{"name": "a", "params": {"p": 0.8}},
                                         {"name": "b", "params": {"p": 0.6}}],
                                executor={"name": "local", "params": {"workers": 0}}))
    run_campaign(a, tmp_path / "a.sqlite", progress=False)
    run_campaign(b, tmp_path / "b.sqlite", progress=False)
    c = compare_stores(tmp_path / "a.sqlite", tmp_path / "b.sqlite")
    assert c["trials"] == 20  # the crashed trials are left out
    ra, rb = _rows(tmp_path / "a.sqlite"), _rows(tmp_path / "b.sqlite")
    agree = sum(ra[k].success == rb[k].success for k in ra if ra[k].status == "ok")
    assert c["agreement"] == pytest.approx(agree / 20)
    assert c["only_a_success"] == 0  # p grew from 0.3 to 0.6 with the same draws
    with pytest.raises(MantraError, match="does not exist"):
        compare_stores(tmp_path / "a.sqlite", tmp_path / "zzz.sqlite")
