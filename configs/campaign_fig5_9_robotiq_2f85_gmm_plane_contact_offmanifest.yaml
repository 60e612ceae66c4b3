# The Robotiq 2F-85's GMM with mantra's table-aware experts (gmm_plane_contact of
# configs/campaign_fig5_9_robotiq_2f85_plane_contact.yaml: the support plane over the whole
# reach and contact presence) on the code with the settled grip held, the open mug and
# friction anchors, on the 40
# objects nobody tuned on: pybullet_data random_urdfs 100-139 (configs/objects_random_100_139.yaml),
# 3 trials each, the objects, trials, seeds and settings of
# configs/campaign_fig5_9_robotiq_2f85_force_closure_offmanifest.yaml, so each trial pairs
# with that store's gmm and kde by seed.
#
#   mantra campaign run configs/campaign_fig5_9_robotiq_2f85_gmm_plane_contact_offmanifest.yaml --store runs/robotiq_gmm_pc_off.sqlite
campaign: fig5_9_robotiq_2f85_gmm_plane_contact_offmanifest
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
