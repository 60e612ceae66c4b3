# How the engine drives a hand's URDF mimic joints, paired by seed (results/mimic_drive/):
# the thesis' Fig. 5.9 noise + opt protocol (configs/campaign_thesis_fig5_9.yaml's
# settings and seeds) with the WSG 50, its right jaw a mimic of the left.
#   rigid   a rigid transmission (the WSG 50's belt): mantra's default since this run
#   servo   each jaw its own position servo to the coupled target (before): once both
#           press, nothing ties them together and the object slides along the closing
#           axis with both jaws during the lift
#
#   mantra campaign run configs/campaign_mimic_drive_wsg50.yaml --store runs/mimic_wsg50.sqlite
campaign: mimic_drive_wsg50
trial: grasp
methods:
  - name: gmm_rigid
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false,
             backend_params: {mimic_drive: rigid}}
  - name: gmm_servo
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false,
             backend_params: {mimic_drive: servo}}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
trials: 2
seed: 2019
executor: {name: local, params: {workers: 2}}
settings:
  support_plane: false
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
