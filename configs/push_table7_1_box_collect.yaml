# Data collection and training for the rectangular-box re-run of Table 7.1
# (configs/campaign_push_table7_1_box.yaml): a 70 x 40 x 30 mm box, so that the goal's
# orientation (pose 2: turned 90 degrees) is a different pose, unlike the 7 cm cube's.
# The same world as the campaign's settings.world.
pipeline: push
settings: {seed: 0}
world: {backend: pybullet, object: box_070_040_030, push_length: 0.08}
collect:
  n_pushes: 300
  reset_every: 10
  workspace: [-0.35, 0.35, -0.35, 0.35]
task:
  start: [-0.3, -0.2, 0.0]
  goal: [0.3, 0.2, 0.0]
  max_pushes: 25
  tol: 0.03
  tol_angle: 0.174533  # 10 degrees
output: {dir: results/push_table7_1/box/example_run, heat_map_resolution: 15, viewer: true}
model_file: results/push_table7_1/box/models/emdn.npz
