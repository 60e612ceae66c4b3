"""Success per method and condition of a query-frame campaign store, and the paired
comparison of each density's contact frame against its link frame (issue 22).

    python scripts/query_frame_table.py results/fig5_9_query_frame/query_frame.sqlite
"""

from __future__ import annotations

import sys
from collections import defaultdict

import numpy as np
from scipy import stats

from mantra.eval.store import ResultStore


def main(path: str) -> None:
    with ResultStore(path) as s:
        recs = s.records()
        codes = s.code_summary()
    by = defaultdict(dict)  # (method, condition) -> {(object, trial): success}
    for r in recs:
        by[(r.method, r.condition)][(r.object, r.trial)] = bool(r.success)
    conds = sorted({c for _, c in by})
    methods = sorted({m for m, _ in by})
    print(f"{len(recs)} trials; code: {codes}")
    print("\n| method | " + " | ".join(conds) + " |")
    print("|---|" + "---|" * len(conds))
    for m in methods:
        cells = []
        for c in conds:
            v = list(by[(m, c)].values())
            cells.append(f"{100 * np.mean(v):.1f}% ({sum(v)}/{len(v)})" if v else "-")
        print(f"| {m} | " + " | ".join(cells) + " |")
    print("\nPaired by seed (object, trial): frame contact vs link")
    for d in ("gmm", "kde"):
        for c in conds:
            a, b = by.get((d, c), {}), by.get((f"{d}_link", c), {})
            keys = sorted(set(a) & set(b))
            if not keys:
                continue
            won = sum(a[k] and not b[k] for k in keys)
            lost = sum(b[k] and not a[k] for k in keys)
            # over objects: mean success per object, paired t-test
            objs = sorted({k[0] for k in keys})
            pa = [np.mean([a[k] for k in keys if k[0] == o]) for o in objs]
            pb = [np.mean([b[k] for k in keys if k[0] == o]) for o in objs]
            t, p = stats.ttest_rel(pa, pb) if np.any(np.array(pa) != np.array(pb)) else (0, 1)
            exact = stats.binomtest(won, won + lost).pvalue if won + lost else 1.0
            print(f"- {d}, {c}: {100 * np.mean([a[k] for k in keys]):.1f}% vs "
                  f"{100 * np.mean([b[k] for k in keys]):.1f}% on {len(keys)} paired trials; "
                  f"{won} won, {lost} lost (sign test p = {exact:.2g}); over {len(objs)} "
                  f"objects t = {t:.2f}, p = {p:.2g}")
    print("\nGMM vs KDE, both in the contact frame, paired")
    for c in conds:
        a, b = by.get(("gmm", c), {}), by.get(("kde", c), {})
        keys = sorted(set(a) & set(b))
        if keys:
            won = sum(a[k] and not b[k] for k in keys)
            lost = sum(b[k] and not a[k] for k in keys)
            exact = stats.binomtest(won, won + lost).pvalue if won + lost else 1.0
            print(f"- {c}: gmm {100 * np.mean([a[k] for k in keys]):.1f}% vs kde "
                  f"{100 * np.mean([b[k] for k in keys]):.1f}%; gmm won {won}, lost {lost} "
                  f"(sign test p = {exact:.2g})")


if __name__ == "__main__":
    main(sys.argv[1])
