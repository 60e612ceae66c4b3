# The DLR/HIT II on the arm (Table 6.1, issue 25) on the code after issue 25's friction
# anchors (PyBullet's `friction_anchor: hold`, the backend's default since commit 3bf5697:
# the settled grip is anchored before the lift) and the open mug (commit 4a2384d): nbv with
# the GMM and with the thesis' KDE and the random baseline, with the same objects, trials,
# seeds and settings as campaign_active_vision_table6_1_arm_dlr_hit2_settle.yaml, so each
# trial pairs with its store by seed. The full-cloud reference is not re-run.
#
#   mantra campaign run configs/campaign_active_vision_table6_1_arm_dlr_hit2_anchor.yaml \
#       --store runs/dlr_hit2_anchor.sqlite
campaign: active_vision_table6_1_arm_dlr_hit2_anchor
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
