# The DLR/HIT II on the arm (Table 6.1, issue 25) with mantra's guarded close: nbv (the GMM)
# whose executed grasp closes with guards (closing: guarded, mantra.grasp.guarded_close: a
# finger of the grasp that touches the object waits for the others, in the close to h^f and
# in the squeeze) instead of every joint linearly in time; the objects, trials, seeds and
# settings of campaign_active_vision_table6_1_arm_dlr_hit2_anchor.yaml, so each episode
# pairs with its nbv by seed (the same views and plans: the close comes after them).
#
#   mantra campaign run configs/campaign_active_vision_table6_1_arm_dlr_hit2_guarded.yaml \
#       --store runs/dlr_hit2_guarded.sqlite
campaign: active_vision_table6_1_arm_dlr_hit2_guarded
trial: active_grasp
methods:
  - name: nbv_guarded
    params: {strategy: nbv, closing: guarded}
conditions:
  - name: dlr_hit2
    params: {hand: dlr_hit2}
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
