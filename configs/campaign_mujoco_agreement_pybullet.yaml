# Issue 26: configs/campaign_mujoco_agreement.yaml executed in PyBullet, the peer of the
# MuJoCo run (identical but for the backend; that file says how to compare the two).
campaign: thesis_fig5_9
trial: grasp
methods:
  - name: gmm
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
trials: 1
seed: 2019
executor: {name: local, params: {workers: 1}}
settings:
  hand: wsg50
  demonstration: wsg50_box
  backend: pybullet
  n_candidates: 200
  n_iterations: 100
  keep_fraction: 0.05
  selection_steps: [0]
  initial_temperature: 1.0
  final_temperature: 0.0
  feature_radius: 0.01
  n_views: 4
