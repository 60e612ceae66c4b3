# Online grasp synthesis (thesis section 5.8, Alg. 8) executed on a static and on a moving
# object: the objects, trials, seed and settings of campaign_online_20x3.yaml (WSG 50),
# with the execution as a method so that both share every trial's seed (a campaign pairs
# seeds across methods): the same frames and the same converged grasp, then
#   wsg50_static: the object is released and the grasp executed on it at rest (the
#                 stored runs' protocol);
#   wsg50_moving: the mover carries on while the hand reaches and closes, the hand
#                 following the object as its depth clouds show it (no ground-truth
#                 pose); the mover lets go at the first hand-object contact.
# Conditions: carry is campaign_online_20x3's (the carrier stops at the path's end, 6 cm,
# so an episode converging later grasps an object at rest in both methods); carry_on
# keeps carrying along the same line at the same speed until the release, with
# shift_refresh: move so that the 10-update rule can fire while the object moves.
campaign: online_moving_20x3
trial: online_grasp
methods:
  - name: wsg50_static
    params: {density: gmm, hand: wsg50, execution: static}
  - name: wsg50_moving
    params: {density: gmm, hand: wsg50, execution: moving}
conditions:
  - name: carry
    params: {motion: carry, speed: 0.05}
  - name: carry_on
    params: {motion: carry, speed: 0.05, path_end: continue, shift_refresh: move}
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
