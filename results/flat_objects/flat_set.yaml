# mantra object set, written by 'mantra objects import' from /work/main/results/flat_objects/meshes
# pose = most frequent settled rest pose on the table (top at z = 0); rest_poses = all found,
# with the share of drops that ended in each; paths 'objects:' are relative to this file.
version: 1
imported:
  folder: /work/main/results/flat_objects/meshes
  options: {units: auto, density: 500.0, friction: 0.8, collision: auto, concavity: 0.05, max_parts: 16,
    licence: null, backend: pybullet, max_drops: 24, settle_s: 1.5, skip_bad: false, seed: 0}
  mantra: 0.1.0
  commit: 91e76e5037361f8c93a62c274ebb77265c638c41
  dirty: false
objects:
- id: butter_250g
  path: objects:flat_set_objects/butter_250g/butter_250g.urdf
  source: import
  shape: convex
  scale: 1.0
  mass: 0.25
  friction: 0.8
  pose: [0.0, 0.0, 0.01699, 0.0, 0.0, 0.0, 1.0]
  extents: [0.13, 0.07, 0.032]
  rest_poses:
  - pose: [0.0, 0.0, 0.01699, 0.0, 0.0, 0.0, 1.0]
    frequency: 0.7146
  - pose: [0.0, 0.0, 0.03599, -1.0e-06, -0.707074, 0.70714, -1.0e-06]
    frequency: 0.2241
  - pose: [0.0, 0.0, 0.06599, 0.5, 0.5, 0.5, -0.5]
    frequency: 0.0613
  licence: CC0-1.0
  provenance:
    file: butter_250g.obj
    sha256: 6213c0c8f8ceb868689f422be6100bac61ecf8e9b1c27636ec8917cb4853466a
    folder: /work/main/results/flat_objects/meshes
    units: mm
    units_from: 'auto: longest side 130 units > 1: mm (13.0 cm)'
    collision: hull, 1 part
    volume_m3: 0.000289319
    volume_from: watertight mesh
    mass_from: sidecar butter_250g.yaml
    watertight: true
    visual_collision_gap_mm: [0.0, 0.0]
    rest_pose_drops: 6
    rolling: 0.0
    frame: [0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0]
    licence_from: LICENSE
    readme: README.md
    readme_title: Flat household objects (generated)
    notes: a 250 g packet of butter, 130 x 70 x 32 mm
- id: butter_scan
  path: objects:flat_set_objects/butter_scan/butter_scan.urdf
  source: import
  shape: convex
  scale: 1.0
  mass: 0.2
  friction: 0.8
  pose: [0.0, 0.0, 0.014894, 0.0, 0.0, 0.0, 1.0]
  extents: [0.118, 0.064, 0.0278]
  rest_poses:
  - pose: [0.0, 0.0, 0.014894, 0.0, 0.0, 0.0, 1.0]
    frequency: 0.3837
  - pose: [0.0, 0.0, 0.014878, 0.0, -1.0, -0.000262, 0.0]
    frequency: 0.359
  - pose: [0.0, 0.0, 0.032989, 0.0, 0.707178, 0.707036, 0.0]
    frequency: 0.1963
  - pose: [0.0, 0.0, 0.05999, 0.499988, -0.499976, -0.500012, -0.500024]
    frequency: 0.0282
  - pose: [0.0, 0.0, 0.05999, 0.499974, -0.499989, 0.500026, 0.500011]
    frequency: 0.0282
  licence: CC0-1.0
  provenance:
    file: butter_scan.ply
    sha256: 0753005d388e933054bc29a0b90525ad89baff2b8dc544575a180abec21d0b94
    folder: /work/main/results/flat_objects/meshes
    units: mm
    units_from: 'auto: longest side 118 units > 1: mm (11.8 cm)'
    collision: hull, 1 part
    volume_m3: 0.000207899
    volume_from: collision parts (1)
    mass_from: sidecar butter_scan.yaml
    watertight: false
    visual_collision_gap_mm: [0.0, 0.0]
    rest_pose_drops: 10
    rolling: 0.0046
    frame: [0.0, 0.0, 0.000596, 0.0, -1.0, 0.0, 0.0]
    licence_from: LICENSE
    readme: README.md
    readme_title: Flat household objects (generated)
    notes: a smaller packet as a scan of it lying down (no underside), 118 x 64 x 29 mm; the scan is 28
      mm tall
- id: glasses_case
  path: objects:flat_set_objects/glasses_case/glasses_case.urdf
  source: import
  shape: convex
  scale: 1.0
  mass: 0.08
  friction: 0.8
  pose: [0.0, 0.0, 0.015644, 0.0, 0.0, 0.0, 1.0]
  extents: [0.155, 0.058, 0.0293]
  rest_poses:
  - pose: [0.0, 0.0, 0.015644, 0.0, 0.0, 0.0, 1.0]
    frequency: 0.4495
  - pose: [2.0e-06, 1.0e-05, 0.015526, -0.999998, 1.0e-06, 0.000481, -0.002113]
    frequency: 0.3853
  - pose: [2.0e-06, 0.000118, 0.029937, -0.699711, 0.001272, -0.000603, -0.714424]
    frequency: 0.148
  - pose: [2.0e-06, 0.001683, 0.031068, -0.816088, 0.00138, -0.000387, -0.577926]
    frequency: 0.0023
  - pose: [-9.0e-06, 8.4e-05, 0.078518, -0.505404, -0.511494, 0.492445, -0.490346]
    frequency: 0.0005
  licence: CC0-1.0
  provenance:
    file: glasses_case.obj
    sha256: 07abab7243fb5a6b00c100b3dc70f46d66d263c42675332f3c78349bf8a912d3
    folder: /work/main/results/flat_objects/meshes
    units: mm
    units_from: 'auto: longest side 155 units > 1: mm (15.5 cm)'
    collision: hull, 1 part
    volume_m3: 0.000205177
    volume_from: collision parts (1)
    mass_from: sidecar glasses_case.yaml
    watertight: false
    visual_collision_gap_mm: [0.0, 0.0]
    rest_pose_drops: 17
    rolling: 0.0144
    frame: [2.0e-06, 1.0e-05, 0.002346, -0.999997, 0.001336, 0.000484, -0.002112]
    licence_from: LICENSE
    readme: README.md
    readme_title: Flat household objects (generated)
    notes: a glasses case as a scan of it lying down (no underside), 155 x 58 x 34 mm; the scan is 29
      mm tall
- id: sauce_bottle
  path: objects:flat_set_objects/sauce_bottle/sauce_bottle.urdf
  source: import
  shape: convex
  scale: 1.0
  mass: 0.2
  friction: 0.8
  pose: [0.0, 0.0, 0.019948, 0.0, 0.0, 0.0, 1.0]
  extents: [0.17, 0.0379, 0.0379]
  rest_poses:
  - pose: [0.0, 0.0, 0.019948, 0.0, 0.0, 0.0, 1.0]
    frequency: 0.9167
  licence: CC0-1.0
  provenance:
    file: sauce_bottle.stl
    sha256: 2e359dc77575c3dadf321c4e76720f5802ab1399f25f42fd88d24059cee51846
    folder: /work/main/results/flat_objects/meshes
    units: mm
    units_from: 'auto: longest side 170 units > 1: mm (17.0 cm)'
    collision: hull, 1 part
    volume_m3: 0.00014614
    volume_from: watertight mesh
    mass_from: sidecar sauce_bottle.yaml
    watertight: true
    visual_collision_gap_mm: [2.65, 3.55]
    rest_pose_drops: 24
    rolling: 0.0833
    frame: [0.0, 0.0, 0.0, 0.29015, -2.0e-06, 1.0e-06, -0.956981]
    licence_from: LICENSE
    readme: README.md
    readme_title: Flat household objects (generated)
    notes: a sauce bottle on its side, 170 mm long, 38 mm body
- id: soap_bar
  path: objects:flat_set_objects/soap_bar/soap_bar.urdf
  source: import
  shape: convex
  scale: 1.0
  mass: 0.11
  friction: 0.8
  pose: [0.0, 0.0, 0.01499, 0.0, 0.0, 0.0, 1.0]
  extents: [0.09, 0.06, 0.028]
  rest_poses:
  - pose: [0.0, 0.0, 0.01499, 0.0, 0.0, 0.0, 1.0]
    frequency: 0.7797
  - pose: [0.0, 0.0, 0.030987, -0.704953, 0.001148, 0.000147, -0.709253]
    frequency: 0.1721
  - pose: [0.0, 0.0, 0.045982, -0.50065, 0.499946, -0.498812, -0.500591]
    frequency: 0.0482
  licence: CC0-1.0
  provenance:
    file: soap_bar.stl
    sha256: 021114731d7362a38c3a1504934af6df367af34b3a2f1aa2494f5ab35309ee2a
    folder: /work/main/results/flat_objects/meshes
    units: mm
    units_from: 'auto: longest side 90 units > 1: mm (9.0 cm)'
    collision: hull, 1 part
    volume_m3: 0.000134773
    volume_from: watertight mesh
    mass_from: sidecar soap_bar.yaml
    watertight: true
    visual_collision_gap_mm: [0.0, 0.0]
    rest_pose_drops: 24
    rolling: 0.0
    frame: [0.0, 0.0, 0.0, -1.0, 0.000712, 0.000486, -3.8e-05]
    licence_from: LICENSE
    readme: README.md
    readme_title: Flat household objects (generated)
    notes: a bar of soap, 90 x 60 x 28 mm
- id: tea_box
  path: objects:flat_set_objects/tea_box/tea_box.urdf
  source: import
  shape: convex
  scale: 1.0
  mass: 0.06
  friction: 0.8
  pose: [0.0, 0.0, 0.01199, 0.0, 0.0, 0.0, 1.0]
  extents: [0.15, 0.062, 0.022]
  rest_poses:
  - pose: [0.0, 0.0, 0.01199, 0.0, 0.0, 0.0, 1.0]
    frequency: 0.7877
  - pose: [0.0, 0.0, 0.03199, -0.707107, 0.0, 0.0, 0.707107]
    frequency: 0.1823
  - pose: [0.0, 0.0, 0.07599, -0.5, 0.5, 0.5, 0.5]
    frequency: 0.0301
  licence: CC0-1.0
  provenance:
    file: tea_box.ply
    sha256: 6fe5b29a9301d2c8b51c06f553008fa267ee8c4257dc1bc1c9e9bf4350e25f06
    folder: /work/main/results/flat_objects/meshes
    units: mm
    units_from: 'auto: longest side 150 units > 1: mm (15.0 cm)'
    collision: hull, 1 part
    volume_m3: 0.00020412
    volume_from: watertight mesh
    mass_from: sidecar tea_box.yaml
    watertight: true
    visual_collision_gap_mm: [0.0, 0.0]
    rest_pose_drops: 6
    rolling: 0.0
    frame: [0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0]
    licence_from: LICENSE
    readme: README.md
    readme_title: Flat household objects (generated)
    notes: a box of tea bags lying flat, 150 x 62 x 22 mm
- id: tuna_can
  path: objects:flat_set_objects/tuna_can/tuna_can.urdf
  source: import
  shape: nonconvex
  scale: 1.0
  mass: 0.185
  friction: 0.8
  pose: [0.0, 0.0, 0.01899, 0.0, 0.0, 0.0, 1.0]
  extents: [0.0859, 0.0859, 0.036]
  rest_poses:
  - pose: [0.0, 0.0, 0.01899, 0.0, 0.0, 0.0, 1.0]
    frequency: 0.8216
  - pose: [0.0, 0.0, 0.043933, 0.623712, 0.333147, 0.333143, -0.623709]
    frequency: 0.1784
  licence: CC0-1.0
  provenance:
    file: tuna_can.obj
    sha256: 5a08a3b6f07e2652f4e468521704bdf00f319daa44713d7bb85f5235c942035f
    folder: /work/main/results/flat_objects/meshes
    units: mm
    units_from: 'auto: longest side 86 units > 1: mm (8.6 cm)'
    collision: bodies, 3 parts
    volume_m3: 0.000199974
    volume_from: collision parts (3)
    mass_from: sidecar tuna_can.yaml
    watertight: true
    visual_collision_gap_mm: [0.73, 1.17]
    rest_pose_drops: 24
    rolling: 0.0
    frame: [0.0, 0.0, 0.0, -0.844854, -0.534998, 2.0e-06, -1.0e-06]
    licence_from: LICENSE
    readme: README.md
    readme_title: Flat household objects (generated)
    notes: a tuna can standing, 86 mm across, 36 mm tall
- id: tv_remote
  path: objects:flat_set_objects/tv_remote/tv_remote.urdf
  source: import
  shape: convex
  scale: 1.0
  mass: 0.12
  friction: 0.8
  pose: [0.0, 0.0, 0.012985, 0.0, 0.0, 0.0, 1.0]
  extents: [0.1801, 0.05, 0.024]
  rest_poses:
  - pose: [0.0, 0.0, 0.012985, 0.0, 0.0, 0.0, 1.0]
    frequency: 0.8255
  - pose: [-1.0e-05, -0.00125, 0.024484, -0.706821, -0.001033, 0.011561, -0.707297]
    frequency: 0.1672
  - pose: [0.0, -0.00125, 0.090953, 0.503659, -0.503758, 0.496214, 0.496314]
    frequency: 0.0054
  - pose: [0.0, -0.00125, 0.091028, -0.496214, -0.496314, 0.503659, -0.503758]
    frequency: 0.0019
  licence: CC0-1.0
  provenance:
    file: tv_remote.obj
    sha256: 2e7bcb520ddeda08e1658793efc0183f6b8d12189167e77e2763e592d2f0b243
    folder: /work/main/results/flat_objects/meshes
    units: mm
    units_from: 'auto: longest side 180 units > 1: mm (18.0 cm)'
    collision: hull, 1 part
    volume_m3: 0.000174542
    volume_from: watertight mesh
    mass_from: sidecar tv_remote.yaml
    watertight: true
    visual_collision_gap_mm: [0.0, 0.0]
    rest_pose_drops: 6
    rolling: 0.0
    frame: [-3.7e-05, 0.0, 0.00125, -9.9e-05, -0.007445, -1.0e-06, 0.999972]
    licence_from: LICENSE
    readme: README.md
    readme_title: Flat household objects (generated)
    notes: a TV remote tapering from 50 x 24 to 44 x 19 mm, 180 mm long
