# The Fig. 5.9 noise + opt protocol with the Robotiq 2F-85 (configs/campaign_fig5_9_robotiq_2f85.yaml:
# the same 60 objects x 10 trials, seeds and settings), the thesis' GMM (K_Q = 5) with two of
# mantra's variants beside it (results/flat_objects/README.md):
#   gmm_plane_contact   the support plane over the whole reach and contact presence
#   gmm_plane_facing    the same, each demonstrated contact also facing the object as in the
#                       demonstration (contact_presence's max_angle: 60 degrees)
# The trial keys and seeds are those of campaign_fig5_9_robotiq_2f85.yaml, so its store's
# gmm and kde trials pair with these trial by trial.
#
#   mantra campaign run configs/campaign_fig5_9_robotiq_2f85_plane_contact.yaml --store runs/fig5_9_robotiq_2f85_plane_contact.sqlite
campaign: fig5_9_robotiq_2f85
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
- name: gmm_plane_facing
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
    - {name: contact_presence, params: {max_angle: 60}}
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
