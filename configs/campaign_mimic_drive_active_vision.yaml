# How the engine drives a hand's URDF mimic joints, paired by seed (results/mimic_drive/):
# Table 6.1's NBV episodes with the floating WSG 50 (configs/campaign_active_vision_table6_1.yaml's
# objects, trials, seeds and settings; the WSG 50 condition, nbv only).
#   nbv_rigid   the jaws on one rigid transmission (the WSG 50's belt): mantra's default
#   nbv_servo   each jaw its own position servo to the coupled target (before)
# The two plan the same views and grasps; only the execution differs.
#
#   mantra campaign run configs/campaign_mimic_drive_active_vision.yaml --store runs/mimic_av.sqlite
campaign: mimic_drive_active_vision
trial: active_grasp
methods:
  - name: nbv_rigid
    params: {strategy: nbv, backend_params: {mimic_drive: rigid}}
  - name: nbv_servo
    params: {strategy: nbv, backend_params: {mimic_drive: servo}}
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
