# The Robotiq 2F-85 in the thesis' Fig. 5.9 noise + opt protocol with mantra's force-closure
# shortlist beside the thesis' methods (configs/campaign_fig5_9_robotiq_2f85.yaml: the same
# objects, trials, seeds and settings, so each trial pairs with that campaign's by seed):
#   gmm_force_closure   the thesis' GMM (K_Q = 5), whose 10 annealed results are then scored
#                       by the force_closure expert (Ferrari-Canny epsilon on the sensed
#                       cloud, friction 0.5) and ranked again (SynthesisConfig.final_experts):
#                       a result without force closure costs 100 in log L, so the best
#                       result with closure is executed when there is one.
# Alg. 7 itself is unchanged: the same samples and chains as the thesis' GMM.
#
#   mantra campaign run configs/campaign_fig5_9_robotiq_2f85_force_closure.yaml --store runs/fig5_9_robotiq_2f85_force_closure.sqlite
campaign: fig5_9_robotiq_2f85_force_closure
trial: grasp
methods:
- name: gmm_force_closure
  params:
    density: gmm
    query_density_params:
      n_components: 5
    close_to_contact: false
    final_experts:
    - name: force_closure
      params: {kappa: 100.0, target: 0.01}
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
  hand: robotiq_2f85
  demonstration: robotiq_2f85_pinch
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
