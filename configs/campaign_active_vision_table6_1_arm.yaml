# Active vision for grasping (thesis chapter 6, Table 6.1) with an arm: as
# campaign_active_vision_table6_1.yaml (the floating hand, its own named condition), but the
# hand rides on the flange of a KUKA iiwa (pybullet_data) standing at the table's edge
# (arm_base, 0.55 m behind the object) and reaches from the arm's home configuration:
# a joint-space transit to the pre-grasp, the Cartesian approach and the lift by IK
# (mantra.motion.arm_reach). Lambda_c of eq. 6.15 is the arm's moving links and the hand
# at every step of that reach, clipped to the objects' workspace (arm_clip: workspace,
# within workspace_radius of the centre and workspace_height above the table) with the
# clipped voxels counted (swept_outside); PyBullet drives the arm along the planned joint
# trajectory, so what its links hit on the way is pushed. 14 objects x 4 trials x
# {nbv, random, full} x {DLR/HIT II, WSG 50}, the thesis' 56 trials per hand.
campaign: active_vision_table6_1_arm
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
  arm: kuka_iiwa
  arm_base: [-0.55, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
  arm_clip: workspace
  workspace_height: 0.3
