# The WSG 50's nbv cell of configs/campaign_active_vision_table6_1.yaml on its own (the same
# objects, trials, seeds and settings: a trial's seed depends on the campaign seed,
# condition, object and trial only), to pair today's code with the stored Table 6.1 runs
# trial by trial (results/active_vision_table6_1_issue23/README.md: its duck and teddy stop
# lifting from b94f144 on).
campaign: active_vision_table6_1_wsg50_nbv
trial: active_grasp
methods:
  - name: nbv
    params: {strategy: nbv}
conditions:
  - name: wsg50
    params: {hand: wsg50}
objects: [mug, duck, teddy, lego, jenga, cube_small, sphere_small, box_050_050_050,
          box_040_060_100, box_025_060_120, cylinder_030_090, cylinder_035_070,
          cylinder_020_120, sphere_030]
trials: 4
seed: 2019
executor: {name: local, params: {workers: 1}}
settings:
  voxel_size: 0.0025
  alpha: 0.5
  beta: 0.0
  width: 640
  height: 480
  noise: true
  synthesis: {n_candidates: 200, n_iterations: 100}
