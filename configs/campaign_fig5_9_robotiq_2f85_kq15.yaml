# mantra's default GMM (K_Q = 15 query components, mantra.grasp.query_density) with the
# Robotiq 2F-85 in the thesis' Fig. 5.9 noise + opt protocol, beside the thesis' GMM (K_Q = 5)
# and the KDE of configs/campaign_fig5_9_robotiq_2f85.yaml: the same objects, trials, seeds
# and settings (a trial's seed depends on the campaign seed, condition, object and trial
# only), so each trial pairs with that campaign's by seed. The thesis' fig5_9 campaign runs
# the same method with the WSG 50 (gmm_kq15).
#
#   mantra campaign run configs/campaign_fig5_9_robotiq_2f85_kq15.yaml --store runs/fig5_9_robotiq_2f85_kq15.sqlite
campaign: fig5_9_robotiq_2f85_kq15
trial: grasp
methods:
- name: gmm_kq15
  params:
    density: gmm
    query_density_params:
      n_components: 15
    close_to_contact: false
conditions:
- name: noise_opt
  params:
    noise: true
    optimise: true
objects:
  manifest: default
  limit: 60
trials: 10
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
