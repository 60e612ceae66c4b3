# A small check of the active-vision campaign (campaign_active_vision_table6_1.yaml):
# 4 objects x 1 trial x 3 strategies with the WSG 50, a 320x240 camera and cheaper
# synthesis.
campaign: active_vision_small
trial: active_grasp
methods:
  - name: nbv
    params: {strategy: nbv}
  - name: random
    params: {strategy: random}
  - name: full
    params: {strategy: full}
conditions:
  - name: wsg50
    params: {hand: wsg50}
objects: [mug, box_050_050_050, cylinder_030_090, lego]
trials: 1
seed: 2019
executor: {name: local, params: {workers: 1}}
settings:
  width: 320
  height: 240
  hold_s: 1.0
  synthesis: {n_candidates: 100, n_iterations: 20}
