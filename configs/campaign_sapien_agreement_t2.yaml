# Issue 22: configs/campaign_sapien_agreement.yaml on trials 0-1 only (120 executions in
# SAPIEN), compared trial by trial with the gmm rows of
# results/fig5_9_query_frame/query_frame.sqlite (the same seeds, in PyBullet):
#   mantra campaign run configs/campaign_sapien_agreement_t2.yaml --store runs/sapien_t2.sqlite
#   mantra campaign compare runs/sapien_t2.sqlite results/fig5_9_query_frame/query_frame.sqlite
campaign: thesis_fig5_9
trial: grasp
methods:
  - name: gmm
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
trials: 2
seed: 2019
executor: {name: local, params: {workers: 2}}
settings:
  hand: wsg50
  demonstration: wsg50_box
  backend: sapien
  n_candidates: 200
  n_iterations: 100
  keep_fraction: 0.05
  selection_steps: [0]
  initial_temperature: 1.0
  final_temperature: 0.0
  feature_radius: 0.01
  n_views: 4
