# Experiment 2 (thesis section 7.3.2, Table 7.1 pose 1): MPPI pushes a box to a goal on the
# PyBullet table with a forward model trained on random pushes collected in the same world.
#   mantra push collect -o runs/push/data.npz --config configs/push_experiment2.yaml
#   mantra push train runs/push/data.npz --model emdn -o runs/push/emdn.npz
#   mantra push run --config configs/push_experiment2.yaml --model-file runs/push/emdn.npz
pipeline: push
settings: {seed: 0}
world:
  backend: pybullet
  object: box_070_070_070    # 7 cm cube, 0.14 kg
  pusher_radius: 0.01
  push_length: 0.05          # pusher travel after first contact per push (m)
  approach: 0.01
  speed: 0.1
  settle_steps: 48
collect:
  n_pushes: 300              # Experiment 1 used 326 pushes
  reset_every: 10
  workspace: [-0.3, 0.3, -0.3, 0.3]
model: {name: emdn}
model_file: runs/push/emdn.npz
mppi:                        # Experiment 2: Q = diag(1.5, 1.5, 0.01), gamma = 0, R = 0,
  n_samples: 150             # T = 2, N = 150, L = 20, h = 1, rho = 1, dt = 0.05
  horizon: 2
  decay_steps: 20
  Q: [1.5, 1.5, 0.01]
  gamma: 0.0
  h: 1.0
  rho: 1.0
  dt: 0.05
  u_min: [-1.0, -1.0, 0.0]
  u_max: [1.0, 1.0, 1.0]
  u_init: [0.0, 0.0, 0.5]
  wrap_dims: [2]
  dtype: float64
task:
  start: [-0.2, -0.1, 0.0]
  goal: [0.15, 0.1, 0.0]
  max_pushes: 30
  tol: 0.025
  tol_dims: [0, 1]
output:
  dir: runs/push
  heat_map_resolution: 15
  viewer: true
