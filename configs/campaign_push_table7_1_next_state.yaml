# Table 7.1's E-MDN with the thesis' target: eq. 7.3 models the next state x_{t+1}, and
# this E-MDN predicts the next position itself (next_state_dims: [0, 1]; theta's change,
# which wraps). The default E-MDN of configs/campaign_push_table7_1.yaml fits the state
# change. Same 300 pushes, training, poses, seeds and MPPI, so its trials pair with that
# campaign's. The model file comes from scripts/push_table7_1.sh; then
#   mantra campaign run configs/campaign_push_table7_1_next_state.yaml --store results/push_table7_1/next_state/store.sqlite
#   mantra push table results/push_table7_1/next_state/store.sqlite -o results/push_table7_1/next_state
campaign: push_table7_1_next_state
trial: push
methods:
  - name: MPPI-E-MDN-next-state
    params: {model_file: results/push_table7_1/models/emdn_next_state.npz}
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
