# Offline grasp synthesis (Alg. 7) with the softhand on the 60 manifest objects (issue 23):
# the noise + opt condition of the thesis' Fig. 5.9 protocol, 3 trials per object, the
# hand's default demonstration (softhand_box) and mantra's default synthesis (GMM contact
# models, contact closure on, the hard support plane). Grip force: the hand's declared
# fingertip force (plugins/hands/softhand.py).
campaign: offline_softhand
trial: grasp
methods:
  - name: gmm
    params: {density: gmm}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
trials: 3
seed: 2019
executor: {name: local, params: {workers: 2}}
settings:
  hand: softhand
  demonstration: softhand_box
  backend: pybullet
  n_candidates: 200
  n_iterations: 100
  n_views: 4
