# A variant beside configs/campaign_thesis_fig5_9.yaml (the thesis' Fig. 5.9 protocol,
# WSG 50, noise + opt), under its own method names, for issue 24's thin
# flat objects: the same trials with two hard experts added to eq. 5.19's (mantra's, not
# the thesis'):
#   support_plane, reach_end: true   no hand link under the table anywhere on the executed
#                                    plan: the pre-grasp, the whole reach with the open
#                                    hand, the grasp (the default support plane leaves out
#                                    the end of the reach)
#   contact_presence                 every link that touched the object in the
#                                    demonstration is within 10 mm of the sensed object at
#                                    its demonstrated contact centre
# Everything else is the thesis protocol's (the settings below are its settings). The 60
# objects x 10 trials have the seeds of results/fig5_9's noise + opt trials, so
# gmm_plane_contact pairs with its gmm row and kde_plane_contact with its kde row, trial
# by trial.
#
#   mantra campaign run configs/campaign_fig5_9_plane_contact.yaml --store runs/fig5_9_plane_contact.sqlite
campaign: fig5_9_plane_contact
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
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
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
