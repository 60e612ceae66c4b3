# A quick profile of the thesis campaign (run in CI): 3 objects, 1 trial, the thesis'
# two methods with their protocol settings (configs/campaign_thesis_fig5_9.yaml: K_Q = 5,
# no contact closure), the noisy optimised condition.
campaign: quick_profile
trial: grasp
methods:
  - name: gmm
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false}
  - name: kde
    params: {density: kde, close_to_contact: false}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: [box_050_050_050, cylinder_030_090, sphere_030]
trials: 1
seed: 2019
executor: {name: local, params: {workers: 2}}
