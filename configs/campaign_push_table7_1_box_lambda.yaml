# The choice of eq. 7.8's temperature lambda for configs/campaign_push_table7_1_box.yaml, on a
# third start pose (neither pose 1 nor pose 2): the E-MDN with the thesis' reading of h
# (h1) and with eq. 7.8 at five temperatures, 4 seeded trials each.
campaign: push_table7_1_box_lambda
trial: push
methods:
  - {name: h1, params: {model_file: results/push_table7_1/box/models/emdn.npz}}
  - {name: l0.001, params: {model_file: results/push_table7_1/box/models/emdn.npz, mppi: {h: null, temperature: 0.001}}}
  - {name: l0.003, params: {model_file: results/push_table7_1/box/models/emdn.npz, mppi: {h: null, temperature: 0.003}}}
  - {name: l0.01, params: {model_file: results/push_table7_1/box/models/emdn.npz, mppi: {h: null, temperature: 0.01}}}
  - {name: l0.03, params: {model_file: results/push_table7_1/box/models/emdn.npz, mppi: {h: null, temperature: 0.03}}}
  - {name: l0.1, params: {model_file: results/push_table7_1/box/models/emdn.npz, mppi: {h: null, temperature: 0.1}}}
conditions:
  - name: tune
    params: {start: [0.3, -0.2, 0.0], goal: [-0.3, 0.2, 1.5708]}
objects: [box_070_040_030]
trials: 4
seed: 7
executor: {name: local, params: {workers: 1}}
settings:
  world: {backend: pybullet, object: box_070_040_030, push_length: 0.08}
  mppi: {n_samples: 150, horizon: 2, decay_steps: 20, Q: [1.5, 1.5, 0.01], gamma: 0.0, h: 1.0, rho: 1.0, dt: 0.05}
  task: {max_pushes: 25, tol: 0.03, tol_dims: [0, 1], tol_angle: 0.174533}
