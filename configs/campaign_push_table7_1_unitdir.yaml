# Table 7.1, E-MDN only, after push models were switched to unit push directions
# (framework/control/push_world.unit_direction): the same 300 pushes, poses, seeds and MPPI
# as configs/campaign_push_table7_1.yaml, so its trials pair with those of
# results/push_table7_1 (same per (pose, trial) seeds).
#   mantra push train results/push_table7_1/models/data.npz --model emdn --config configs/push_table7_1_collect.yaml --seed 0 -o results/push_table7_1_unitdir/emdn.npz
#   mantra campaign run configs/campaign_push_table7_1_unitdir.yaml --store results/push_table7_1_unitdir/store.sqlite
#   mantra push table results/push_table7_1_unitdir/store.sqlite -o results/push_table7_1_unitdir
campaign: push_table7_1_unitdir
trial: push
methods:
  - name: MPPI-E-MDN
    params: {model_file: results/push_table7_1_unitdir/emdn.npz}
conditions:
  # pose 1: the goal has the start's orientation, another position (Fig. 7.2 a, c, e)
  - name: pose1
    params: {start: [-0.3, -0.2, 0.0], goal: [0.3, 0.2, 0.0]}
  # pose 2: the goal is turned 90 degrees counter-clockwise (Fig. 7.2 b, d, f)
  - name: pose2
    params: {start: [-0.3, 0.2, 0.0], goal: [0.3, -0.2, 1.5708]}
objects: [box_070_070_070]
trials: 3
seed: 2019
executor: {name: local, params: {workers: 1}}
settings:
  world: {backend: pybullet, object: box_070_070_070, push_length: 0.08}
  # Experiment 2's MPPI (Q = diag(1.5, 1.5, 0.01), gamma = 0, R = 0, T = 2, N = 150, L = 20,
  # h = 1, rho = 1, dt = 0.05) is the trial's default; listed here for the record
  mppi: {n_samples: 150, horizon: 2, decay_steps: 20, Q: [1.5, 1.5, 0.01], gamma: 0.0,
         h: 1.0, rho: 1.0, dt: 0.05}
  task: {max_pushes: 25, tol: 0.03, tol_dims: [0, 1]}
