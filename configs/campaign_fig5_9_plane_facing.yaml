# The thesis' Fig. 5.9 noise + opt protocol with the WSG 50 (configs/campaign_thesis_fig5_9.yaml's
# 60 objects, seeds and settings), trials 0-2, with mantra's table-aware variants at one commit:
#   gmm_plane_contact, kde_...          configs/campaign_fig5_9_plane_contact.yaml: the support
#                                       plane over the whole reach and contact presence
#   gmm_plane_facing_rounds, kde_...    the same, each demonstrated contact also facing the object
#                                       as in the demonstration (contact_presence max_angle: 60),
#                                       and Alg. 7 run again on fresh samples while every grasp is
#                                       rejected, up to 5 rounds (sampling_rounds)
# Does the facing check, made for flat objects (configs/campaign_flat_objects_facing_rounds.yaml),
# cost anything on the 60 objects? All four share each trial's seed, so they pair trial by trial
# (and with results/fig5_9's thesis methods).
#
#   mantra campaign run configs/campaign_fig5_9_plane_facing.yaml --store runs/fig5_9_plane_facing.sqlite
campaign: fig5_9_plane_facing
trial: grasp
methods:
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
  - name: gmm_plane_facing_rounds
    params:
      density: gmm
      query_density_params: {n_components: 5}
      close_to_contact: false
      support_plane: true
      sampling_rounds: 5
      experts: &plane_facing
        - contact_query
        - hand_configuration
        - collision
        - {name: support_plane, params: {reach_end: true}}
        - {name: contact_presence, params: {max_angle: 60}}
  - name: kde_plane_facing_rounds
    params:
      density: kde
      close_to_contact: false
      support_plane: true
      sampling_rounds: 5
      experts: *plane_facing
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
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
  initial_temperature: 1.0
  final_temperature: 0.0
  feature_radius: 0.01
  n_views: 4
