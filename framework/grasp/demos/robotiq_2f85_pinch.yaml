schema_version: 1
hand: robotiq_2f85
object_cloud: robotiq_2f85_pinch_cloud.npz
waypoints:
- wrist_pose: [-1.239e-06, 1.2933e-05, 0.275201909, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_joint: 0.0, left_inner_knuckle_joint: 0.0, right_outer_knuckle_joint: 0.0,
    right_inner_knuckle_joint: 0.0, left_inner_finger_joint: 0.0, right_inner_finger_joint: 0.0}
- wrist_pose: [-1.239e-06, 1.2933e-05, 0.175201909, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_joint: 0.0, left_inner_knuckle_joint: 0.0, right_outer_knuckle_joint: 0.0,
    right_inner_knuckle_joint: 0.0, left_inner_finger_joint: 0.0, right_inner_finger_joint: 0.0}
- wrist_pose: [-1.239e-06, 1.2933e-05, 0.175201909, 1.0, 0.0, 0.0, 0.0]
  joints: {finger_joint: 0.384, left_inner_knuckle_joint: 0.384, right_outer_knuckle_joint: 0.384,
    right_inner_knuckle_joint: 0.384, left_inner_finger_joint: -0.384, right_inner_finger_joint: -0.384}
