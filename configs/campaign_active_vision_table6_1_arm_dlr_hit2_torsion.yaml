# The DLR/HIT II on the arm (Table 6.1, issue 25) with the objects' torsional (spinning)
# friction in PyBullet at 0.005 m, MuJoCo's default, instead
# of mantra's first 0.001 m (a hard point contact: a grip of two or three fingertips
# then resists almost no torque about the line between them, and a light object turns
# out of it). nbv (the GMM) and the random baseline, with the objects, trials, seeds and
# settings of campaign_active_vision_table6_1_arm_dlr_hit2_anchor.yaml, so each episode
# pairs with its anchored episode by seed.
#
#   mantra campaign run configs/campaign_active_vision_table6_1_arm_dlr_hit2_torsion.yaml \
#       --store runs/dlr_hit2_torsion.sqlite
campaign: active_vision_table6_1_arm_dlr_hit2_torsion
trial: active_grasp
methods:
  - name: nbv
    params: {strategy: nbv}
  - name: random
    params: {strategy: random}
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
  backend_params: {torsional_friction: 0.005}
