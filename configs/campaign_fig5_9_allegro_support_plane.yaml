# A variant beside configs/campaign_fig5_9_allegro.yaml (the thesis' Fig. 5.9 protocol,
# noise + opt, Allegro hand, KDE), under its own method name: the same with mantra's hard
# support plane (the table as a constraint, rejected samples projected onto it; mantra's
# default since issue 23, off in the thesis protocol). Trials 0-4 of the 60 objects: the
# same seeds as those trials of the thesis-protocol store, so they pair trial by trial.
#
#   mantra campaign run configs/campaign_fig5_9_allegro_support_plane.yaml --store runs/fig5_9_allegro_support_plane.sqlite
campaign: fig5_9_allegro_support_plane
trial: grasp
methods:
- name: kde_support_plane
  params:
    density: kde
    close_to_contact: false
conditions:
- name: noise_opt
  params:
    noise: true
    optimise: true
objects:
  manifest: default
  limit: 60
trials: 5
seed: 2019
executor:
  name: local
  params:
    workers: 2
settings:
  support_plane: true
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
