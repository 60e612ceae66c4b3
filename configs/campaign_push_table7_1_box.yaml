# Table 7.1 (thesis section 7.3.2) re-run on a rectangular box (issue 25): a 70 x 40 x 30
# mm box, so that pose 2's goal (turned 90 degrees) is another pose than no turn, as it is
# not for the 7 cm cube of configs/campaign_push_table7_1.yaml; 10 seeded trials per cell;
# "reached" needs the position within 3 cm and the orientation within 10 degrees (the run
# stops when both hold, or after 25 pushes). The models come from
# scripts/push_table7_1_box.sh (300 random pushes of this box, the three models on them).
#
# Beside the thesis' reading of h (PI2's normalised weights exp(-h (S - min)/(max - min)),
# h = 1 as Table 7.1 gives), the *-eq7.8 methods weight the rollouts with eq. 7.8 as
# printed, exp(-S / lambda), lambda = 0.01.
# The physics model (pymunk, standing in for Box2D) is not in this campaign: its runs
# took 5-10 minutes each on the shared 2-core machine, 2-3 hours for its 20 trials;
# configs/campaign_push_table7_1_box_physics.yaml holds its rows, not yet run. lambda was chosen on a third start pose (from
# (0.3, -0.2, 0) to (-0.3, 0.2, 90 deg), 4 E-MDN trials per value of 0.001, 0.003, 0.01,
# 0.03, 0.1; see results/push_table7_1/box/README.md), not on pose 1 or pose 2.
campaign: push_table7_1_box
trial: push
methods:
  - name: MPPI-E-MDN
    params: {model_file: results/push_table7_1/box/models/emdn.npz}
  - name: MPPI-GP
    params: {model_file: results/push_table7_1/box/models/gp.npz}
  - name: MPPI-E-MDN-eq7.8
    params: {model_file: results/push_table7_1/box/models/emdn.npz,
             mppi: {h: null, temperature: 0.01}}
  - name: MPPI-GP-eq7.8
    params: {model_file: results/push_table7_1/box/models/gp.npz,
             mppi: {h: null, temperature: 0.01}}
conditions:
  # pose 1: the goal has the start's orientation, another position (Fig. 7.2 a, c, e)
  - name: pose1
    params: {start: [-0.3, -0.2, 0.0], goal: [0.3, 0.2, 0.0]}
  # pose 2: the goal is turned 90 degrees counter-clockwise (Fig. 7.2 b, d, f)
  - name: pose2
    params: {start: [-0.3, 0.2, 0.0], goal: [0.3, -0.2, 1.5708]}
objects: [box_070_040_030]
trials: 10
seed: 2019
executor: {name: local, params: {workers: 2}}
settings:
  world: {backend: pybullet, object: box_070_040_030, push_length: 0.08}
  # Experiment 2's MPPI (Q = diag(1.5, 1.5, 0.01), gamma = 0, R = 0, T = 2, N = 150, L = 20,
  # h = 1, rho = 1, dt = 0.05)
  mppi: {n_samples: 150, horizon: 2, decay_steps: 20, Q: [1.5, 1.5, 0.01], gamma: 0.0,
         h: 1.0, rho: 1.0, dt: 0.05}
  task: {max_pushes: 25, tol: 0.03, tol_dims: [0, 1], tol_angle: 0.174533}
