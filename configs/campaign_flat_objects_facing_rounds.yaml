# configs/campaign_flat_objects_facing.yaml's facing variants with more sampling: on the flat
# objects the facing check (contact_presence max_angle: 60) accepts few of Alg. 7's 200
# candidates, and in many trials none (every candidate rejected). Here Alg. 7 runs again on
# fresh samples while every grasp is rejected, up to 5 rounds in all (SynthesisConfig
# sampling_rounds, beyond the thesis); a trial whose first round finds a grasp is the same as
# in campaign_flat_objects_facing.yaml. Same objects, seeds and settings, so these pair trial
# by trial with that campaign's six methods.
#
#   mantra campaign run configs/campaign_flat_objects_facing_rounds.yaml --store runs/flat_objects_facing_rounds.sqlite
campaign: flat_objects_facing
trial: grasp
methods:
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
