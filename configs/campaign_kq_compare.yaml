# A small comparison behind the GMM query-density speed-up and the K_Q choice: the
# thesis' noisy optimised condition on 8 objects (every 7th of the 60 of the thesis
# protocol, plus one beyond them), 3 trials, GMM with K_Q = 5 (section 5.6) and 15
# (mantra's default) against the KDE; thesis protocol otherwise (no contact closure).
#   mantra campaign run configs/campaign_kq_compare.yaml --store runs/kq_compare.sqlite
#   mantra campaign report runs/kq_compare.sqlite
campaign: kq_compare
trial: grasp
methods:
  - name: gmm
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false}
  - name: gmm_kq15
    params: {density: gmm, query_density_params: {n_components: 15}, close_to_contact: false}
  - name: kde
    params: {density: kde, close_to_contact: false}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, ids: [box_030_030_030, box_025_060_120, cylinder_025_100,
                                   sphere_020, lego, random_003, random_010, random_024]}
trials: 3
seed: 2019
executor: {name: local, params: {workers: 2}}
settings:
  hand: wsg50
  demonstration: wsg50_box
  backend: pybullet
  n_candidates: 200
  n_iterations: 100
  keep_fraction: 0.05
  selection_steps: [0]
  feature_radius: 0.01
  n_views: 4
