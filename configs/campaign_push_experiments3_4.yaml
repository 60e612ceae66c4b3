# Experiments 3 and 4 of chapter 7 (thesis section 7.3.3-7.3.4) on the friction-patch world
# (mantra.control.friction_patch): a rough disc of 3x the table's friction, radius 10 cm,
# centred between the start (0, 0, 0) and the goal (0.6, 0, 0), as in Fig. 7.5. The E-MDN
# (M = 10, one hidden layer of 25 units, K = 1) is trained on 261 random pushes of that
# world from which the pushes starting over the patch were removed (Fig. 7.4); see
# scripts/push_experiments3_4.sh, which makes the models and runs this campaign.
#
# Methods, paired by trial (the trial seed seeds the world's noise and MPPI):
#   Exp3-thesis-*: Alg. 14 with Experiment 3's settings, Q = diag(0.5, 0.5, 0.5), h = 2,
#     rho = 2, T = 2, dt = 0.05, N = 10, L = 0; gamma = 115 for the first 150 pushes
#     then 0, against gamma = 0.
#   Exp4-thesis: Alg. 15 way-points over the E-MDN's heat map (eq. 7.13 as printed,
#     smoothness beta = 0), tracked by Alg. 14 with gamma = 0 and the thesis' settings.
#   Exp4-beta0.1: the same with our smoothness term, beta = 0.1 (the optimiser's old
#     default, 1, was set for the synthetic map, whose sigma is ~10x this E-MDN's).
#   Exp3-ours-*: our MPPI (N = 64, T = 4, L = 2, eq. 7.8 with lambda = 0.01, rho = dt = 1,
#     Q = diag(1, 1, 0)), a variant beside it; its gamma = 10 is mantra.control.experiments'
#     rule 0.3 / (max H - min H) on this E-MDN's heat map, rounded.
#   Exp3-synthetic-*: the world's nominal push plus a known high-variance disc over the
#     patch, in place of the E-MDN (a named condition, not the thesis').
#   Exp3-fulldata-*: the E-MDN trained on 261 pushes without the lesion (a control: it
#     has seen the patch).
campaign: push_experiments3_4
trial: push_experiment
methods:
  - name: Exp3-thesis-gamma0
    params: {experiment: 3, model_file: results/push_experiments3_4/models/emdn_lesioned.npz,
             profile: thesis, gamma: 0.0}
  - name: Exp3-thesis-gamma115
    params: {experiment: 3, model_file: results/push_experiments3_4/models/emdn_lesioned.npz,
             profile: thesis, gamma: 115.0, gamma_pushes: 150}
  - name: Exp4-thesis
    params: {experiment: 4, model_file: results/push_experiments3_4/models/emdn_lesioned.npz,
             profile: thesis, beta: 0.0}
  - name: Exp4-beta0.1
    params: {experiment: 4, model_file: results/push_experiments3_4/models/emdn_lesioned.npz,
             profile: thesis, beta: 0.1}
  - name: Exp3-ours-gamma0
    params: {experiment: 3, model_file: results/push_experiments3_4/models/emdn_lesioned.npz,
             profile: ours, gamma: 0.0}
  - name: Exp3-ours-gamma10
    params: {experiment: 3, model_file: results/push_experiments3_4/models/emdn_lesioned.npz,
             profile: ours, gamma: 10.0, gamma_pushes: 150}
  - name: Exp3-synthetic-gamma0
    params: {experiment: 3, model: synthetic, profile: thesis, gamma: 0.0}
  - name: Exp3-synthetic-gamma115
    params: {experiment: 3, model: synthetic, profile: thesis, gamma: 115.0, gamma_pushes: 150}
  - name: Exp3-fulldata-gamma0
    params: {experiment: 3, model_file: results/push_experiments3_4/models/emdn_full.npz,
             profile: thesis, gamma: 0.0}
  - name: Exp3-fulldata-gamma115
    params: {experiment: 3, model_file: results/push_experiments3_4/models/emdn_full.npz,
             profile: thesis, gamma: 115.0, gamma_pushes: 150}
objects: [box_070_040_030]
trials: 30
seed: 2019
executor: {name: local, params: {workers: 1}}
settings:
  world: {patch_centre: [0.3, 0.0], patch_radius: 0.1, patch_friction: 3.0,
          patch_roughness: 1.0, push_length: 0.02}
  # a run stops when the box centre is within 2 cm of the goal, or after 300 pushes;
  # "reached (pose)" also needs the final orientation within 10 degrees
  task: {max_pushes: 300, tol: 0.02, tol_angle: 0.174533}
