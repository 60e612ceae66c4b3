# Learn the bundled WSG 50 box demonstration and synthesise grasps (thesis 5.6.1 setup):
# GMM contact models with K = 2, product of experts of eq. 5.19, Alg. 7 with the
# defaults of section 5.6 (200 candidates, top 10 annealed for 100 iterations).
pipeline: grasp
settings: {seed: 0, output_dir: runs/grasp_wsg50_box}
hand: {name: wsg50}
density: {name: gmm, params: {n_components: 2, random_state: 0}}
query_density: {name: gmm, params: {n_components: 15, max_iter: 60}}
experts:
  - {name: contact_query}
  - {name: hand_configuration}
  - {name: collision, params: {table_height: 0.0}}
# the fields of mantra.grasp.synthesis.SynthesisConfig (`mantra config schema`)
synthesis:
  n_candidates: 200
  selection_steps: [0]
  keep_fraction: 0.05   # the top 10 of 200 are annealed
  n_results: 10
  n_iterations: 100
  initial_temperature: 1.0
  final_temperature: 0.0
  n_query_samples: 300
demonstrations: [wsg50_box]   # a bundled name, or a file relative to this config
