# The eight imported flat objects of results/flat_objects/ (flat_set.yaml, nobody tuned on) with
# the Allegro hand (its data sheet's joint torque), in the thesis' Fig. 5.9 noise + opt protocol (the settings of
# configs/campaign_fig5_9_allegro.yaml): the thesis' methods and mantra's facing variants
# (support plane over the whole reach, contact presence with max_angle: 60, up to 5 sampling
# rounds; configs/campaign_flat_objects_facing_rounds.yaml). All four share each trial's seed.
#
#   mantra campaign run configs/campaign_flat_objects_allegro.yaml --store runs/flat_objects_allegro.sqlite
campaign: flat_objects_allegro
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
- name: gmm_plane_facing_rounds
  params:
    density: gmm
    query_density_params:
      n_components: 5
    close_to_contact: false
    support_plane: true
    sampling_rounds: 5
    experts: &id001
    - contact_query
    - hand_configuration
    - collision
    - name: support_plane
      params:
        reach_end: true
    - name: contact_presence
      params:
        max_angle: 60
- name: kde_plane_facing_rounds
  params:
    density: kde
    close_to_contact: false
    support_plane: true
    sampling_rounds: 5
    experts: *id001
conditions:
- name: noise_opt
  params:
    noise: true
    optimise: true
objects:
  manifest: results/flat_objects/flat_set.yaml
trials: 10
seed: 2019
executor:
  name: local
  params:
    workers: 2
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
