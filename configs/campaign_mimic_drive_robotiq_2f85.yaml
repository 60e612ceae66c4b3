# How the engine drives a hand's URDF mimic joints, paired by seed (results/mimic_drive/):
# the thesis' Fig. 5.9 noise + opt protocol (configs/campaign_thesis_fig5_9.yaml's
# settings and seeds) with the Robotiq 2F-85 as published (pybullet-grasper: five
# linkage joints mimic finger_joint) and its KDE method
# (configs/campaign_fig5_9_robotiq_2f85.yaml, whose stored results ran with servos).
#   rigid   the linkage as a rigid transmission: mantra's default since this run
#   servo   each linkage joint its own position servo to the coupled target (before)
#
#   mantra campaign run configs/campaign_mimic_drive_robotiq_2f85.yaml --store runs/mimic_robotiq_2f85.sqlite
campaign: mimic_drive_robotiq_2f85
trial: grasp
methods:
  - name: kde_rigid
    params: {density: kde, close_to_contact: false,
             backend_params: {mimic_drive: rigid}}
  - name: kde_servo
    params: {density: kde, close_to_contact: false,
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
  hand: robotiq_2f85
  demonstration: robotiq_2f85_pinch
  backend: pybullet
  n_candidates: 200
  n_iterations: 100
  keep_fraction: 0.05
  selection_steps: [0]
  initial_temperature: 1.0
  final_temperature: 0.0
  feature_radius: 0.01
  n_views: 4
