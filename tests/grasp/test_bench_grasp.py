from mantra.bench import grasp as bench

METRICS = {"gmm_total_s", "kde_total_s", "gmm_vs_kde_speedup", "candidates_per_s",
           "gmm_query_density_s", "gmm_sampling_ranking_s", "gmm_optimisation_s",
           "kde_query_density_s", "kde_sampling_ranking_s", "kde_optimisation_s"}


def test_quick_run_reports_every_metric():
    m = bench.run(quick=True)
    assert METRICS <= set(m)
    assert all(isinstance(v, float) and v > 0 for v in m.values())
    for d in ("gmm", "kde"):
        parts = sum(m[f"{d}_{k}_s"] for k in ("query_density", "sampling_ranking",
                                              "optimisation"))
        assert parts <= m[f"{d}_total_s"] * 1.001
