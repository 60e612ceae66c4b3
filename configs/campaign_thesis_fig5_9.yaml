# The simulated grasping protocol of thesis section 5.6 (Fig. 5.9 and 5.11), exactly as
# the thesis ran it, plus extra methods beside it (never in its place).
#
#   mantra campaign run configs/campaign_thesis_fig5_9.yaml --store runs/fig5_9.sqlite
#   mantra campaign report runs/fig5_9.sqlite
#
# Setting by setting, against section 5.6 (5.6.1: "Performance comparison"):
#   hand               WSG 50 parallel gripper ..................... settings.hand: wsg50
#   demonstration      one demonstrated grasp on a box ......... settings.demonstration
#   contact models     KDE: one kernel per data point (kde default); GMM: K = 2 (the
#                      gmm contact-model default, learn(density_params=None))
#   query densities    GMM with K_Q = 5 kernels (eq. 5.15) ... query_density_params below;
#                      KDE: one kernel per Alg. 6 sample (kde default)
#   objects            60 test objects (Fig. 5.10) .............. objects: limit 60
#   trials             10 per object, same initial pose ......... trials: 10 (paired seeds)
#   sensing            4 fixed depth cameras, stitched ............ n_views 4 (DEFAULTS)
#   noise (eq. 5.26)   lateral sigma_p = 1 px, depth sigma_d = 1 mm (sensor noise model)
#   features           principal curvatures, search radius 1 cm .... feature_radius 0.01
#   candidates         200 grasps, ranked by eq. 5.17, best executed .. n_candidates 200
#   optimisation       top 10 of the 200 (keep_fraction 0.05 at selection step 0) by 100
#                      iterations of simulated annealing, initial temperature 1.0, linear
#                      decay ............ n_iterations 100, initial_temperature 1.0
#   without optim.     the 200 samples ranked, the best executed: n_iterations 0 and no
#                      contact closure (eval.grasp_trial.synthesis_config(optimise=False))
#   contact closure    not in the thesis: close_to_contact false for the thesis methods
#   conditions         A) clean+opt B) noise+opt C) clean, no opt D) noise, no opt
#   t-test             two-tailed paired over the 10 trials (the report also gives the
#                      paired test over objects, labelled)
# Not specified by the thesis (ours): lift 20 cm and hold 2 s (DEFAULTS), success = lifted
# and held, 4 cameras at 0.5 m / 0.35 m height, annealing step sizes.
#
# Extra methods (ours, reported beside the thesis ones under their own names):
#   gmm_kq15   GMM query densities with K_Q = 15 (mantra's default: tighter on the
#              object surface, see mantra.grasp.query_density)
# (contact closure, also beyond the thesis, is measured in its own small campaign: adding
# it here would add 2,400 executions per method)
#
# 3 methods x 4 conditions x 60 objects x 10 trials = 7,200 executions (the thesis'
# 4,800 are the gmm and kde rows).
campaign: thesis_fig5_9
trial: grasp
methods:
  - name: gmm
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false}
  - name: kde
    params: {density: kde, close_to_contact: false}
  - name: gmm_kq15
    params: {density: gmm, query_density_params: {n_components: 15}, close_to_contact: false}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
  - name: noise_no_opt
    params: {noise: true, optimise: false}
  - name: clean_opt
    params: {noise: false, optimise: true}
  - name: clean_no_opt
    params: {noise: false, optimise: false}
objects: {manifest: default, limit: 60}
trials: 10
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
