# The Robotiq 2F-85's thesis GMM and KDE and both with mantra's force-closure shortlist
# (configs/campaign_fig5_9_robotiq_2f85_force_closure.yaml) in the thesis' Fig. 5.9 noise +
# opt protocol on 40 objects nobody tuned on: pybullet_data random_urdfs 100-139
# (configs/objects_random_100_139.yaml, disjoint from the built-in manifest), 3 trials each,
# the settings of configs/campaign_fig5_9_robotiq_2f85.yaml.
#
#   mantra campaign run configs/campaign_fig5_9_robotiq_2f85_force_closure_offmanifest.yaml --store runs/robotiq_fc_offmanifest.sqlite
campaign: fig5_9_robotiq_2f85_force_closure_offmanifest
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
  manifest: configs/objects_random_100_139.yaml
  limit: 40
trials: 3
seed: 2019
executor:
  name: local
  params:
    workers: 1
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
