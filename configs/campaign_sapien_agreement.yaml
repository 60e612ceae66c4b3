# One condition of the thesis protocol executed in SAPIEN (PhysX) instead of PyBullet.
# The seeds equal those of campaign_thesis_fig5_9.yaml, so the synthesised grasps are
# the same and the two engines can be compared trial by trial.
campaign: thesis_fig5_9
trial: grasp
methods:
  - name: gmm
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
trials: 10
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
