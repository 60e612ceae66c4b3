# Issue 24's thin flat objects again (results/flat_objects/flat_set.yaml, the eight generated
# household objects nobody tuned on), with a third variant: contact presence that also
# requires each demonstrated contact to face the object as it did in the demonstration
# (contact_presence's max_angle: the demonstrated contact normal, carried to the grasp, within
# 60 degrees of the sensed normal nearest the contact centre). It rejects a pad whose centre
# is within 10 mm of a low object's top face while the demonstration touched a side face:
# the TV remote's failures in results/flat_objects/README.md.
#   gmm, kde                       the thesis' methods, eq. 5.19's experts alone
#   gmm_plane_contact, kde_...     mantra's variant (configs/campaign_fig5_9_plane_contact.yaml)
#   gmm_plane_facing, kde_...      the same with max_angle: 60
# Everything else is configs/campaign_flat_objects.yaml (the thesis' Fig. 5.9 noise + opt
# protocol, WSG 50). All six share each trial's seed, so they pair trial by trial.
#
#   mantra campaign run configs/campaign_flat_objects_facing.yaml --store runs/flat_objects_facing.sqlite
campaign: flat_objects_facing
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
  - name: gmm_plane_facing
    params:
      density: gmm
      query_density_params: {n_components: 5}
      close_to_contact: false
      support_plane: true
      experts: &plane_facing
        - contact_query
        - hand_configuration
        - collision
        - {name: support_plane, params: {reach_end: true}}
        - {name: contact_presence, params: {max_angle: 60}}
  - name: kde_plane_facing
    params:
      density: kde
      close_to_contact: false
      support_plane: true
      experts: *plane_facing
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
