"""Every benchmark runs (quick sizes) and reports finite metrics. No timing assertions."""

import math

import pytest

import mantra.bench

# the metrics each issue requires, per benchmark
REQUIRED = {
    "density": ["gmm_score_1000_s", "sklearn_score_1000_s", "gmm_vs_sklearn_speedup",
                "gmm_call_overhead_s", "kde_score_1000_s", "scipy_kde_score_1000_s",
                "gmm_vs_kde_speedup", "features_307k_s", "open3d_normals_307k_s",
                "normals_307k_s", "normals_vs_open3d_ratio", "scipy_features_307k_s",
                "features_vs_scipy_speedup", "gmm_query_score_1000_s", "kde_query_score_1000_s",
                "gmm_global_vs_kde_speedup", "gmm_model_bytes", "kde_model_bytes"],
    "kinematics": ["fk_batch_per_config_s", "pybullet_fk_per_config_s", "fk_speedup",
                   "ik_1000_s", "ik_success_rate", "pybullet_ik_1000_s"],
    "grasp": ["gmm_total_s", "kde_total_s", "gmm_vs_kde_speedup", "candidates_per_s",
              "gmm_query_density_s", "gmm_sampling_ranking_s", "gmm_optimisation_s",
              "kde_query_density_s", "kde_sampling_ranking_s", "kde_optimisation_s",
              "gmm_contact_closure_s", "default_gmm_total_s", "default_kde_total_s",
              "default_gmm_contact_closure_s", "gmm_vs_kde_query_density_speedup",
              "online_update_hz", "online_vs_30hz", "online_refreshes",
              "online_640x480_update_hz", "online_back_project_ms", "online_every_frame_hz"],
    "forward_models": ["ensemble_batched_train_s", "ensemble_sequential_train_s",
                       "ensemble_train_speedup", "gp_nll", "sklearn_gp_nll", "gp_fit_s",
                       "sklearn_gp_fit_s"],
    "mppi": ["decision_s", "pytorch_mppi_decision_s", "mppi_speedup", "gp_decision_s",
             "analytic_decision_s", "pytorch_mppi_analytic_decision_s", "analytic_mppi_speedup",
             "mppi_speedup_bound",
             "emdn_vs_gp_speedup", "model_calls_per_decision_s"],
    "sim": ["pybullet_grasp_s", "sapien_grasp_s", "sapien_vs_pybullet_grasp",
            "restore_pybullet_s", "restore_sapien_s", "mujoco_grasp_s",
            "mujoco_vs_pybullet_grasp", "restore_mujoco_s", "pybullet_lifted", "sapien_lifted",
            "mujoco_lifted", "mujoco_pybullet_agreement", "sapien_pybullet_agreement",
            "pybullet_mean_lift_m", "sapien_mean_lift_m", "mujoco_mean_lift_m",
            "depth_raycast_640x480_s",
            "depth_tiny_640x480_s", "tiny_vs_raycast", "stitch_4_views_s"],
    "occupancy": ["insert_s", "octomap_insert_s", "insert_speedup", "insert_cpu_speedup",
                  "label_agreement", "label_agreement_known", "ig_max_abs_diff",
                  "map_bytes", "octomap_map_bytes", "score_100_views_s",
                  "py_octree_search_score_100_views_s", "ig_vs_py_octree_search_speedup"],
}


@pytest.mark.slow
@pytest.mark.parametrize("name", mantra.bench.available())
def test_benchmark_runs_quick(name):
    result = mantra.bench.run(name, quick=True)
    assert result["bench"] == name
    metrics = result["metrics"]
    for key in REQUIRED.get(name, []):
        assert key in metrics, f"benchmark {name} does not report {key}"
    for k, v in metrics.items():
        assert isinstance(v, (int, float)) and math.isfinite(v), (k, v)
    assert "python" in result["environment"]
