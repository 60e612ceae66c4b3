# An ablation of campaign_online_moving_20x3.yaml: the moving execution with the tracking
# off (execution: moving_untracked). The mover carries on and lets go at the first
# hand-object contact as in wsg50_moving, but the hand goes to the grasp where it was
# planned instead of following the object. Same conditions, objects, trials, seed and
# settings, so every trial has the seed (and the converged grasp) of the same trial there:
# pair it with that store's wsg50_moving and wsg50_static.
campaign: online_moving_untracked_20x3
trial: online_grasp
methods:
  - name: wsg50_moving_untracked
    params: {density: gmm, hand: wsg50, execution: moving_untracked}
conditions:
  - name: carry_on
    params: {motion: carry, speed: 0.05, path_end: continue, shift_refresh: move}
  - name: carry
    params: {motion: carry, speed: 0.05}
objects: [box_040_040_040, box_050_050_050, box_030_050_080, box_040_060_100,
          box_070_040_030, box_020_080_060, cylinder_020_060, cylinder_025_100,
          cylinder_030_040, cylinder_035_070, cylinder_030_090, sphere_025, sphere_030,
          mug, duck, lego, jenga, cube_small, random_000, random_001]
trials: 3
seed: 2019
settings:
  image_size: [320, 240]
  path_length: 0.06
  max_updates: 60
  refresh_shift: 0.01
  shift_refresh: rebuild
  refine_top: 0
executor: {name: local, params: {workers: 1}}
