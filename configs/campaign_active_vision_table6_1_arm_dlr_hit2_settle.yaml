# The DLR/HIT II on the arm (Table 6.1, issue 25) after the grip settles until it is still
# before the lift (mantra.grasp.execution.settle_grip): nbv with the GMM and with the
# thesis' KDE and the random baseline, with the same objects, trials, seeds and settings as
# campaign_active_vision_table6_1_arm_dlr_hit2.yaml (nbv, random) and its _more.yaml
# (nbv_kde), so each trial pairs with theirs by seed. The full-cloud reference is not re-run.
campaign: active_vision_table6_1_arm_dlr_hit2_settle
trial: active_grasp
methods:
  - name: nbv
    params: {strategy: nbv}
  - name: nbv_kde
    params: {strategy: nbv, density: kde}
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
