# Issue 26: the GMM method of the thesis protocol (noise + optimisation) executed in MuJoCo,
# beside the same campaign in PyBullet (configs/campaign_mujoco_agreement_pybullet.yaml:
# identical but for the backend). The seeds are those of campaign_thesis_fig5_9.yaml, so
# both engines synthesise the same grasps and are compared trial by trial:
#   mantra campaign run configs/campaign_mujoco_agreement.yaml --store runs/mujoco.sqlite
#   mantra campaign run configs/campaign_mujoco_agreement_pybullet.yaml --store runs/pybullet.sqlite
#   mantra campaign compare runs/pybullet.sqlite runs/mujoco.sqlite
# (results/mujoco_agreement/README.md: what came out and why the engines differ)
campaign: thesis_fig5_9
trial: grasp
methods:
  - name: gmm
    params: {density: gmm, query_density_params: {n_components: 5}, close_to_contact: false}
conditions:
  - name: noise_opt
    params: {noise: true, optimise: true}
objects: {manifest: default, limit: 60}
trials: 1
seed: 2019
executor: {name: local, params: {workers: 1}}
settings:
  hand: wsg50
  demonstration: wsg50_box
  backend: mujoco
  n_candidates: 200
  n_iterations: 100
  keep_fraction: 0.05
  selection_steps: [0]
  initial_temperature: 1.0
  final_temperature: 0.0
  feature_radius: 0.01
  n_views: 4
