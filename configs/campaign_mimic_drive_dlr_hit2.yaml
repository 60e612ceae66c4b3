# How the engine drives a hand's URDF mimic joints, paired by seed (results/mimic_drive/):
# offline synthesis with the DLR/HIT II (configs/campaign_offline_dlr_hit2.yaml's settings
# and seeds), whose distal joints mimic the middle ones 1:1 (the real hand's steel wire).
#   servo   each distal joint its own servo to the coupled target: the hand's declaration
#           (plugins/hands/dlr_hit2.py), as every DLR/HIT II result was measured
#   rigid   the wire as a rigid transmission
#
#   mantra campaign run configs/campaign_mimic_drive_dlr_hit2.yaml --store runs/mimic_dlr_hit2.sqlite
campaign: mimic_drive_dlr_hit2
trial: grasp
methods:
  - name: gmm_servo
    params: {density: gmm, backend_params: {mimic_drive: servo}}
  - name: gmm_rigid
    params: {density: gmm, backend_params: {mimic_drive: rigid}}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
trials: 1
seed: 2019
executor: {name: local, params: {workers: 2}}
settings:
  hand: dlr_hit2
  demonstration: dlr_hit2_tripod
  backend: pybullet
  n_candidates: 200
  n_iterations: 100
  n_views: 4
