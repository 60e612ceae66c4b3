# The physics-model rows of configs/campaign_push_table7_1_box.yaml (the same protocol,
# seeds and settings; its trials pair with that campaign's): MPPI on the pymunk model
# (standing in for the thesis' Box2D), with the thesis' reading of h and with eq. 7.8.
# Run at ba341d8: results/push_table7_1/box/physics/ (36-88 s per trial on 2 idle cores).
campaign: push_table7_1_box_physics
trial: push
methods:
  - name: MPPI-physics
    params: {model_file: results/push_table7_1/box/models/physics.npz}
  - name: MPPI-physics-eq7.8
    params: {model_file: results/push_table7_1/box/models/physics.npz,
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
