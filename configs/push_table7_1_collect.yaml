# Data collection and training for Table 7.1 (configs/campaign_push_table7_1.yaml):
# the same world as the campaign's settings.world.
pipeline: push
settings: {seed: 0}
world: {backend: pybullet, object: box_070_070_070, push_length: 0.08}
collect:
  n_pushes: 300
  reset_every: 10
  workspace: [-0.35, 0.35, -0.35, 0.35]
task:
  start: [-0.3, -0.2, 0.0]
  goal: [0.3, 0.2, 0.0]
  max_pushes: 25
  tol: 0.03
output: {dir: results/push_table7_1/example_run, heat_map_resolution: 15, viewer: true}
model_file: results/push_table7_1/models/emdn.npz
