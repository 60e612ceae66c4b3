# A variant beside configs/campaign_fig5_9_allegro.yaml (the thesis' Fig. 5.9 protocol,
# noise + opt, Allegro hand, KDE), under its own method name: the same with mantra's plane +
# contact experts of configs/campaign_fig5_9_plane_contact.yaml (the support plane over the
# whole reach; every demonstrated fingertip within 10 mm of the sensed object at its
# demonstrated contact centre). Same seeds: it pairs with the thesis-protocol store trial by
# trial.
#
#   mantra campaign run configs/campaign_fig5_9_allegro_plane_contact.yaml --store runs/fig5_9_allegro_plane_contact.sqlite
campaign: fig5_9_allegro_plane_contact
trial: grasp
methods:
  - name: kde_plane_contact
    params:
      density: kde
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
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
trials: 10
seed: 2019
executor: {name: local, params: {workers: 2}}
settings:
  hand: allegro
  demonstration: allegro_tripod
  backend: pybullet
  n_candidates: 200
  n_iterations: 100
  keep_fraction: 0.05
  selection_steps: [0]
  initial_temperature: 1.0
  final_temperature: 0.0
  feature_radius: 0.01
  n_views: 4
