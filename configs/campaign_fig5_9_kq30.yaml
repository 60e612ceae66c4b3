# The K_Q sweep behind issue 10's question (is the GMM's deficit in Fig. 5.9 the method or
# our implementation?): the GMM with K_Q = 30 query-density kernels in the thesis'
# noise + optimisation condition, every other setting as configs/campaign_thesis_fig5_9.yaml
# (whose store holds K_Q = 5, the thesis' setting, and K_Q = 15). Same seeds, so trials
# pair with that store's.
#   mantra campaign run configs/campaign_fig5_9_kq30.yaml --store runs/fig5_9_kq30.sqlite
campaign: fig5_9_kq30
trial: grasp
methods:
  - name: gmm_kq30
    params: {density: gmm, query_density_params: {n_components: 30}, close_to_contact: false}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
trials: 10
seed: 2019
executor: {name: local, params: {workers: 2}}
settings:
  # the thesis' experts (eq. 5.19) alone: no hard support plane (mantra's default since
  # issue 23); the stored results/fig5_9 stores ran before it existed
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
