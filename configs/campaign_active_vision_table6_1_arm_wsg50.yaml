# The WSG 50 half of configs/campaign_active_vision_table6_1_arm.yaml on its own (the
# same objects, trials, seeds and settings: a trial's seed depends on the campaign seed,
# condition, object and trial only), run after
# its DLR/HIT II half (campaign_active_vision_table6_1_arm_dlr_hit2.yaml) on a 2-core machine.
campaign: active_vision_table6_1_arm_wsg50
trial: active_grasp
methods:
  - name: nbv
    params: {strategy: nbv}
  - name: random
    params: {strategy: random}
  - name: full
    params: {strategy: full}
conditions:
  - name: wsg50
    params: {hand: wsg50}
objects: [mug, duck, teddy, lego, jenga, cube_small, sphere_small, box_050_050_050,
          box_040_060_100, box_025_060_120, cylinder_030_090, cylinder_035_070,
          cylinder_020_120, sphere_030]
trials: 4
seed: 2019
executor: {name: local, params: {workers: 2}}
settings:
  voxel_size: 0.0025
  alpha: 0.5
  beta: 0.0
  width: 640
  height: 480
  noise: true
  synthesis: {n_candidates: 200, n_iterations: 100}
  arm: kuka_iiwa
  arm_base: [-0.55, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
  arm_clip: workspace
  workspace_height: 0.3
