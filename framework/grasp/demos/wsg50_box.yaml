schema_version: 1
hand: wsg50
object_cloud: wsg50_box_cloud.npz
waypoints:
- wrist_pose: [0.0, 0.0, 0.3435, 1.0, 0.0, 0.0, 0.0]
  joints: {left_finger_joint: -0.003, right_finger_joint: -0.003}
- wrist_pose: [0.0, 0.0, 0.2435, 1.0, 0.0, 0.0, 0.0]
  joints: {left_finger_joint: -0.003, right_finger_joint: -0.003}
- wrist_pose: [0.0, 0.0, 0.2435, 1.0, 0.0, 0.0, 0.0]
  joints: {left_finger_joint: 0.02725, right_finger_joint: 0.02725}
