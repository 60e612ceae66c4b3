"""Campaign reports: Markdown and HTML with PNG plots.

- success rate per method and condition with 95% intervals (thesis Fig. 5.9), and beside
  it the success rate with a slip limit (:data:`SLIP_LIMIT`) wherever the trials record
  the object's slip in the hand;
- synthesis runtime per method as a stacked bar (Fig. 5.11): query density, sampling +
  ranking and optimisation, on the optimised conditions only; every stage's wall time
  (sensing, object model, contact closure, execution...) in all conditions is a separate
  table, labelled as such;
- two-tailed paired t-tests between methods within each condition, paired over the
  repeated trials (the thesis' test) and over the objects;
- the code (mantra version, git commit, uncommitted changes) that produced the results;
- per-object success tables and the failed trials with their reasons.
"""

from __future__ import annotations

import html
import itertools
import re
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from mantra.errors import MantraError
from mantra.eval.stats import paired_tests, summarise_rates
from mantra.eval.store import ResultStore, TrialRecord
from mantra.figures import save_figure
from mantra.geometry.se3 import quat_angle

#: the thesis counts a grasp as successful when the object is lifted "without letting it
#: fall or slip"; the success criterion (lifted, held) ignores slip, so the report shows
#: success with this limit (m) on the object's translation in the hand beside it: 1 cm,
#: our reading of "slip" (issue 25)
SLIP_LIMIT = 0.01

#: the synthesis stages of Fig. 5.11, in stacking order, and their labels
FIG_5_11_STAGES = (("time_query_density_s", "query density"),
                   ("time_sampling_ranking_s", "sampling + ranking"),
                   ("time_optimisation_s", "optimisation"))


def _group(records: list[TrialRecord], outcome: Any = None
           ) -> dict[tuple[str, str], dict[str, list[bool]]]:
    """Per (method, condition), per object, the outcome of each trial: ``outcome(record)``
    (default: its success); a method/condition cell with a trial whose outcome is
    ``None`` (unknown) is left out."""
    g: dict[tuple[str, str], dict[str, list[bool]]] = defaultdict(lambda: defaultdict(list))
    missing: set[tuple[str, str]] = set()
    for r in records:
        v = r.success if outcome is None else outcome(r)
        if v is None:
            missing.add((r.method, r.condition))
        else:
            g[(r.method, r.condition)][r.object].append(bool(v))
    return {k: dict(v) for k, v in g.items() if k not in missing}


def within_slip(record: TrialRecord, limit: float = SLIP_LIMIT) -> bool | None:
    """Success with the object moved at most ``limit`` (m) in the hand: a failed trial
    (nothing lifted, nothing executed, or not run) fails; a success without a recorded
    ``slip`` is unknown (``None``)."""
    if not record.success:
        return False
    slip = record.metrics.get("slip")
    return float(slip) <= limit if isinstance(slip, (int, float)) else None


def _outcomes(records: list[TrialRecord]) -> dict[tuple[str, str], dict[tuple[str, int], bool]]:
    g: dict[tuple[str, str], dict[tuple[str, int], bool]] = defaultdict(dict)
    for r in records:
        g[(r.method, r.condition)][(r.object, r.trial)] = r.success
    return g


def _optimised_conditions(spec: dict[str, Any], conditions: list[str]) -> list[str]:
    """Conditions whose params say ``optimise: true`` (the default of a grasp trial)."""
    params = {c["name"]: c.get("params", {}) for c in spec.get("conditions", [])}
    return [c for c in conditions if bool(params.get(c, {}).get("optimise", True))]


def _code_lines(code: list[tuple[Any, ...]]) -> list[str]:
    out = []
    for cid, version, commit, dirty, n in code:
        if cid is None:
            out.append(f"- {n} trials: unknown code (written before provenance was recorded)")
        elif commit is None:
            out.append(f"- {n} trials: mantra {version}, not from a git checkout")
        else:
            state = (f", with uncommitted changes (diff {cid.rpartition('.')[2]})" if dirty
                     else ", clean tree")
            out.append(f"- {n} trials: mantra {version}, commit {commit}{state}")
    return out


def _ordered(values: list[str], preferred: list[str]) -> list[str]:
    return [v for v in preferred if v in values] + sorted(v for v in values if v not in preferred)


def thesis_figure_names(spec: dict[str, Any]) -> bool:
    """Whether a campaign's report may name its plots after the thesis' Fig. 5.9 / 5.11:
    only for what they measured, the offline grasp protocol of section 5.6 with the
    thesis' simulated hand, the parallel gripper (the grasp trial's default ``wsg50``).
    Other trials, and the grasp protocol with another hand (the DLR/HIT II and SoftHand
    campaigns of issue 23), get the same tables under plain names."""
    settings = spec.get("settings") or {}
    return (spec.get("trial", "grasp") == "grasp"
            and settings.get("hand", "wsg50") == "wsg50")


def build_report(store_path: str | Path, out_dir: str | Path, *,
                 trial_pages: bool = False) -> dict[str, Path]:
    """Write ``report.md``, ``report.html`` and PNG figures into ``out_dir``.

    With ``trial_pages``, also export one 3-D page per object (its first trial, see
    :mod:`mantra.eval.trial_scene`) into ``out_dir/trials/``, sharing one copy of the
    viewer client, and link each per-object row to it. Each page senses the object again
    in the trial's engine (1-2 s per object).

    Returns the paths written, by name.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    store_path = Path(store_path)
    if not store_path.is_file():
        raise MantraError(f"result store {store_path} does not exist; run a campaign first")
    with ResultStore(store_path) as store:
        records = store.records()
        spec = store.get_meta("spec") or {}
        name = store.get_meta("campaign") or store_path.stem
        size = store.size_bytes()
        code = store.code_summary()
    if not records:
        raise MantraError(f"result store {store_path} has no results yet")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    methods = _ordered(sorted({r.method for r in records}),
                       [m["name"] for m in spec.get("methods", [])])
    conditions = _ordered(sorted({r.condition for r in records}),
                          [c["name"] for c in spec.get("conditions", [])])
    groups = _group(records)
    summaries = {k: summarise_rates(v) for k, v in groups.items()}
    thesis_grasp = thesis_figure_names(spec)
    fig_success = " (Fig. 5.9)" if thesis_grasp else ""
    fig_runtime = " (Fig. 5.11)" if thesis_grasp else ""

    # -- Fig. 5.9: success rate per method and condition ------------------------
    fig, ax = plt.subplots(figsize=(max(5, 1.6 * len(conditions) * len(methods)), 4))
    width = 0.8 / max(1, len(methods))
    x = np.arange(len(conditions))
    for i, m in enumerate(methods):
        means, lo, hi = [], [], []
        for c in conditions:
            s = summaries.get((m, c))
            means.append(s.mean if s else np.nan)
            lo.append(s.mean - s.ci[0] if s else 0)
            hi.append(s.ci[1] - s.mean if s else 0)
        ax.bar(x + (i - (len(methods) - 1) / 2) * width, np.array(means) * 100, width,
               yerr=np.array([lo, hi]) * 100, capsize=3, label=m)
    ax.set_xticks(x, conditions, rotation=15)
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 105)
    # two lines: a long campaign name must not push the title off a narrow figure
    ax.set_title(f"{name}\ngrasp success (95% CI over objects)", fontsize=10)
    # beside the axes: inside, it covers the tops of bars near 100%
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
    fig.tight_layout()
    f_success = save_figure(fig, out / "success_rate.png", 120)

    # -- Fig. 5.11: synthesis runtime on the optimised trials ------------------------
    stages = sorted({k for r in records for k in r.metrics
                     if k.startswith("time_") and k.endswith("_s")})
    opt_conds = _optimised_conditions(spec, conditions)
    fig_recs = [r for r in records if r.condition in opt_conds and r.status == "ok"
                and all(st in r.metrics for st, _ in FIG_5_11_STAGES)]
    synth: dict[str, dict[str, float]] = {}
    for m in methods:
        rs = [r for r in fig_recs if r.method == m]
        if rs:
            synth[m] = {st: float(np.mean([r.metrics[st] for r in rs]))
                        for st, _ in FIG_5_11_STAGES}
            synth[m]["n"] = float(len(rs))
    f_runtime = None
    if synth:
        ms = [m for m in methods if m in synth]
        fig, ax = plt.subplots(figsize=(max(5, 1.4 * len(ms)), 4))
        bottom = np.zeros(len(ms))
        for st, label in FIG_5_11_STAGES:
            vals = np.array([synth[m][st] for m in ms])
            ax.bar(ms, vals, bottom=bottom, label=label)
            bottom += vals
        ax.set_ylabel("mean synthesis time per trial (s)")
        ax.set_title(f"synthesis runtime{fig_runtime}\noptimised trials", fontsize=10)
        ax.legend(fontsize=8)
        fig.tight_layout()
        f_runtime = save_figure(fig, out / "runtime_breakdown.png", 120)

    # -- tables ----------------------------------------------------------------
    md = [f"# Campaign report: {name}", ""]
    md += ["Code that produced these results:", *_code_lines(code), ""]
    n_failed = sum(r.status == "failed" for r in records)
    md += [f"{len(records)} trials ({n_failed} failed to run), store {store_path.name} "
           f"({size} bytes, {size / len(records):.0f} bytes per trial).", ""]
    md += [f"## Success rate{fig_success}", "", f"![success rate]({f_success.name})", ""]
    slip = {k: summarise_rates(v) for k, v in _group(records, within_slip).items()}
    lim = f"{100 * SLIP_LIMIT:g} cm"
    md += ["| method | condition | success rate | 95% CI (objects) | objects | trials | "
           f"success, slip <= {lim} | 95% CI (objects) |", "|---|---|---|---|---|---|---|---|"]
    for m, c in itertools.product(methods, conditions):
        s = summaries.get((m, c))
        if s:
            sl = slip.get((m, c))
            slip_cells = (f"{100 * sl.mean:.1f}% | [{100 * sl.ci[0]:.1f}, "
                          f"{100 * sl.ci[1]:.1f}]" if sl else "n/a | n/a")
            md.append(f"| {m} | {c} | {100 * s.mean:.1f}% | [{100 * s.ci[0]:.1f}, "
                      f"{100 * s.ci[1]:.1f}] | {s.n_objects} | {s.n_trials} | {slip_cells} |")
    md += ["", f"*success, slip <= {lim}*: lifted and held (the success criterion) with the "
           f"object moved at most {lim} in the hand from closing to the end of the hold (the "
           "thesis' \"without letting it fall or slip\"; trials that record no slip: n/a).", ""]
    md += ["", "## Paired t-tests (two-tailed)", "",
           "*over trials*: the success rate of each repeated trial over all objects, "
           "paired by trial (the thesis' test, section 5.6.1); *over objects*: each "
           "object's success rate over its trials, paired by object.", ""]
    md += ["| condition | A | B | mean A-B | pairing | t | p | pairs |",
           "|---|---|---|---|---|---|---|---|"]
    outcomes = _outcomes(records)
    for c in conditions:
        for a, b in itertools.combinations(methods, 2):
            if (a, c) in outcomes and (b, c) in outcomes:
                tt = paired_tests(outcomes[(a, c)], outcomes[(b, c)])
                for unit in ("trials", "objects"):
                    t = tt[unit]
                    md.append(f"| {c} | {a} | {b} | {100 * t.mean_difference:+.1f}% | "
                              f"over {unit} | {t.statistic:.3f} | {t.p_value:.4f} | "
                              f"{t.n_pairs} |")
    if f_runtime is not None:
        md += ["", f"## Grasp synthesis runtime{fig_runtime}", "",
               "Synthesis only (query density, sampling + ranking of the candidates, "
               "optimisation of the top ones), mean per trial over the optimised "
               f"conditions ({', '.join(opt_conds)}); sensing, object model, contact "
               "closure and execution are not part of it (see the next table).", "",
               f"![synthesis runtime]({f_runtime.name})", ""]
        md += ["| method | " + " | ".join(lb for _, lb in FIG_5_11_STAGES)
               + " | synthesis total | trials |", "|---|" + "---|" * (len(FIG_5_11_STAGES) + 2)]
        for m in methods:
            if m in synth:
                tot = sum(synth[m][st] for st, _ in FIG_5_11_STAGES)
                md.append(f"| {m} | " + " | ".join(f"{synth[m][st]:.3f} s"
                                                   for st, _ in FIG_5_11_STAGES)
                          + f" | {tot:.3f} s | {int(synth[m]['n'])} |")
    if stages:
        md += ["", "## Per-stage wall time, all conditions"
               + (" (not Fig. 5.11)" if thesis_grasp else ""), "",
               "Mean wall time per trial of every recorded stage, per method and "
               "condition, trials that ran.", ""]
        md += ["| method | condition | " + " | ".join(s[5:-2] for s in stages) + " |",
               "|---|---|" + "---|" * len(stages)]
        for m, c in itertools.product(methods, conditions):
            rs = [r for r in records if r.method == m and r.condition == c
                  and r.status == "ok"]
            if not rs:
                continue
            cells = []
            for st in stages:
                v = [r.metrics[st] for r in rs if st in r.metrics]
                cells.append(f"{np.mean(v):.3f} s" if v else "-")
            md.append(f"| {m} | {c} | " + " | ".join(cells) + " |")
    extra = _trial_metrics(spec.get("trial"), records)
    if extra:
        md += ["", "## Trial metrics (mean per trial)", ""]
        md += ["| method | condition | trials | " + " | ".join(extra) + " |",
               "|---|---|---|" + "---|" * len(extra)]
        for m, c in itertools.product(methods, conditions):
            rs = [r for r in records if r.method == m and r.condition == c]
            if not rs:
                continue
            cells = []
            for metric in extra:
                v = [float(r.metrics[metric]) for r in rs
                     if isinstance(r.metrics.get(metric), (int, float))
                     and np.isfinite(float(r.metrics[metric]))]
                cells.append(f"{np.mean(v):.3g}" if v else "-")
            md.append(f"| {m} | {c} | {len(rs)} | " + " | ".join(cells) + " |")
    md += _loss_table(records, methods, conditions)
    md += ["", "## Per object", ""]
    cols = list(itertools.product(methods, conditions))
    md += ["| object | " + " | ".join(f"{m}/{c}" for m, c in cols) + " |",
           "|---|" + "---|" * len(cols)]
    pages = _trial_pages(store_path, records, out) if trial_pages else {}
    for o in sorted({r.object for r in records}):
        cells = []
        for k in cols:
            v = groups.get(k, {}).get(o, [])
            cells.append(f"{sum(v)}/{len(v)}" if v else "-")
        name_cell = f"[{o}]({pages[o].relative_to(out).as_posix()})" if o in pages else o
        md.append(f"| {name_cell} | " + " | ".join(cells) + " |")
    fails = [r for r in records if r.status == "failed"]
    if fails:
        md += ["", "## Trials that failed to run", "", "| trial | reason |", "|---|---|"]
        for r in fails[:200]:
            reason = (r.error or "").splitlines()[0].replace("|", "/")
            md.append(f"| {r.key} | {reason} |")
    peak = [r.metrics.get("worker_peak_rss_bytes") for r in records
            if r.metrics.get("worker_peak_rss_bytes")]
    if peak:
        md += ["", f"Peak worker resident memory: {max(peak) / 2**20:.0f} MiB."]
    f_md = out / "report.md"
    f_md.write_text("\n".join(md) + "\n")
    f_html = out / "report.html"
    f_html.write_text(_markdown_to_html("\n".join(md), name))
    paths = {"markdown": f_md, "html": f_html, "success_rate": f_success}
    if pages:
        paths["trial_pages"] = out / "trials"
    if f_runtime is not None:
        paths["runtime_breakdown"] = f_runtime
    return paths


#: the loss phases of a failed grasp (mantra.grasp.execution.loss_phase), in order
LOSS_PHASES = ("never_touched", "never_rose", "dropped_in_lift", "dropped_in_hold")


def _loss_table(records: list[Any], methods: list[str], conditions: list[str]) -> list[str]:
    """Markdown lines: when the failed grasps lost the object, per method and condition
    (trials that ran and failed; "nothing executed" when no grasp was executed,
    "not recorded" for stores from before the phase was recorded). Empty when no trial
    records a phase."""
    if not any("loss_phase" in r.metrics for r in records):
        return []
    md = ["", "## When the object was lost (failed trials)", "",
          "never touched: no contact after closing and the object never rose 2 cm; never "
          "rose: contact, but never 2 cm up; dropped in the lift: below half the lift "
          "height when the lift ended; dropped in the hold: lifted, lost during the hold.",
          "", "| method | condition | failed | " + " | ".join(
              p.replace("_", " ") for p in LOSS_PHASES) + " | nothing executed | "
          "not recorded |", "|---|---|---|" + "---|" * (len(LOSS_PHASES) + 2)]
    for m, c in itertools.product(methods, conditions):
        rs = [r for r in records if r.method == m and r.condition == c
              and r.status == "ok" and not r.success]
        if not any(r.method == m and r.condition == c for r in records):
            continue
        counts = {p: 0 for p in LOSS_PHASES}
        none = missing = 0
        for r in rs:
            phase = r.metrics.get("loss_phase")
            if phase in counts:
                counts[phase] += 1
            elif "lift_height_achieved" not in r.metrics:
                none += 1
            else:
                missing += 1
        md.append(f"| {m} | {c} | {len(rs)} | " + " | ".join(str(counts[p])
                                                              for p in LOSS_PHASES)
                  + f" | {none} | {missing} |")
    return md


def _trial_metrics(trial: str | None, records: list[TrialRecord]) -> list[str]:
    """Metrics a trial module lists in ``REPORT_METRICS`` (e.g. Table 6.1's columns of
    :mod:`mantra.eval.active_grasp_trial`) that the records carry."""
    if not trial:
        return []
    import importlib

    from mantra.eval.campaign import TRIALS

    mod = TRIALS.get(trial, trial).partition(":")[0]
    try:
        names = list(getattr(importlib.import_module(mod), "REPORT_METRICS", ()))
    except ImportError:
        return []
    return [k for k in names if any(k in r.metrics for r in records)]


def _trial_pages(store_path: Path, records: list[TrialRecord], out: Path) -> dict[str, Path]:
    """One exported 3-D page per object: its first trial (``trials/<object>.html``)."""
    from mantra.eval.trial_scene import write_store_trial_page

    first: dict[str, TrialRecord] = {}
    for r in records:  # ordered by method, condition, object, trial
        first.setdefault(r.object, r)
    folder = out / "trials"
    folder.mkdir(parents=True, exist_ok=True)
    client = folder / "viser-client.js"
    client.unlink(missing_ok=True)  # the installed viser's client, written afresh
    return {o: write_store_trial_page(store_path, folder / f"{o}.html", r.key,
                                      shared_client=client)
            for o, r in sorted(first.items())}


_LINK = re.compile(r"^\[(?P<text>[^\]]*)\]\((?P<href>[^)]*)\)$")


def _cell(text: str) -> str:
    m = _LINK.match(text)
    if m:
        return (f'<a href="{html.escape(m.group("href"))}">'
                f"{html.escape(m.group('text'))}</a>")
    return html.escape(text)


def _markdown_to_html(md: str, title: str) -> str:
    """The small Markdown subset the report uses: headings, images, tables, paragraphs."""
    body: list[str] = []
    table: list[list[str]] = []

    def flush() -> None:
        if table:
            head, rows = table[0], table[2:]
            # a wide table scrolls in its own box instead of widening the page
            body.append('<div class="table"><table><tr>'
                        # headers such as "gmm/noise_opt" may break after the slash
                        + "".join(f"<th>{html.escape(c).replace('/', '/<wbr>')}</th>"
                                  for c in head) + "</tr>"
                        + "".join("<tr>" + "".join(f"<td>{_cell(c)}</td>" for c in r)
                                  + "</tr>" for r in rows) + "</table></div>")
            table.clear()

    for line in md.splitlines():
        if line.startswith("|"):
            table.append([c.strip() for c in line.strip("|").split("|")])
            continue
        flush()
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            body.append(f"<h{level}>{html.escape(line[level:].strip())}</h{level}>")
        elif line.startswith("!["):
            alt, src = line[2:].split("](")
            body.append(f'<img alt="{html.escape(alt)}" src="{html.escape(src[:-1])}">')
        elif line.strip():
            body.append(f"<p>{html.escape(line)}</p>")
    flush()
    style = ("body{font-family:sans-serif;max-width:1000px;margin:auto;padding:0 1em}"
             "img{max-width:100%;height:auto}"
             ".table{max-width:100%;overflow-x:auto}"
             "table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px}"
             "td{white-space:nowrap}")
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
            f"</title><style>{style}</style></head><body>{''.join(body)}</body></html>\n")


def compare_stores(a: str | Path, b: str | Path, pos_tol: float = 1e-3,
                   rot_tol: float = 1e-2) -> dict[str, Any]:
    """Trial-by-trial agreement of two result stores on the trials they share.

    Used to compare physics engines: the same campaign (same seeds, hence the same
    sensed clouds and synthesised grasps) executed by two backends. ``same_grasp`` counts
    the shared trials whose executed wrist poses agree within ``pos_tol`` (m) and
    ``rot_tol`` (rad); engines read object poses back at different precisions, so the
    sensed clouds, and the grasps, can differ in the last digits.
    """
    recs = []
    for p in (a, b):
        if not Path(p).is_file():
            raise MantraError(f"result store {p} does not exist")
        with ResultStore(p) as s:
            recs.append({r.key: r for r in s.records() if r.status == "ok"})
    common = sorted(set(recs[0]) & set(recs[1]))
    if not common:
        raise MantraError(f"stores {a} and {b} share no successfully run trials")
    both = only_a = only_b = neither = same_grasp = agree_same = 0
    for k in common:
        ra, rb = recs[0][k], recs[1][k]
        both += ra.success and rb.success
        only_a += ra.success and not rb.success
        only_b += rb.success and not ra.success
        neither += not ra.success and not rb.success
        wa, wb = ra.metrics.get("wrist_pose"), rb.metrics.get("wrist_pose")
        if wa is not None and wb is not None:
            pa, pb = np.asarray(wa, float), np.asarray(wb, float)
            same = bool(np.linalg.norm(pa[:3] - pb[:3]) <= pos_tol
                        and quat_angle(pa[3:], pb[3:]) <= rot_tol)
            same_grasp += same
            agree_same += same and ra.success == rb.success
    n = len(common)
    return {"trials": n, "agreement": (both + neither) / n, "both_success": both,
            "only_a_success": only_a, "only_b_success": only_b, "both_failed": neither,
            "success_rate_a": (both + only_a) / n, "success_rate_b": (both + only_b) / n,
            "same_grasp": same_grasp,
            "agreement_same_grasp": agree_same / same_grasp if same_grasp else float("nan")}
