# Online grasp synthesis (thesis section 5.8, Alg. 8): 20 objects x 3 trials, WSG 50.
# Each trial carries the object 6 cm across the table at 5 cm/s (a seeded direction)
# under one depth camera at 30 Hz; the grasp that stays on top of the queue for 10
# updates is executed (lift 20 cm, hold 2 s). Sized for < 15 min on one core: the camera
# renders 320x240 here (the bench uses 640x480) and the centroid trigger is 1 cm.
# The grasp is executed on the object at rest (the trial's default `execution: static`);
# campaign_online_moving_20x3.yaml runs it beside `execution: moving` (the object keeps
# moving while the hand, following it in the depth stream, reaches and closes).
campaign: online_20x3
trial: online_grasp
methods:
  - name: wsg50
    params: {density: gmm, hand: wsg50}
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
  # a centroid-shift refresh rebuilds the object model and re-scores the queue (as the
  # thesis' 50-point rule does); "move" only moves model and queue with the object: on
  # the WSG 50 rebuild lifted 15/18, move 12/18 (6 objects x 3 seeds of this protocol)
  shift_refresh: rebuild
  # annealing of the queue's top between updates (beyond the thesis): off
  refine_top: 0
executor: {name: local, params: {workers: 1}}
