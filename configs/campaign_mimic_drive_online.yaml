# How the engine drives a hand's URDF mimic joints, paired by seed (results/mimic_drive/):
# online synthesis (thesis section 5.8, Alg. 8) with the WSG 50 on
# configs/campaign_online_20x3.yaml's protocol, objects and seeds.
#   wsg50_rigid   the jaws on one rigid transmission (the WSG 50's belt): mantra's default
#   wsg50_servo   each jaw its own position servo to the coupled target (before)
#
#   mantra campaign run configs/campaign_mimic_drive_online.yaml --store runs/mimic_online.sqlite
campaign: mimic_drive_online
trial: online_grasp
methods:
  - name: wsg50_rigid
    params: {density: gmm, hand: wsg50, backend_params: {mimic_drive: rigid}}
  - name: wsg50_servo
    params: {density: gmm, hand: wsg50, backend_params: {mimic_drive: servo}}
conditions:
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
executor: {name: local, params: {workers: 2}}
