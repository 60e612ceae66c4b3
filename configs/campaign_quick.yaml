# A quick profile of the thesis campaign (run in CI): 3 objects, 1 trial, both methods,
# the noisy optimised condition.
campaign: quick_profile
trial: grasp
methods:
  - name: gmm
    params: {density: gmm}
  - name: kde
    params: {density: kde}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: [box_050_050_050, cylinder_030_090, sphere_030]
trials: 1
seed: 2019
executor: {name: local, params: {workers: 2}}
