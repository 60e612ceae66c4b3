# The WSG 50 half of configs/campaign_active_vision_eq6_15.yaml (the same objects, seeds and
# settings), run on its own: the DLR/HIT II episodes took ~8 minutes each beside other work.
# Eq. 6.15 as printed beside ours (issue 25), on the first 7 of Table 6.1's 14 objects,
# 1 trial each, with both hands, nbv only (configs/campaign_active_vision_table6_1.yaml's
# settings; sized to run beside other work on the shared 2-core machine):
# - nbv: ours, a known free voxel counts p_s = 0 in eq. 6.15 (free_voxels: cleared);
# - nbv_eq6_15_as_printed: every known voxel at its map probability, the free ones at
#   >= the clamp 0.12 (free_voxels: map_probability).
# Both record the executed reach's swept voxels by label and eq. 6.15 both ways
# (swept_*, collision_probability_cleared, collision_probability_as_printed), paired by
# seed. See results/active_vision_table6_1/README.md.
campaign: active_vision_eq6_15_wsg50
trial: active_grasp
methods:
  - name: nbv
    params: {strategy: nbv}
  - name: nbv_eq6_15_as_printed
    params: {strategy: nbv, free_voxels: map_probability}
conditions:
  - name: wsg50
    params: {hand: wsg50}
objects: [mug, duck, teddy, lego, jenga, cube_small, sphere_small]
trials: 1
seed: 2019
executor: {name: local, params: {workers: 1}}
settings:
  voxel_size: 0.0025
  alpha: 0.5
  beta: 0.0
  width: 640
  height: 480
  noise: true
  synthesis: {n_candidates: 200, n_iterations: 100}
