# Table 6.1 (thesis chapter 6), first pass: the protocol of
# configs/campaign_active_vision_table6_1.yaml with one trial per object instead of four
# (14 objects x 3 strategies per hand; the same seeds as that campaign's first trial).
# An episode takes 40-200 s on one core (the full reconstruction fuses 34 640x480 views
# at 2.5 mm), so the 4-trial campaign needs hours; this pass gives every object one
# trial per strategy first. Trials run hand by hand (dlr_hit2 first), object by object.
#   mantra campaign run configs/campaign_active_vision_table6_1_t1.yaml --store runs/table6_1_t1.sqlite
#   mantra campaign report runs/table6_1_t1.sqlite
campaign: active_vision_table6_1_t1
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
trials: 1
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
