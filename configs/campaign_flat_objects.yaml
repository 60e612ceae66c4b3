# Issue 24's thin flat objects on objects nobody tuned on: the eight generated household
# objects of results/flat_objects/ (scripts/make_flat_objects.py, imported with
# `mantra objects import`; each lies in its most frequent rest pose, 2.2-3.8 cm tall), in
# the thesis' Fig. 5.9 noise + opt protocol (the settings of
# configs/campaign_thesis_fig5_9.yaml) with the WSG 50:
#   gmm, kde                     the thesis' methods, eq. 5.19's experts alone
#   gmm_plane_contact, kde_...   mantra's variant (configs/campaign_fig5_9_plane_contact.yaml):
#                                the support plane over the whole reach and contact presence
# All four share each trial's seed, so they pair trial by trial.
#
#   mantra campaign run configs/campaign_flat_objects.yaml --store runs/flat_objects.sqlite
campaign: flat_objects
trial: grasp
methods:
  - name: gmm
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false,
             support_plane: false}
  - name: kde
    params: {density: kde, close_to_contact: false, support_plane: false}
  - name: gmm_plane_contact
    params:
      density: gmm
      query_density_params: {n_components: 5}
      close_to_contact: false
      support_plane: true
      experts: &plane_contact
        - contact_query
        - hand_configuration
        - collision
        - {name: support_plane, params: {reach_end: true}}
        - contact_presence
  - name: kde_plane_contact
    params:
      density: kde
      close_to_contact: false
      support_plane: true
      experts: *plane_contact
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: results/flat_objects/flat_set.yaml}
trials: 10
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
  initial_temperature: 1.0
  final_temperature: 0.0
  feature_radius: 0.01
  n_views: 4
