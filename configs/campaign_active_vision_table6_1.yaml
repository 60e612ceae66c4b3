# Active vision for grasping (thesis chapter 6, Table 6.1): next-best-view selection
# (Alg. 9-13) against random selection with the same number of views per phase and
# against a full reconstruction from all 34 views; 14 objects x 4 trials (the thesis'
# 56 trials) with the DLR/HIT II hand and the same with the WSG 50.
# The report's "Trial metrics" table has Table 6.1's columns (views per phase, success,
# collision probability, views used for grasp planning) and the wall time per phase.
campaign: active_vision_table6_1
trial: active_grasp
methods:
  - name: nbv
    params: {strategy: nbv}
  - name: random
    params: {strategy: random}
  - name: full
    params: {strategy: full}
conditions:
  - name: dlr_hit2
    params: {hand: dlr_hit2}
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
