# The thesis' noisy optimised condition (section 5.6, Fig. 5.9 B) on 40 objects nobody
# tuned on: pybullet_data random_urdfs 100-139 (configs/objects_random_100_139.yaml, made
# by `python scripts/generate_object_manifest.py --random 100 140 --random-only --out
# configs/objects_random_100_139.yaml`), disjoint from the built-in manifest that every
# setting was chosen on. Same methods and settings as configs/campaign_thesis_fig5_9.yaml, plus the
# K_Q = 30 GMM of configs/campaign_fig5_9_kq30.yaml.
#   mantra campaign run configs/campaign_fig5_9_offmanifest.yaml --store runs/offmanifest.sqlite
#   mantra campaign report runs/offmanifest.sqlite
campaign: fig5_9_offmanifest
trial: grasp
methods:
  - name: gmm
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false}
  - name: kde
    params: {density: kde, close_to_contact: false}
  - name: gmm_kq15
    params: {density: gmm, query_density_params: {n_components: 15}, close_to_contact: false}
  - name: gmm_kq30
    params: {density: gmm, query_density_params: {n_components: 30}, close_to_contact: false}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: configs/objects_random_100_139.yaml, limit: 40}
trials: 3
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
