# The Allegro's Fig. 5.9 noise + opt run (configs/campaign_fig5_9_allegro.yaml: the same
# methods, condition and settings) on 40 objects nobody tuned on: pybullet_data random_urdfs
# 100-139 (configs/objects_random_100_139.yaml), disjoint from the built-in manifest on
# which the Allegro's pre-shape and joint torque were examined. 3 trials per object, as
# configs/campaign_fig5_9_offmanifest.yaml (the WSG 50's), whose trials these pair with by
# seed (the same campaign seed, method names and trial keys).
#
#   mantra campaign run configs/campaign_fig5_9_allegro_offmanifest.yaml --workers 2 --store runs/allegro_offmanifest.sqlite
#   mantra campaign report runs/allegro_offmanifest.sqlite
campaign: fig5_9_allegro_offmanifest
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
  hand: allegro
  demonstration: allegro_tripod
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
