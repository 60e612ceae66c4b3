# Two more rows for the DLR/HIT II half of the Table 6.1 arm campaign
# (campaign_active_vision_table6_1_arm_dlr_hit2.yaml; the same objects, trials, seeds and
# settings, so each trial pairs with that campaign's by seed):
# - nbv_kde: nbv planning with Kopicki's KDE (the thesis' density) instead of the GMM;
# - random_nogate: the random baseline without Alg. 9's min_link_contacts gate (any
#   synthesised grasp counts as found), taking the views per phase of the *gated* nbv
#   plan (nbv_plan), so the gate is the only difference from that campaign's random row.
campaign: active_vision_table6_1_arm_dlr_hit2_more
trial: active_grasp
methods:
  - name: nbv_kde
    params: {strategy: nbv, density: kde}
  - name: random_nogate
    params: {strategy: random, min_link_contacts: 0, nbv_plan: {min_link_contacts: 20}}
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
