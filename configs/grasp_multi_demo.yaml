# Several demonstrations (grasp types) synthesised together and ranked by one score;
# beyond the thesis, which learns from a single demonstration. KDE contact models as in
# Kopicki et al. 2015, with a hard reachability constraint for a KUKA iiwa.
pipeline: grasp
settings: {seed: 1}
hand: {name: wsg50}
density: {name: kde}
experts:
  - {name: contact_query}
  - {name: hand_configuration}
  - {name: collision, params: {table_height: 0.0}}
  - {name: force_closure}
  - {name: kinematic_feasibility, params: {arm: kuka_iiwa, base_pose: [-0.55, 0, 0, 0, 0, 0, 1]}}
# n_query_samples: 1000 is what this config has always used (the old pipeline default)
synthesis: {n_candidates: 200, n_results: 10, n_iterations: 100, n_query_samples: 1000}
demonstrations: [wsg50_box, wsg50_box_wide]   # bundled names, or files relative to this config
