# The eight imported flat objects of results/flat_objects/ (flat_set.yaml, nobody tuned on)
# with the Robotiq 2F-85 in the thesis' Fig. 5.9 noise + opt protocol, on the code with
# PyBullet's friction anchors (commit 3bf5697): the thesis' methods and both with mantra's
# force-closure shortlist (configs/campaign_fig5_9_robotiq_2f85_force_closure.yaml:
# SynthesisConfig.final_experts). The same seeds as configs/campaign_flat_objects_robotiq_2f85.yaml,
# so every trial pairs with its stores.
#
#   mantra campaign run configs/campaign_flat_objects_robotiq_2f85_force_closure.yaml --store runs/flat_objects_robotiq_2f85_force_closure.sqlite
campaign: flat_objects_robotiq_2f85_force_closure
trial: grasp
methods:
- name: gmm
  params:
    density: gmm
    query_density_params:
      n_components: 5
    close_to_contact: false
- name: kde
  params:
    density: kde
    close_to_contact: false
- name: gmm_force_closure
  params:
    density: gmm
    query_density_params:
      n_components: 5
    close_to_contact: false
    final_experts: &fc
    - name: force_closure
      params: {kappa: 100.0, target: 0.01}
- name: kde_force_closure
  params:
    density: kde
    close_to_contact: false
    final_experts: *fc
conditions:
- name: noise_opt
  params:
    noise: true
    optimise: true
objects:
  manifest: results/flat_objects/flat_set.yaml
trials: 10
seed: 2019
executor:
  name: local
  params:
    workers: 2
settings:
  support_plane: false
  hand: robotiq_2f85
  demonstration: robotiq_2f85_pinch
  backend: pybullet
  n_candidates: 200
  n_iterations: 100
  keep_fraction: 0.05
  selection_steps:
  - 0
  initial_temperature: 1.0
  final_temperature: 0.0
  feature_radius: 0.01
  n_views: 4
