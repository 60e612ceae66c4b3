# The Robotiq 2F-85's GMM with mantra's table-aware experts (gmm_plane_contact of
# configs/campaign_fig5_9_robotiq_2f85_plane_contact.yaml: the support plane over the whole
# reach and contact presence) again, alone, on the code with the settled grip held, the
# open mug and friction anchors, where the thesis' GMM is at 88.3%
# (results/fig5_9_published_hands/fig5_9_robotiq_2f85_1d3b5ea.sqlite). The same objects,
# trials, seeds and settings as configs/campaign_fig5_9_robotiq_2f85.yaml, so each trial
# pairs with that store's gmm and kde by seed.
#
#   mantra campaign run configs/campaign_fig5_9_robotiq_2f85_gmm_plane_contact.yaml --store runs/robotiq_gmm_plane_contact.sqlite
campaign: fig5_9_robotiq_2f85_gmm_plane_contact
trial: grasp
methods:
- name: gmm_plane_contact
  params:
    density: gmm
    query_density_params: {n_components: 5}
    close_to_contact: false
    support_plane: true
    experts:
    - contact_query
    - hand_configuration
    - collision
    - {name: support_plane, params: {reach_end: true}}
    - contact_presence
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
