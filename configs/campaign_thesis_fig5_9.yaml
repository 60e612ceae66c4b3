# The simulated grasping protocol of thesis section 5.6 (Fig. 5.9):
# KDE vs GMM contact models, four conditions (sensor noise or not x simulated-annealing
# optimisation or not), 60 objects, 10 trials each, the best of 200 grasps executed.
# 2 x 4 x 60 x 10 = 4,800 grasp executions.
#   mantra campaign run configs/campaign_thesis_fig5_9.yaml --store runs/fig5_9.sqlite
#   mantra campaign report runs/fig5_9.sqlite
campaign: thesis_fig5_9
trial: grasp
methods:
  - name: gmm
    params: {density: gmm}
  - name: kde
    params: {density: kde}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
  - name: noise_no_opt
    params: {noise: true, optimise: false}
  - name: clean_opt
    params: {noise: false, optimise: true}
  - name: clean_no_opt
    params: {noise: false, optimise: false}
objects: {manifest: default, limit: 60}
trials: 10
seed: 2019
executor: {name: local, params: {workers: 2}}
settings:
  hand: wsg50
  demonstration: wsg50_box
  backend: pybullet
  n_candidates: 200
  n_iterations: 100
