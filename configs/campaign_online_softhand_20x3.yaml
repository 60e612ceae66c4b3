# Online grasp synthesis (thesis section 5.8, Alg. 8): 20 objects x 3 trials, Pisa/IIT SoftHand
# (bundled demonstration softhand_box).
# Each trial carries the object 6 cm across the table at 5 cm/s (a seeded direction)
# under one depth camera at 30 Hz; the grasp that stays on top of the queue for 10
# updates is executed (lift 20 cm, hold 2 s). The camera renders 320x240 (the bench
# uses 640x480) and the centroid trigger is 1 cm, as in campaign_online_20x3.yaml; the
# SoftHand has more links (more samples per update): about twice that campaign's time.
campaign: online_softhand_20x3
trial: online_grasp
methods:
  - name: softhand
    params: {density: gmm, hand: softhand}
conditions:
  - name: carry
    params: {motion: carry, speed: 0.05}
objects: [box_040_040_040, box_050_050_050, box_030_050_080, box_040_060_100,
          box_070_040_030, box_020_080_060, cylinder_020_060, cylinder_025_100,
          cylinder_030_040, cylinder_035_070, cylinder_030_090, sphere_025, sphere_030,
          mug, duck, lego, jenga, cube_small, random_000, random_001]
trials: 3
seed: 2019
settings:
  image_size: [320, 240]
  path_length: 0.06
  max_updates: 60
  refresh_shift: 0.01
  # a centroid-shift refresh only moves the object model and the queue with the object
  # (their scores kept); the thesis' 50-point rule still rebuilds them. A rebuild re-fits
  # the query densities, and the SoftHand's queued scores change 2-8x at a re-fit: on
  # 6 objects x 6 seeds of this protocol move lifted 11/36, rebuild 4/36 (the WSG 50
  # campaign keeps rebuild)
  shift_refresh: move
  # annealing of the queue's top between updates (beyond the thesis): off, it raised the
  # queue's scores but not the lifts (6/18 with, 7/18 without, move mode)
  refine_top: 0
executor: {name: local, params: {workers: 1}}
