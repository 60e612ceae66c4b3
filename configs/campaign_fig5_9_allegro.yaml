# The thesis' Fig. 5.9 protocol (section 5.6), noise + opt condition, with the Allegro hand (mani-skill's published URDF)
# instead of the WSG 50 (issue 24): everything else as configs/campaign_thesis_fig5_9.yaml.
#
#   mantra campaign run configs/campaign_fig5_9_allegro.yaml --store runs/fig5_9_allegro.sqlite
#   mantra campaign report runs/fig5_9_allegro.sqlite
#
# Differences from the thesis' run: the hand and its demonstration (allegro_tripod, recorded with
# 'mantra grasp record' on box_050_050_050); only the noise + opt condition
# (60 objects x 10 trials). Both of the thesis' methods: gmm (its own, K_q = 5) and kde (Kopicki's).
# 1200 executions of this 16-joint hand take 24-30 minutes on two workers (--workers 2).
campaign: fig5_9_allegro
trial: grasp
methods:
- name: gmm
  params:
    density: gmm
    query_density_params:
      n_components: 5
    close_to_contact: false
- name: kde
  params:
    density: kde
    close_to_contact: false
conditions:
- name: noise_opt
  params:
    noise: true
    optimise: true
objects:
  manifest: default
  limit: 60
trials: 10
seed: 2019
executor:
  name: local
  params:
    workers: 1
settings:
  support_plane: false
  hand: allegro
  demonstration: allegro_tripod
  backend: pybullet
  n_candidates: 200
  n_iterations: 100
  keep_fraction: 0.05
  selection_steps:
  - 0
  initial_temperature: 1.0
  final_temperature: 0.0
  feature_radius: 0.01
  n_views: 4
