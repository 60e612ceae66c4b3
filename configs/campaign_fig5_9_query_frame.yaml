# Issue 22: the query densities Q_i in the contact-centred frame (ContactModel.query_frame,
# the default) against the link's URDF frame (query_frame: link, what mantra did before),
# for both densities, in the thesis protocol's noisy conditions (configs/
# campaign_thesis_fig5_9.yaml: same settings, seeds and K_Q = 5), on all 60 manifest
# objects x trials 0-1 (paired by seed with trials 0-1 of that campaign).
#   mantra campaign run configs/campaign_fig5_9_query_frame.yaml --store runs/query_frame.sqlite
campaign: fig5_9_query_frame
trial: grasp
methods:
  - name: gmm
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false}
  - name: gmm_link
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false,
             query_frame: link}
  - name: kde
    params: {density: kde, close_to_contact: false}
  - name: kde_link
    params: {density: kde, close_to_contact: false, query_frame: link}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
  - name: noise_no_opt
    params: {noise: true, optimise: false}
objects: {manifest: default, limit: 60}
trials: 2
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
